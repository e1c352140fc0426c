// ctest-labels: model verification
// Smooth-joint kernel on one contact (issue 3 test 2; spec dem.md §4, §10.6). As in
// test_flat_joint, positions are held fixed and the velocities prescribe the relative displacement
// increments, so the joint sees an exact loading path.
#include "stratum/dem/models/smooth_joint.hpp"
#include "stratum/dem/parameter_check.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

using namespace stratum::dem;

namespace {

constexpr double radius = 0.25e-3;
constexpr double dt = 1e-7;
const double deg = std::numbers::pi / 180.0;

// Horizontal joint (n_j = (0, 1)) and a branch at 45° to it; the pair touches.
struct Setup {
  PairKinematics k{};
  double njx = 0.0, njy = 1.0;
  double tjx = -1.0, tjy = 0.0; // t_j = k × n_j
};

Setup make_setup(double branch_angle_from_normal = 45.0 * std::numbers::pi / 180.0) {
  Setup s;
  s.k.r1 = s.k.r2 = radius;
  s.k.x1 = 0.02;
  s.k.y1 = 0.01;
  const double d = 2.0 * radius;
  s.k.x2 = s.k.x1 + d * std::sin(branch_angle_from_normal);
  s.k.y2 = s.k.y1 + d * std::cos(branch_angle_from_normal);
  return s;
}

// Prescribe the relative velocity of particle 2 so that it moves by (dn along −n_j = closing,
// ds along t_j) per step.
void set_increment(Setup& s, double closing, double shear) {
  s.k.vx2 = (-closing * s.njx + shear * s.tjx) / dt;
  s.k.vy2 = (-closing * s.njy + shear * s.tjy) / dt;
}

SmoothJointParameters table5_like() {
  SmoothJointParameters p;
  p.normal_stiffness = 2e13; // Poster sandstone (Table 5): 20,000 GPa/m
  p.shear_stiffness = 1e13;  // different from k_n so that a swapped stiffness would show
  p.tensile_strength = 12e6;
  p.cohesion = 12e6;
  p.friction_angle = 18.0 * deg; // Boryeong shale's phi_b: a non-zero friction angle
  p.friction_coefficient = 0.5;
  return p;
}

} // namespace

TEST_CASE("smooth_joint: bonded elastic force stays along the joint normal (branch at 45 deg)") {
  const SmoothJointParameters sp = table5_like();
  SmoothJointModel m(sp);
  Setup s = make_setup();
  const std::size_t c = m.add_contact(s.k, 0.0, -1.0, true); // either sense: flipped to 1 → 2
  CHECK(m.joint_normal_y(c) == doctest::Approx(1.0));
  const double area = m.area(c);
  CHECK(area == doctest::Approx(2.0 * radius));
  std::vector<BondBreak> br;
  // Close along n_j by 100 increments of 1 nm.
  set_increment(s, 1e-9, 0.0);
  ContactForce f{};
  for (int i = 0; i < 100; ++i) {
    f = m.update(c, s.k, dt, br);
  }
  const double fn = f.fx * s.njx + f.fy * s.njy, ft = f.fx * s.tjx + f.fy * s.tjy;
  const double kn_expected = sp.normal_stiffness * area;
  const double err_n = std::abs(fn / 1e-7 - kn_expected) / kn_expected;
  // The branch direction (45°): a force along it would have equal n_j and t_j components.
  std::printf("SJ 45 deg closing: Fn/delta = %.8g N/m/m (k_n A = %.8g), rel. error %.2e, "
              "|F.t_j|/|F.n_j| = %.2e\n",
              fn / 1e-7, kn_expected, err_n, std::abs(ft) / std::abs(fn));
  CHECK(err_n < 1e-9);                        // accumulated sum of 100 exact increments
  CHECK(std::abs(ft) < 1e-12 * std::abs(fn)); // no tangential part at all (not along the branch)
  // Shear along t_j: stiffness k_s A, force along t_j only (normal part unchanged).
  set_increment(s, 0.0, 1e-9);
  for (int i = 0; i < 100; ++i) {
    f = m.update(c, s.k, dt, br);
  }
  const double fn2 = f.fx * s.njx + f.fy * s.njy, ft2 = f.fx * s.tjx + f.fy * s.tjy;
  const double ks_expected = sp.shear_stiffness * area;
  const double err_s = std::abs(-ft2 / 1e-7 - ks_expected) / ks_expected;
  std::printf("SJ 45 deg shear: -Fs/delta = %.8g (k_s A = %.8g), rel. error %.2e\n", -ft2 / 1e-7,
              ks_expected, err_s);
  CHECK(err_s < 1e-9);
  CHECK(std::abs(fn2 - fn) < 1e-9 * fn);
  CHECK(br.empty());
  double kn, ks, kb;
  m.timestep_stiffness(c, kn, ks, kb);
  CHECK(kn == doctest::Approx(kn_expected).epsilon(1e-12));
  CHECK(ks == doctest::Approx(ks_expected).epsilon(1e-12));
  CHECK(kb == 0.0);
}

TEST_CASE("smooth_joint: tensile break at sigma_c A; the opened joint re-closes where it opened") {
  const SmoothJointParameters sp = table5_like();
  SmoothJointModel m(sp);
  Setup s = make_setup();
  const std::size_t c = m.add_contact(s.k, 0.0, 1.0, true);
  const double area = m.area(c);
  const double kn = sp.normal_stiffness * area;
  const double expected = sp.tensile_strength * area;
  const int n_inc = 4000;
  const double inc = expected / kn / n_inc;
  set_increment(s, -inc, 0.0);
  std::vector<BondBreak> br;
  double peak = 0.0;
  int steps = 0;
  while (br.empty() && steps < 2 * n_inc) {
    const ContactForce f = m.update(c, s.k, dt, br);
    ++steps;
    if (br.empty()) {
      peak = std::max(peak, -(f.fx * s.njx + f.fy * s.njy));
    }
  }
  const double err = std::abs(peak - expected) / expected;
  std::printf("SJ tension: peak %.8g N/m, sigma_c A %.8g N/m, rel. error %.2e\n", peak, expected,
              err);
  CHECK(err < 1e-3); // the last unbroken increment is within 1/4000 of the strength (as for FJ)
  REQUIRE(br.size() == 1);
  CHECK(br[0].mode == CrackMode::smooth_joint_tension);
  CHECK(br[0].nx == doctest::Approx(0.0));
  CHECK(br[0].ny == doctest::Approx(1.0));
  CHECK(m.state(c) == SmoothJointState::broken_tension);
  // Open further by 1000 increments: no force.
  ContactForce f{};
  for (int i = 0; i < 1000; ++i) {
    f = m.update(c, s.k, dt, br);
    CHECK(f.fx == 0.0);
    CHECK(f.fy == 0.0);
  }
  // Re-close: the force returns exactly when the accumulated closure passes zero again, i.e. after
  // as many closing increments as opening ones (steps + 1000), not earlier.
  set_increment(s, inc, 0.0);
  const int opened = steps + 1000;
  int first_contact = -1;
  for (int i = 1; i <= opened + 10; ++i) {
    f = m.update(c, s.k, dt, br);
    if (first_contact < 0 && (f.fx * s.njx + f.fy * s.njy) > 0.0) {
      first_contact = i;
    }
  }
  std::printf("SJ re-closure: opened %d increments, force back after %d closing increments\n",
              opened, first_contact);
  // Contact resumes at increment `opened` or `opened + 1` (the closure sum crosses 0 at one of the
  // two, depending on its round-off): within one increment of the original position.
  CHECK(first_contact >= opened);
  CHECK(first_contact <= opened + 1);
  CHECK(br.size() == 1); // an unbonded joint cannot break again
}

TEST_CASE("smooth_joint: shear break at (c_b + sigma_n tan phi_b) A, then sliding at mu_sj N") {
  const SmoothJointParameters sp = table5_like();
  SmoothJointModel m(sp);
  Setup s = make_setup();
  const std::size_t c = m.add_contact(s.k, 0.0, 1.0, true);
  const double area = m.area(c);
  const double kn = sp.normal_stiffness * area, ks = sp.shear_stiffness * area;
  std::vector<BondBreak> br;
  // Normal load: sigma_n = 5 MPa in one closing increment.
  const double sigma_n = 5e6;
  set_increment(s, sigma_n * area / kn, 0.0);
  ContactForce f = m.update(c, s.k, dt, br);
  const double n_load = f.fx * s.njx + f.fy * s.njy;
  CHECK(n_load == doctest::Approx(sigma_n * area).epsilon(1e-12));
  const double expected = (sp.cohesion + sigma_n * std::tan(sp.friction_angle)) * area;
  const int n_inc = 4000;
  set_increment(s, 0.0, expected / ks / n_inc);
  double peak = 0.0;
  int steps = 0;
  while (br.empty() && steps < 2 * n_inc) {
    f = m.update(c, s.k, dt, br);
    ++steps;
    if (br.empty()) {
      peak = std::max(peak, std::abs(f.fx * s.tjx + f.fy * s.tjy));
    }
  }
  const double err = std::abs(peak - expected) / expected;
  std::printf("SJ shear: peak %.8g N/m, (c_b + sigma_n tan phi_b) A %.8g N/m, rel. error %.2e\n",
              peak, expected, err);
  CHECK(err < 1e-3); // one increment (0.025 %); omitting sigma_n tan phi_b would miss by 14 %
  REQUIRE(br.size() == 1);
  CHECK(br[0].mode == CrackMode::smooth_joint_shear);
  for (int i = 0; i < 200; ++i) {
    f = m.update(c, s.k, dt, br);
  }
  const double slide = std::abs(f.fx * s.tjx + f.fy * s.tjy);
  const double fn_slide = f.fx * s.njx + f.fy * s.njy;
  std::printf("SJ sliding: |Fs|/N = %.12g (mu_sj = %.3g, tan phi_b = %.3g)\n", slide / fn_slide,
              sp.friction_coefficient, std::tan(sp.friction_angle));
  CHECK(std::abs(fn_slide - n_load) < 1e-9 * n_load); // ψ = 0: no dilation, N unchanged
  CHECK(std::abs(slide / fn_slide - sp.friction_coefficient) < 1e-12); // the cap is exact
}

TEST_CASE("smooth_joint: dilation adds slip tan(psi) to the closure") {
  SmoothJointParameters sp = table5_like();
  sp.dilation_angle = 10.0 * deg;
  SmoothJointModel m(sp);
  Setup s = make_setup();
  // An unbonded joint (as created after installation) between particles already pushed 0.1 µm
  // together along −n_j: it starts closed by the overlap projected on n_j.
  s.k.y2 -= 1e-7;
  const std::size_t c = m.add_contact(s.k, 0.0, 1.0, false);
  const ContactFrame fr = make_frame(s.k);
  CHECK(m.closure(c) == doctest::Approx(-fr.gap * fr.ny).epsilon(1e-12));
  const double area = m.area(c);
  const double ks = sp.shear_stiffness * area, kn = sp.normal_stiffness * area;
  const double ds = 1e-9;
  set_increment(s, 0.0, ds);
  std::vector<BondBreak> br;
  double slip_total = 0.0, max_step_err = 0.0;
  const double dn0 = m.closure(c);
  int n_sliding = 0;
  for (int i = 0; i < 2000; ++i) {
    const double dn_before = m.closure(c), fs_before = std::abs(m.shear_force(c));
    const ContactForce f = m.update(c, s.k, dt, br);
    const double fs_after = std::abs(m.shear_force(c));
    // Coulomb: |F_s| = mu K_n δ_n(before dilation) when sliding; the plastic slip of the step is
    // the imposed Δs minus the elastic change of the shear spring.
    if (fs_after < fs_before + ks * ds * (1.0 - 1e-9)) {
      ++n_sliding;
      const double slip = ds - (fs_after - fs_before) / ks;
      slip_total += slip;
      const double gain = m.closure(c) - dn_before;
      max_step_err = std::max(max_step_err, std::abs(gain - slip * std::tan(sp.dilation_angle)) /
                                                (slip * std::tan(sp.dilation_angle)));
      CHECK(std::abs(f.fx * s.njx + f.fy * s.njy - kn * m.closure(c)) <= 1e-9 * kn * m.closure(c));
    }
  }
  const double gain_total = m.closure(c) - dn0;
  std::printf(
      "SJ dilation psi=10 deg: %d sliding steps, closure gain %.6e m, slip tan(psi) %.6e m, "
      "max per-step rel. error %.2e\n",
      n_sliding, gain_total, slip_total * std::tan(sp.dilation_angle), max_step_err);
  CHECK(n_sliding > 1000); // the path is mostly sliding
  // Exact algebra per step; the slip is reconstructed from |F_s| differences (round-off ~1e-9 of a
  // nm-size increment), hence 1e-6.
  CHECK(max_step_err < 1e-6);
  CHECK(std::abs(gain_total - slip_total * std::tan(sp.dilation_angle)) <
        1e-6 * slip_total * std::tan(sp.dilation_angle));
}

TEST_CASE("smooth_joint: torques at the contact point (PFC) or none (YADE JCFpm switch)") {
  for (bool torque : {true, false}) {
    SmoothJointParameters sp = table5_like();
    sp.torque_at_contact_point = torque;
    SmoothJointModel m(sp);
    Setup s = make_setup();
    const std::size_t c = m.add_contact(s.k, 0.0, 1.0, true);
    std::vector<BondBreak> br;
    set_increment(s, 1e-8, 0.0);
    const ContactForce f = m.update(c, s.k, dt, br);
    const ContactFrame fr = make_frame(s.k);
    const double m2 = (fr.xc - s.k.x2) * f.fy - (fr.yc - s.k.y2) * f.fx;
    const double m1 = -((fr.xc - s.k.x1) * f.fy - (fr.yc - s.k.y1) * f.fx);
    if (torque) {
      // A joint-normal force acting at x_c has a lever arm when the branch is at 45° to n_j.
      CHECK(std::abs(m2) > 0.0);
      CHECK(f.m2 == doctest::Approx(m2).epsilon(1e-12));
      CHECK(f.m1 == doctest::Approx(m1).epsilon(1e-12));
    } else {
      CHECK(f.m1 == 0.0);
      CHECK(f.m2 == 0.0);
    }
  }
}

TEST_CASE("smooth_joint: swapped pair order gives the opposite force and swapped moments") {
  SmoothJointModel a(table5_like()), b(table5_like());
  Setup s = make_setup(0.3);
  auto swap = [](const PairKinematics& k) {
    PairKinematics r{};
    r.x1 = k.x2, r.y1 = k.y2, r.vx1 = k.vx2, r.vy1 = k.vy2, r.w1 = k.w2, r.r1 = k.r2;
    r.x2 = k.x1, r.y2 = k.y1, r.vx2 = k.vx1, r.vy2 = k.vy1, r.w2 = k.w1, r.r2 = k.r1;
    return r;
  };
  const std::size_t ca = a.add_contact(s.k, 0.0, 1.0, true);
  const std::size_t cb = b.add_contact(swap(s.k), 0.0, 1.0, true);
  std::vector<BondBreak> ba, bb;
  double max_err = 0.0;
  for (int i = 0; i < 3000; ++i) {
    s.k.vx2 = (i % 7 - 3) * 2e-10 / dt + 1e-9 / dt; // a shear-dominated path that breaks the bond
    s.k.vy2 = (i % 5 - 2) * 2e-10 / dt;
    s.k.w1 = (i % 3 - 1) * 1e-7 / dt;
    const ContactForce fa = a.update(ca, s.k, dt, ba);
    const ContactForce fb = b.update(cb, swap(s.k), dt, bb);
    const double scale = std::max(1.0, std::hypot(fa.fx, fa.fy));
    max_err = std::max({max_err, std::abs(fa.fx + fb.fx) / scale, std::abs(fa.fy + fb.fy) / scale,
                        std::abs(fa.m1 - fb.m2) / (scale * radius),
                        std::abs(fa.m2 - fb.m1) / (scale * radius)});
  }
  std::printf("SJ swapped order: %zu / %zu breaks, max rel. difference %.2e\n", ba.size(),
              bb.size(), max_err);
  CHECK(ba.size() == 1);
  CHECK(bb.size() == 1);
  CHECK(max_err < 1e-9); // same arithmetic up to sign flips: round-off only
}

TEST_CASE("smooth_joint: bad parameters are rejected with the parameter named") {
  auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const InvalidParameter& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  SmoothJointParameters sp;
  sp.normal_stiffness = 0.0;
  CHECK(message([&] {
          SmoothJointModel m(sp);
        }).find("smooth_joint.normal_stiffness [Pa/m] = 0: must be > 0") != std::string::npos);
  sp = {};
  sp.cohesion = -1e6;
  CHECK(message([&] { SmoothJointModel m(sp); }).find("smooth_joint.cohesion [Pa] = -1000000") !=
        std::string::npos);
  sp = {};
  sp.friction_coefficient = -0.1;
  CHECK(message([&] { SmoothJointModel m(sp); }).find("smooth_joint.friction_coefficient") !=
        std::string::npos);
  SmoothJointModel ok;
  Setup s = make_setup();
  CHECK(message([&] { ok.add_contact(s.k, 0.0, 0.0, true); }).find("joint normal") !=
        std::string::npos);
  CHECK(ok.n_contacts() == 0); // a rejected contact leaves no half-made state behind
  CHECK(SmoothJointParameters::info().size() == 9);
}
