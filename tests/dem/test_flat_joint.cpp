// ctest-labels: model verification
// Flat-joint kernel on one contact (issue 3 test 1; spec dem.md §3, §10.5). The kernel is driven
// directly: positions give the gap, velocities give the increments Δu and Δθ_b, so each loading
// path is exact and the closed forms of spec §10.5 apply without dynamics.
#include "stratum/dem/models/flat_joint.hpp"
#include "stratum/dem/parameter_check.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

using namespace stratum::dem;

namespace {

constexpr double radius = 0.25e-3; // R1 = R2 = R̄ for λ = 1: the spec §10.5 numbers
constexpr double sigma_c = 50e6;   // [P] Table 2 mean FJ tensile strength
constexpr double cohesion = 50e6;  // [P] Table 2 mean FJ cohesion
constexpr double dt = 1e-7;        // any value: the kernel only uses Δu = v dt, Δθ = ω dt
constexpr double branch_angle =
    0.5; // a non-axis-aligned branch [rad] so no component is trivially 0

struct Pair {
  PairKinematics k{};
  double nx = std::cos(branch_angle), ny = std::sin(branch_angle);
  double tx = -std::sin(branch_angle), ty = std::cos(branch_angle);
};

// Two equal disks along the branch direction with surface gap `gap` (negative = overlap).
Pair make_pair(double gap, double r1 = radius, double r2 = radius) {
  Pair p;
  p.k.r1 = r1;
  p.k.r2 = r2;
  p.k.x1 = 0.1;
  p.k.y1 = -0.2;
  p.k.x2 = p.k.x1 + (r1 + r2 + gap) * p.nx;
  p.k.y2 = p.k.y1 + (r1 + r2 + gap) * p.ny;
  return p;
}

void set_gap(Pair& p, double gap) {
  p.k.x2 = p.k.x1 + (p.k.r1 + p.k.r2 + gap) * p.nx;
  p.k.y2 = p.k.y1 + (p.k.r1 + p.k.r2 + gap) * p.ny;
}

double normal_component(const Pair& p, const ContactForce& f) {
  return f.fx * p.nx + f.fy * p.ny;
}
double shear_component(const Pair& p, const ContactForce& f) {
  return f.fx * p.tx + f.fy * p.ty;
}

FlatJointParameters params(int nr) {
  FlatJointParameters fp;
  fp.n_elements = nr;
  return fp;
}

} // namespace

TEST_CASE("flat_joint: pure tension breaks all elements at F = 2 Rbar sigma_c") {
  for (int nr : {1, 2, 3, 8}) {
    FlatJointModel m(params(nr));
    Pair p = make_pair(0.0);
    const std::size_t c = m.add_contact(p.k, FlatJointType::bonded, sigma_c, cohesion);
    const double rbar = m.interface_radius(c);
    const double opening_at_break = sigma_c / m.normal_stiffness(c);
    const int n_inc = 4000;
    const double d_inc = opening_at_break / n_inc;
    std::vector<BondBreak> breaks;
    double peak = 0.0;
    int step = 0;
    while (breaks.empty() && step < 2 * n_inc) {
      ++step;
      set_gap(p, step * d_inc);
      // v2 along +n: Δu·t = 0, no shear; the gap itself comes from the positions (spec §3.4).
      p.k.vx2 = d_inc / dt * p.nx;
      p.k.vy2 = d_inc / dt * p.ny;
      const ContactForce f = m.update(c, p.k, dt, breaks);
      if (breaks.empty()) {
        peak = std::max(peak, -normal_component(p, f));
      }
    }
    const double expected = 2.0 * rbar * sigma_c;
    const double err = std::abs(peak - expected) / expected;
    std::printf("FJ tension N_r=%d: peak %.6g N/m, 2 Rbar sigma_c %.6g N/m, rel. error %.2e\n", nr,
                peak, expected, err);
    // The last unbroken increment is within one increment (1/4000 = 0.025 %) of the strength; the
    // issue's 0.1 % leaves room for the rounding of the increments, and a wrong area (w vs 2Rbar)
    // or a centroid-stress error of one element width would miss by > 10 %.
    CHECK(err < 1e-3);
    // Uniform stress: all elements break together, all in tension.
    CHECK(breaks.size() == static_cast<std::size_t>(nr));
    for (const BondBreak& b : breaks) {
      CHECK(b.mode == CrackMode::flat_joint_tension);
    }
    CHECK(m.n_bonded_elements(c) == 0);
    // Broken in tension and open: no force, and it stays unbonded on re-closing (never re-bonds).
    set_gap(p, 0.5 * opening_at_break);
    p.k.vx2 = p.k.vy2 = 0.0;
    const ContactForce open = m.update(c, p.k, dt, breaks);
    CHECK(open.fx == 0.0);
    CHECK(open.fy == 0.0);
    set_gap(p, -2.0 * opening_at_break);
    m.update(c, p.k, dt, breaks);
    CHECK(m.n_bonded_elements(c) == 0);
  }
}

TEST_CASE("flat_joint: shear under normal load breaks at 2 Rbar c + N tan(phi), then slides") {
  FlatJointParameters fp = params(2);
  FlatJointModel m(fp);
  const double sigma_n = 10e6; // normal stress 10 MPa: N tanφ is ~2 % of the strength, visible
  Pair p = make_pair(0.0);
  const std::size_t c = m.add_contact(p.k, FlatJointType::bonded, sigma_c, cohesion);
  const double rbar = m.interface_radius(c);
  const double overlap = sigma_n / m.normal_stiffness(c);
  set_gap(p, -overlap);
  const double n_load = m.normal_stiffness(c) * 2.0 * rbar * overlap;
  const double expected = 2.0 * rbar * cohesion + n_load * std::tan(fp.friction_angle);
  const double s_break = expected / (m.shear_stiffness(c) * 2.0 * rbar);
  const int n_inc = 4000;
  const double s_inc = s_break / n_inc;
  // Positions stay fixed (normal load constant); v2 along t gives Δδ_s = s_inc per step exactly.
  p.k.vx2 = s_inc / dt * p.tx;
  p.k.vy2 = s_inc / dt * p.ty;
  std::vector<BondBreak> breaks;
  double peak = 0.0, fn_at_peak = 0.0;
  int step = 0;
  while (breaks.empty() && step < 2 * n_inc) {
    ++step;
    const ContactForce f = m.update(c, p.k, dt, breaks);
    if (breaks.empty()) {
      peak = std::max(peak, std::abs(shear_component(p, f)));
      fn_at_peak = normal_component(p, f);
    }
  }
  const double err = std::abs(peak - expected) / expected;
  std::printf("FJ shear: peak %.6g N/m, 2 Rbar c + N tan(phi) %.6g N/m, rel. error %.2e\n", peak,
              expected, err);
  // Fixed positions: N constant up to the round-off of the gap, |x| ~ 0.1 m × 2e-16 against an
  // overlap of 1.7e-7 m, i.e. ~1e-10.
  CHECK(std::abs(fn_at_peak - n_load) / n_load < 1e-9);
  CHECK(err < 1e-3); // one increment (0.025 %) as for tension; a missing N tanφ term is 1.7 %
  CHECK(breaks.size() == 2);
  for (const BondBreak& b : breaks) {
    CHECK(b.mode == CrackMode::flat_joint_shear);
  }
  // After the break the elements slide at the Coulomb limit mu N (spec §3.5–3.6).
  ContactForce f{};
  for (int i = 0; i < 100; ++i) {
    f = m.update(c, p.k, dt, breaks);
  }
  const double slide = std::abs(shear_component(p, f));
  const double slide_err = std::abs(slide - fp.friction_coefficient * n_load) / n_load;
  std::printf("FJ sliding after shear break: |Fs|/N = %.12g (mu = %.3g)\n", slide / n_load,
              fp.friction_coefficient);
  CHECK(slide_err < 1e-9); // the cap mu F_n is exact; F_n carries the gap round-off (~1e-10)
}

TEST_CASE("flat_joint: pure bending M = k_n (2Rbar)^3/12 theta_b, first break at M_crit") {
  // Spec §10.5 values for Rbar = 0.25 mm, sigma_c = 50 MPa.
  const std::vector<std::pair<int, double>> cases = {
      {2, 4.167}, {3, 3.125}, {4, 2.778}, {8, 2.381}};
  for (const auto& [nr, spec_value] : cases) {
    FlatJointModel m(params(nr));
    Pair p = make_pair(0.0);
    const std::size_t c = m.add_contact(p.k, FlatJointType::bonded, sigma_c, cohesion);
    const double rbar = m.interface_radius(c);
    const double kn = m.normal_stiffness(c);
    const double inertia = std::pow(2.0 * rbar, 3) / 12.0;
    const double m_crit = (2.0 / 3.0) * sigma_c * rbar * rbar / (1.0 - 1.0 / nr);
    const double theta_crit = m_crit / (kn * inertia);
    const int n_inc = 4000;
    const double dth = theta_crit / n_inc;
    // ω2 = −ω1 with R1 = R2: the contact point has no relative shear velocity (spec §2.2).
    p.k.w2 = 0.5 * dth / dt;
    p.k.w1 = -0.5 * dth / dt;
    std::vector<BondBreak> breaks;
    double peak = 0.0, max_stiffness_err = 0.0;
    int step = 0;
    while (breaks.empty() && step < 2 * n_inc) {
      ++step;
      const ContactForce f = m.update(c, p.k, dt, breaks);
      if (breaks.empty()) {
        const double theta = m.bend_rotation(c);
        // Moment on 2 opposes the relative rotation: M2 = −k_n I θ_b; F2 = 0 by symmetry.
        max_stiffness_err = std::max(max_stiffness_err, std::abs(f.m2 + kn * inertia * theta) /
                                                            (kn * inertia * theta));
        peak = std::max(peak, std::abs(f.m2));
        CHECK(std::abs(f.m1 + f.m2) <= 1e-9 * std::abs(f.m2)); // equal and opposite, no net force
      }
    }
    const double err = std::abs(peak - m_crit) / m_crit;
    std::printf("FJ bending N_r=%d: M_crit %.6g N m/m (spec %.4g), peak %.6g, rel. error %.2e, "
                "stiffness rel. error %.2e\n",
                nr, m_crit, spec_value, peak, err, max_stiffness_err);
    CHECK(std::abs(m_crit - spec_value) / spec_value < 2e-4); // spec rounds to 4 digits
    CHECK(max_stiffness_err < 1e-9); // exact closed form: only round-off of the sums over elements
    CHECK(err < 1e-3);               // one increment, 0.025 %, as in the tension test
    // Only the outermost element on the tension side (ξ < 0 for θ_b > 0) breaks first.
    REQUIRE(breaks.size() == 1);
    CHECK(breaks[0].element == 0);
    CHECK(breaks[0].mode == CrackMode::flat_joint_tension);
  }
}

TEST_CASE("flat_joint: tension plus bending breaks the outer element at sigma = F_n/A + M term") {
  // Centroid stress of the outermost element (ξ_e = ±R̄(1 − 1/N_r)) of a bonded interface carrying
  // a tension F_n = σ_N 2R̄ and a moment M = k_n I θ_b (I = (2R̄)³/12): σ_N + (M/I) R̄(1 − 1/N_r). So
  // with a pretension σ_N the first element breaks at M_crit = (2/3)(σ_c − σ_N) R̄²/(1 − 1/N_r),
  // while F_n stays σ_N 2R̄ (audit of the PFC element stress, docs/validation_fj_audit.md).
  for (int nr : {2, 4}) {
    for (double ratio : {0.4, 0.8}) {
      FlatJointModel m(params(nr));
      Pair p = make_pair(0.0);
      const std::size_t c = m.add_contact(p.k, FlatJointType::bonded, sigma_c, cohesion);
      const double rbar = m.interface_radius(c), kn = m.normal_stiffness(c);
      const double sigma_n = ratio * sigma_c;
      std::vector<BondBreak> breaks;
      set_gap(p, sigma_n / kn); // opening: every element at tension σ_N, no bending yet
      const ContactForce f0 = m.update(c, p.k, dt, breaks);
      REQUIRE(breaks.empty());
      CHECK(std::abs(-normal_component(p, f0) - 2.0 * rbar * sigma_n) < 1e-9 * rbar * sigma_n);
      const double inertia = std::pow(2.0 * rbar, 3) / 12.0;
      const double m_crit = (2.0 / 3.0) * (sigma_c - sigma_n) * rbar * rbar / (1.0 - 1.0 / nr);
      const int n_inc = 4000;
      const double dth = m_crit / (kn * inertia) / n_inc;
      p.k.w2 = 0.5 * dth / dt;
      p.k.w1 = -0.5 * dth / dt;
      double peak = 0.0, fn_at_peak = 0.0;
      for (int step = 0; breaks.empty() && step < 2 * n_inc; ++step) {
        const ContactForce f = m.update(c, p.k, dt, breaks);
        if (breaks.empty() && std::abs(f.m2) > peak) {
          peak = std::abs(f.m2);
          fn_at_peak = -normal_component(p, f);
        }
      }
      const double err = std::abs(peak - m_crit) / m_crit;
      std::printf("FJ tension+bending N_r=%d sigma_N/sigma_c=%.1f: M_crit %.6g, peak %.6g, rel. "
                  "error %.2e\n",
                  nr, ratio, m_crit, peak, err);
      CHECK(err < 1e-3); // one increment is 0.025 %, as in the pure tests above
      // Bending leaves the resultant tension unchanged (linear traction, symmetric elements).
      CHECK(std::abs(fn_at_peak - 2.0 * rbar * sigma_n) < 1e-6 * rbar * sigma_n);
      REQUIRE(breaks.size() == 1);
      CHECK(breaks[0].element == 0);
      CHECK(breaks[0].mode == CrackMode::flat_joint_tension);
    }
  }
}

TEST_CASE("flat_joint: partly open element integrals match numerical quadrature") {
  const double kn = 6e13;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  double max_err = 0.0;
  int n_partial = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double a = -radius + 0.5 * radius * (uni(rng) + 1.0);
    const double b = a + 0.25 * radius * (uni(rng) + 1.5);
    const double theta = 1e-3 * uni(rng);
    // Gap chosen so that the root ξ0 = g_s/θ lies in [a − w/2, b + w/2]: partial, closed and open.
    const double xi0 = a + (b - a) * (1.0 + uni(rng));
    const double gs = theta * (xi0 - 0.5 * (b - a));
    const ElementResultant r = flat_joint_unbonded_element(a, b, theta, gs, kn);
    // Composite Simpson with 20000 intervals; the kink of max(u,0) limits it to O(h²) ~ 1e-9.
    const int n = 20000;
    const double h = (b - a) / n;
    double qf = 0.0, qm = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double xi = a + i * h;
      const double wgt = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      const double pr = kn * std::max(theta * xi - gs, 0.0);
      qf += wgt * pr;
      qm += wgt * (-xi * pr);
    }
    qf *= h / 3.0;
    qm *= h / 3.0;
    const double scale_f = kn * (b - a) * (std::abs(theta) * radius + std::abs(gs));
    const double scale_m = scale_f * radius;
    max_err = std::max({max_err, std::abs(r.fn - qf) / scale_f, std::abs(r.m - qm) / scale_m});
    const double ua = theta * a - gs, ub = theta * b - gs;
    n_partial += (ua > 0.0) != (ub > 0.0) ? 1 : 0;
  }
  std::printf("FJ element integrals: %d partly open of 400, max rel. error vs quadrature %.2e\n",
              n_partial, max_err);
  CHECK(n_partial > 100); // the sampling really exercises the partly-open branch
  CHECK(max_err < 1e-7);  // quadrature error O(h²) ~ 1e-9 at the kink; a wrong centroid is ~1e-1
}

TEST_CASE("flat_joint: a rigid rotation of a bonded pair changes no local force or moment") {
  FlatJointModel m(params(3));
  Pair p = make_pair(-2e-7); // compressed by 0.2 µm: the contact carries a normal force
  const std::size_t c = m.add_contact(p.k, FlatJointType::bonded, sigma_c, cohesion);
  std::vector<BondBreak> breaks;
  // Preload: one step with a shear velocity and a relative spin, so F_s and M_c are non-zero.
  p.k.vx2 = 1e-7 / dt * p.tx;
  p.k.vy2 = 1e-7 / dt * p.ty;
  p.k.w2 = 1e-4 / dt;
  const ContactForce f0 = m.update(c, p.k, dt, breaks);
  const double fn0 = normal_component(p, f0), fs0 = shear_component(p, f0);
  const double theta0 = m.bend_rotation(c);
  const ContactFrame fr0 = make_frame(p.k);
  const double mc0 = f0.m2 - ((fr0.xc - p.k.x2) * f0.fy - (fr0.yc - p.k.y2) * f0.fx);
  // Rigid rotation about the pair's midpoint by 60° in 600 steps: v = Ω k × (x − c0), ω = Ω.
  const double cx = 0.5 * (p.k.x1 + p.k.x2), cy = 0.5 * (p.k.y1 + p.k.y2);
  const double x10 = p.k.x1 - cx, y10 = p.k.y1 - cy, x20 = p.k.x2 - cx, y20 = p.k.y2 - cy;
  const int n_steps = 600;
  const double omega = (std::numbers::pi / 3.0) / (n_steps * dt);
  ContactForce f{};
  double angle = 0.0;
  for (int s = 1; s <= n_steps; ++s) {
    angle = s * omega * dt;
    const double co = std::cos(angle), si = std::sin(angle);
    p.k.x1 = cx + co * x10 - si * y10;
    p.k.y1 = cy + si * x10 + co * y10;
    p.k.x2 = cx + co * x20 - si * y20;
    p.k.y2 = cy + si * x20 + co * y20;
    p.k.vx1 = -omega * (p.k.y1 - cy);
    p.k.vy1 = omega * (p.k.x1 - cx);
    p.k.vx2 = -omega * (p.k.y2 - cy);
    p.k.vy2 = omega * (p.k.x2 - cx);
    p.k.w1 = p.k.w2 = omega;
    f = m.update(c, p.k, dt, breaks);
  }
  const double nx = std::cos(branch_angle + angle), ny = std::sin(branch_angle + angle);
  const double fn = f.fx * nx + f.fy * ny, fs = f.fx * (-ny) + f.fy * nx;
  const double scale = std::hypot(fn0, fs0);
  const double err = std::max({std::abs(fn - fn0), std::abs(fs - fs0)}) / scale;
  const double th_err = std::abs(m.bend_rotation(c) - theta0) / std::abs(theta0);
  // The moment about the contact point: M2 − (x_c − x2) × F2, same as before the rotation.
  const ContactFrame fr = make_frame(p.k);
  const double mc = f.m2 - ((fr.xc - p.k.x2) * f.fy - (fr.yc - p.k.y2) * f.fx);
  const double mc_err = std::abs(mc - mc0) / std::abs(mc0);
  std::printf("FJ rigid rotation by 60 deg: local force rel. change %.2e, theta_b rel. change "
              "%.2e, Mc rel. change %.2e\n",
              err, th_err, mc_err);
  CHECK(mc_err < 1e-9); // as for the force
  CHECK(breaks.empty());
  CHECK(err < 1e-9);     // positions are rotated exactly; only round-off of ~1e-16 m in the gap
  CHECK(th_err < 1e-12); // ω1 = ω2 exactly: θ_b cannot change
  // And from a stress-free bonded pair a rigid rotation creates no force at all.
  FlatJointModel m2(params(2));
  Pair q = make_pair(0.0);
  const std::size_t c2 = m2.add_contact(q.k, FlatJointType::bonded, sigma_c, cohesion);
  const double qx10 = q.k.x1 - cx, qy10 = q.k.y1 - cy, qx20 = q.k.x2 - cx, qy20 = q.k.y2 - cy;
  double max_f = 0.0, max_m = 0.0;
  for (int s = 1; s <= n_steps; ++s) {
    const double an = s * omega * dt, co = std::cos(an), si = std::sin(an);
    q.k.x1 = cx + co * qx10 - si * qy10;
    q.k.y1 = cy + si * qx10 + co * qy10;
    q.k.x2 = cx + co * qx20 - si * qy20;
    q.k.y2 = cy + si * qx20 + co * qy20;
    q.k.vx1 = -omega * (q.k.y1 - cy);
    q.k.vy1 = omega * (q.k.x1 - cx);
    q.k.vx2 = -omega * (q.k.y2 - cy);
    q.k.vy2 = omega * (q.k.x2 - cx);
    q.k.w1 = q.k.w2 = omega;
    const ContactForce g = m2.update(c2, q.k, dt, breaks);
    max_f = std::max(max_f, std::hypot(g.fx, g.fy));
    max_m = std::max({max_m, std::abs(g.m1), std::abs(g.m2)});
  }
  // Scale: the force of a 1e-12 m overlap, K_n·1e-12 ≈ 0.03 N/m; round-off in positions of order
  // 1e-16 m gives ~1e-6 N/m. A spurious rotation term would give K_n·R·Δθ ≈ 1e7 N/m.
  const double kn_total = m2.normal_stiffness(c2) * 2.0 * m2.interface_radius(c2);
  std::printf("FJ rigid rotation from rest: max |F| %.2e N/m, max |M| %.2e N m/m\n", max_f, max_m);
  CHECK(max_f < kn_total * 1e-12);
  CHECK(max_m < kn_total * 1e-12 * radius);
}

TEST_CASE("flat_joint: swapping the pair order gives the same physics") {
  FlatJointModel a(params(3)), b(params(3));
  Pair p = make_pair(-1e-7, 0.25e-3, 0.31e-3);
  PairKinematics s = p.k; // swapped: particle 2 first
  auto swap = [](const PairKinematics& k) {
    PairKinematics r{};
    r.x1 = k.x2, r.y1 = k.y2, r.vx1 = k.vx2, r.vy1 = k.vy2, r.w1 = k.w2, r.r1 = k.r2;
    r.x2 = k.x1, r.y2 = k.y1, r.vx2 = k.vx1, r.vy2 = k.vy1, r.w2 = k.w1, r.r2 = k.r1;
    return r;
  };
  s = swap(p.k);
  const std::size_t ca = a.add_contact(p.k, FlatJointType::bonded, 20e6, 30e6);
  const std::size_t cb = b.add_contact(s, FlatJointType::bonded, 20e6, 30e6);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<BondBreak> ba, bb;
  double max_err = 0.0;
  PairKinematics k = p.k;
  for (int step = 0; step < 3000; ++step) {
    // Random walk with a drift into tension and bending so that elements break on the way.
    k.vx2 = (g(rng) * 2e-9 + 4e-10 * p.nx) / dt;
    k.vy2 = (g(rng) * 2e-9 + 4e-10 * p.ny) / dt;
    k.vx1 = g(rng) * 2e-9 / dt;
    k.vy1 = g(rng) * 2e-9 / dt;
    k.w1 = g(rng) * 1e-6 / dt;
    k.w2 = (g(rng) * 1e-6 + 2e-7) / dt;
    const ContactForce fa = a.update(ca, k, dt, ba);
    const ContactForce fb = b.update(cb, swap(k), dt, bb);
    const double scale = std::max(1.0, std::hypot(fa.fx, fa.fy));
    max_err = std::max({max_err, std::abs(fa.fx + fb.fx) / scale, std::abs(fa.fy + fb.fy) / scale,
                        std::abs(fa.m1 - fb.m2) / (scale * radius),
                        std::abs(fa.m2 - fb.m1) / (scale * radius)});
    k.x1 += k.vx1 * dt;
    k.y1 += k.vy1 * dt;
    k.x2 += k.vx2 * dt;
    k.y2 += k.vy2 * dt;
  }
  std::printf("FJ swapped pair order: %zu breaks, max rel. difference %.2e\n", ba.size(), max_err);
  CHECK(ba.size() >= 1); // the path does break elements
  REQUIRE(ba.size() == bb.size());
  for (std::size_t i = 0; i < ba.size(); ++i) {
    CHECK(ba[i].mode == bb[i].mode);
    CHECK(ba[i].element == 2 - bb[i].element); // ξ → −ξ mirrors the element order
  }
  CHECK(max_err < 1e-9); // same arithmetic up to summation order: round-off only
}

TEST_CASE("flat_joint: a broken interface under compression N resists a moment up to N Rbar") {
  FlatJointParameters fp = params(2);
  const double n_load = 1e4; // N/m, ~ 40 % of the bonded tensile capacity: a typical grain load
  double max_ratio = 0.0, last_ratio = 0.0, max_formula_err = 0.0;
  for (double theta : {1e-5, 1e-4, 1e-3, 1e-2, 5e-2, 2e-1}) {
    // Find the overlap that carries N at this relative rotation (bisection on a fresh contact).
    auto moment_for = [&](double overlap, double& fn) {
      FlatJointModel m(fp);
      Pair p = make_pair(-overlap);
      const std::size_t c = m.add_contact(p.k, FlatJointType::slit, sigma_c, cohesion);
      p.k.w2 = 0.5 * theta / dt;
      p.k.w1 = -0.5 * theta / dt;
      std::vector<BondBreak> br;
      const ContactForce f = m.update(c, p.k, dt, br);
      fn = normal_component(p, f);
      return f.m2; // F2 is along n, so M2 is the interface couple M_c
    };
    // Bracket: from an open gap θ Rbar + 1 µm (no contact) to a 10 µm overlap (F_n ≫ N).
    double lo = -(theta * radius + 1e-6), hi = 1e-5, fn = 0.0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      moment_for(mid, fn);
      (fn < n_load ? lo : hi) = mid;
    }
    const double mc = std::abs(moment_for(0.5 * (lo + hi), fn));
    const double ratio = mc / (n_load * radius);
    // Closed form when the contact zone ℓ = sqrt(2N/(k_n θ)) lies inside the outer element:
    // triangular traction, resultant at ℓ/3 from the edge, M = N (Rbar − ℓ/3).
    const double kn = fp.effective_modulus / (2.0 * radius);
    const double ell = std::sqrt(2.0 * n_load / (kn * theta));
    if (ell < radius) {
      max_formula_err = std::max(max_formula_err,
                                 std::abs(mc - n_load * (radius - ell / 3.0)) / (n_load * radius));
    }
    std::printf("FJ rocking theta=%.0e: Fn %.6g N/m, |Mc|/(N Rbar) = %.6f\n", theta, fn, ratio);
    max_ratio = std::max(max_ratio, ratio);
    last_ratio = ratio;
  }
  CHECK(max_ratio <= 1.0); // bounded by N·Rbar: the resultant cannot leave the interface
  // At θ = 0.2 the contact zone is ℓ = 41 µm, so M = N (Rbar − ℓ/3) = 0.945 N Rbar: the bound is
  // approached as the zone shrinks to the edge (the closed form below is the accuracy check).
  CHECK(last_ratio > 0.94);
  CHECK(max_formula_err < 1e-9); // bisection converged to round-off; closed form exact
}

TEST_CASE("flat_joint: gapped contacts carry no force until the gap closes; timestep stiffness") {
  FlatJointModel m(params(2));
  Pair p = make_pair(1e-6);
  const std::size_t c = m.add_contact(p.k, FlatJointType::gapped, sigma_c, cohesion);
  std::vector<BondBreak> br;
  ContactForce f = m.update(c, p.k, dt, br);
  CHECK(f.fx == 0.0);
  CHECK(f.fy == 0.0);
  CHECK(m.n_bonded_elements(c) == 0);
  set_gap(p, -1e-7);
  f = m.update(c, p.k, dt, br);
  const double expected = m.normal_stiffness(c) * 2.0 * m.interface_radius(c) * 1e-7;
  CHECK(std::abs(normal_component(p, f) - expected) / expected < 1e-9); // closed: full contact
  double kn, ks, kb;
  m.timestep_stiffness(c, kn, ks, kb);
  // Spec §3.8: K_n = k_n 2Rbar equals the linear model's E*·2 min(R)/(R1+R2) = E* for equal radii.
  CHECK(std::abs(kn - 30e9) / 30e9 < 1e-12);
  CHECK(std::abs(ks - 30e9 / 2.5) / 30e9 < 1e-12);
  CHECK(std::abs(kb - m.normal_stiffness(c) * std::pow(2.0 * radius, 3) / 12.0) / kb < 1e-12);
  CHECK(br.empty());
}

TEST_CASE("flat_joint: bad parameters are rejected with the parameter named") {
  auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const InvalidParameter& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  FlatJointParameters fp;
  fp.n_elements = 0;
  CHECK(message([&] {
          FlatJointModel m(fp);
        }).find("flat_joint.n_elements [-] = 0: must be >= 1") != std::string::npos);
  fp = {};
  fp.effective_modulus = -1.0;
  CHECK(message([&] {
          FlatJointModel m(fp);
        }).find("flat_joint.effective_modulus [Pa] = -1: must be > 0") != std::string::npos);
  fp = {};
  fp.stiffness_ratio = 0.0;
  CHECK(message([&] { FlatJointModel m(fp); }).find("flat_joint.stiffness_ratio") !=
        std::string::npos);
  FlatJointModel ok;
  Pair p = make_pair(0.0);
  CHECK(message([&] {
          ok.add_contact(p.k, FlatJointType::bonded, -5e6, 1e6);
        }).find("flat_joint.tensile_strength [Pa] = -5000000: must be > 0") != std::string::npos);
  CHECK(message([&] {
          ok.add_contact(p.k, FlatJointType::bonded, 5e6, 0.0);
        }).find("flat_joint.cohesion") != std::string::npos);
  CHECK(FlatJointParameters::info().size() == 8);
}

TEST_CASE("crack log: per-element and per-contact counts of flat-joint and smooth-joint breaks") {
  CrackLog log;
  ContactPairs pairs;
  pairs.push_back(3, 7, 0, 1);
  pairs.push_back(4, 9, 2, 3);
  UpdateContext ctx;
  ctx.step = 42;
  ctx.time = 1.5e-3;
  // Contact 0 breaks both elements (tension then shear), contact 1 one element in shear.
  record_breaks(log,
                {{0, 0, CrackMode::flat_joint_tension, 1.0, 2.0, 0.0, 1.0},
                 {0, 1, CrackMode::flat_joint_shear, 1.1, 2.0, 0.0, 1.0},
                 {1, 1, CrackMode::flat_joint_shear, 3.0, 4.0, 1.0, 0.0}},
                pairs, ctx);
  // An SJ break with the same batch index 0 is a different contact (other model family).
  record_breaks(log, {{0, 0, CrackMode::smooth_joint_tension, 5.0, 6.0, 0.0, 1.0}}, pairs, ctx);
  CHECK(log.n_events() == 4);
  CHECK(log.n_element_cracks(CrackMode::flat_joint_tension) == 1);
  CHECK(log.n_element_cracks(CrackMode::flat_joint_shear) == 2);
  CHECK(log.n_contact_cracks(CrackMode::flat_joint_tension) == 1); // contact 0's first break
  CHECK(log.n_contact_cracks(CrackMode::flat_joint_shear) == 1);   // contact 1 only
  CHECK(log.n_contact_cracks(CrackMode::smooth_joint_tension) == 1);
  CHECK(log.events()[0].contact_id == make_pair_key(3, 7));
  CHECK(log.events()[0].step == 42);
  CHECK(log.events()[0].time == 1.5e-3);
  CHECK(log.flat_joint_fraction(true) == doctest::Approx(0.75));
  CHECK(log.flat_joint_fraction(false) == doctest::Approx(2.0 / 3.0));
  CHECK(crack_mode_name(CrackMode::smooth_joint_shear) == "sj_shear");
}

// FlatJointModel::update_contacts (the batch loop: all-bonded contacts two at a time, the others
// through update()) against update() called contact by contact: forces, history, breaks and the
// energy sum must be bitwise the same, for a random mix of bonded, gapped and slit contacts under
// a random motion that breaks some elements, over several steps.
TEST_CASE("update_contacts is bitwise update() contact by contact") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ParticleStore p;
  constexpr int n = 64;
  for (int i = 0; i < n; ++i) // a row of touching, overlapping or gapped neighbours
    p.add(i * 2.0 * radius * (1.0 + 0.02 * u(rng)), 0.1 * radius * u(rng),
          radius * (1.0 + 0.1 * u(rng)), 2650.0);
  FlatJointModel batch, single;
  std::vector<std::uint32_t> i1, i2;
  for (std::uint32_t i = 0; i + 1 < n; ++i) {
    for (std::uint32_t j = i + 1; j < std::min<std::uint32_t>(n, i + 3); ++j) {
      const PairKinematics k = pair_kinematics(p, i, j);
      const double r = u(rng);
      const FlatJointType type = r < 0.4    ? FlatJointType::bonded
                                 : r < 0.7  ? FlatJointType::gapped
                                 : r < 0.85 ? FlatJointType::slit
                                            : FlatJointType::bonded;
      // low strengths on some contacts so that elements break during the steps
      const double s = r > 0.85 ? 2e5 : sigma_c;
      batch.add_contact(k, type, s, s);
      single.add_contact(k, type, s, s);
      i1.push_back(i);
      i2.push_back(j);
    }
  }
  const std::size_t nc = i1.size();
  std::vector<double> out_batch(4 * nc), out_single(4 * nc);
  std::vector<std::uint8_t> erase_batch(nc), erase_single(nc);
  std::size_t n_breaks = 0, n_open = 0;
  for (int step = 0; step < 40; ++step) {
    for (int i = 0; i < n; ++i) {
      p.vx[i] = 0.05 * u(rng), p.vy[i] = 0.05 * u(rng), p.omega[i] = 200.0 * u(rng);
      p.x[i] += p.vx[i] * dt * 20.0, p.y[i] += p.vy[i] * dt * 20.0;
    }
    std::vector<BondBreak> br_batch, br_single;
    double strain_b = 0.0, diss_b = 0.0, strain_s = 0.0, diss_s = 0.0;
    // Every other step also evaluates the strain energy (the snapshot steps of a platen test).
    const bool snap = step % 2 == 1;
    if (snap)
      batch.update_contacts<true, true>(0, nc, p, i1.data(), i2.data(), dt, 0.3, erase_batch.data(),
                                        out_batch.data(), br_batch, strain_b, diss_b);
    else
      batch.update_contacts<true, false>(0, nc, p, i1.data(), i2.data(), dt, 0.3,
                                         erase_batch.data(), out_batch.data(), br_batch, strain_b,
                                         diss_b);
    for (std::size_t c = 0; c < nc; ++c) {
      const PairKinematics k = pair_kinematics(p, i1[c], i2[c]);
      const ContactForce f =
          snap ? single.update<true, true>(c, k, dt, br_single, strain_s, diss_s)
               : single.update<true, false>(c, k, dt, br_single, strain_s, diss_s);
      out_single[4 * c] = f.fx, out_single[4 * c + 1] = f.fy;
      out_single[4 * c + 2] = f.m1, out_single[4 * c + 3] = f.m2;
      const double dx = k.x2 - k.x1, dy = k.y2 - k.y1;
      const double reach = k.r1 + k.r2 + 0.5 * std::min(k.r1, k.r2);
      if (dx * dx + dy * dy > reach * reach && !single.is_bonded(c))
        erase_single[c] = 1;
      else if (!single.is_bonded(c) && f.fx == 0.0 && f.fy == 0.0)
        ++n_open; // an open unbonded contact (the batch's pass 1b)
    }
    CHECK(std::memcmp(out_batch.data(), out_single.data(), out_batch.size() * sizeof(double)) == 0);
    CHECK(erase_batch == erase_single);
    CHECK(std::memcmp(&diss_b, &diss_s, sizeof(double)) == 0);
    // The strain energy is summed per lane, so it equals update()'s to round-off only.
    if (snap) {
      CHECK(strain_s > 0.0);
      CHECK(strain_b == doctest::Approx(strain_s).epsilon(1e-12));
    }
    REQUIRE(br_batch.size() == br_single.size());
    for (std::size_t b = 0; b < br_batch.size(); ++b) {
      CHECK(br_batch[b].contact == br_single[b].contact);
      CHECK(br_batch[b].element == br_single[b].element);
      CHECK(br_batch[b].mode == br_single[b].mode);
    }
    n_breaks += br_batch.size();
    for (std::size_t c = 0; c < nc; ++c) {
      const double tb = batch.bend_rotation(c), ts = single.bend_rotation(c);
      CHECK(std::memcmp(&tb, &ts, sizeof(double)) == 0);
      for (int e = 0; e < 2; ++e) {
        CHECK(batch.element_state(c, e) == single.element_state(c, e));
        const double a = batch.element_shear_force(c, e), b = single.element_shear_force(c, e);
        CHECK(std::memcmp(&a, &b, sizeof(double)) == 0);
      }
    }
  }
  CHECK(n_breaks > 0); // the rare path was exercised
  CHECK(n_open > 0);   // and the open unbonded one
}
