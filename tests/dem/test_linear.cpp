// ctest-labels: model verification
// LinearModel (keyword `linear`, spec dem.md §2): golden forces of the kernel, and the two-disk
// normal impact of spec §10.1 / issue 2 verification test 1 (duration and restitution).
#include "stratum/dem/models/linear.hpp"
#include "stratum/dem/simulation.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace stratum::dem;

TEST_CASE("linear kernel: golden normal, shear and moments") {
  // Disks R1 = 1 mm, R2 = 0.5 mm along x with 10 um overlap; 2 moves up at 0.1 m/s, both spin.
  const double E = 30e9, kappa = 2.5, mu = 0.5, dt = 1e-7;
  const double r1 = 1e-3, r2 = 0.5e-3, d = 1.49e-3, overlap = 1e-5;
  const double kn = E * 2.0 * r2 / (r1 + r2), ks = kn / kappa; // spec §2.1
  PairKinematics k{0.0, 0.0, 0.0, 0.0, 3.0, r1, d, 0.0, 0.0, 0.1, -2.0, r2};
  double fs = 0.0, strain = 0.0, friction = 0.0;
  const ContactForce f =
      linear_contact_force(k, kn, ks, 1.0 / ks, mu, dt, fs, true, strain, friction);
  // Contact point mid-overlap: d1 = R1 - overlap/2, d2 = R2 - overlap/2 (spec §2.2).
  const double d1 = r1 - 0.5 * overlap, d2 = r2 - 0.5 * overlap;
  // Shear increment du.t = [(v2 - v1).t - (w1 d1 + w2 d2)] dt with t = (0, 1) (spec §2.2).
  const double dds = (0.1 - (3.0 * d1 + (-2.0) * d2)) * dt;
  const double fn = kn * overlap, fs_expect = -ks * dds;
  // Tolerances: the closed forms are the same arithmetic in another order: 1e-12 relative.
  CHECK(f.fx == doctest::Approx(fn).epsilon(1e-12));
  CHECK(f.fy == doctest::Approx(fs_expect).epsilon(1e-12));
  CHECK(fs == doctest::Approx(fs_expect).epsilon(1e-12));
  // Moments: M2 = (x_c - x2) x F2 = -d2 * F_y; M1 = (x_c - x1) x (-F2) = -d1 * F_y.
  CHECK(f.m2 == doctest::Approx(-d2 * fs_expect).epsilon(1e-12));
  CHECK(f.m1 == doctest::Approx(-d1 * fs_expect).epsilon(1e-12));
  CHECK(strain ==
        doctest::Approx(0.5 * (fn * fn / kn + fs_expect * fs_expect / ks)).epsilon(1e-12));
  CHECK(friction == 0.0);

  SUBCASE("same frame, velocity and moments as the shared contact_kernel.hpp helpers") {
    const ContactFrame fr = make_frame(k);
    double ux, uy;
    relative_contact_velocity(k, fr, ux, uy);
    double fs_ref = -ks * (ux * fr.tx + uy * fr.ty) * dt;
    ContactForce ref;
    ref.fx = kn * (-fr.gap) * fr.nx + fs_ref * fr.tx;
    ref.fy = kn * (-fr.gap) * fr.ny + fs_ref * fr.ty;
    lever_arm_moments(k, fr, ref);
    // 1e-9 relative: the same quantities through a different operation order; the moments are
    // differences of products of ~1e-3 m lever arms, so allow a little more than for forces.
    CHECK(f.fx == doctest::Approx(ref.fx).epsilon(1e-12));
    CHECK(f.fy == doctest::Approx(ref.fy).epsilon(1e-12));
    CHECK(f.m1 == doctest::Approx(ref.m1).epsilon(1e-9));
    CHECK(f.m2 == doctest::Approx(ref.m2).epsilon(1e-9));
  }
  SUBCASE("swapping the pieces gives the same physical forces") {
    PairKinematics s{k.x2, k.y2, k.vx2, k.vy2, k.w2, k.r2, k.x1, k.y1, k.vx1, k.vy1, k.w1, k.r1};
    double fs2 = 0.0, e2 = 0.0, w2 = 0.0;
    const ContactForce g = linear_contact_force(s, kn, ks, 1.0 / ks, mu, dt, fs2, true, e2, w2);
    // force on the new piece 2 (old 1) is minus the old F2; moments swap; 1e-12: rounding only.
    CHECK(g.fx == doctest::Approx(-f.fx).epsilon(1e-12));
    CHECK(g.fy == doctest::Approx(-f.fy).epsilon(1e-12));
    CHECK(g.m1 == doctest::Approx(f.m2).epsilon(1e-12));
    CHECK(g.m2 == doctest::Approx(f.m1).epsilon(1e-12));
  }
  SUBCASE("Coulomb cap and slip dissipation") {
    double fsc = 0.9 * mu * fn; // close to the cap, the increment pushes it over
    PairKinematics fast = k;
    fast.vy2 = -50.0; // shear increment -k_s du.t > 0 pushes F_s past the cap
    double e3 = 0.0, w3 = 0.0;
    const ContactForce g = linear_contact_force(fast, kn, ks, 1.0 / ks, mu, dt, fsc, true, e3, w3);
    CHECK(std::abs(fsc) == doctest::Approx(mu * fn).epsilon(1e-14)); // exactly the cap
    CHECK(std::hypot(g.fx, g.fy) == doctest::Approx(fn * std::sqrt(1 + mu * mu)).epsilon(1e-12));
    CHECK(w3 > 0.0);
  }
  SUBCASE("open contact carries nothing and forgets its shear force") {
    PairKinematics open = k;
    open.x2 = r1 + r2 + 1e-9;
    double fso = 123.0, e4 = 1.0, w4 = 1.0;
    const ContactForce g = linear_contact_force(open, kn, ks, 1.0 / ks, mu, dt, fso, true, e4, w4);
    CHECK(g.fx == 0.0);
    CHECK(g.fy == 0.0);
    CHECK(fso == 0.0);
  }
}

TEST_CASE("linear batch: the frictionless pass gives the full update's forces") {
  // The genesis (mu = 0, no energy tracking) takes LinearBatch::update's frictionless pass,
  // which skips the shear update. Against the full two-lane pass (the energy-tracking update,
  // the same forces) with mu = 0: touching, open and odd-last pairs, spinning and sliding
  // grains, and a shear history left from a frictional phase (a zero cap forgets it). Exact:
  // the non-zero values are the same arithmetic, and the full pass's shear terms are signed
  // zeros, which compare equal. The scalar kernel is a second reference to round-off.
  ParticleStore p;
  const double r = 0.5e-3, rho = 2800.0;
  for (int k = 0; k < 7; ++k) // a row at 0.99 d spacing (touching), the last pair open
    p.add(k * 0.99 * 2.0 * r + (k == 6 ? 5.0 * r : 0.0), 0.03 * r * (k % 3), r * (1.0 + 0.1 * k),
          rho);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 0.01 * double(i), p.vy[i] = -0.02 * double(i), p.omega[i] = 3.0 - double(i);
  }
  LinearBatch batch;
  batch.model.friction = 0.0;
  for (std::uint32_t i = 0; i + 1 < p.size(); ++i)
    batch.add_contact(NewPair{i, i + 1, i, i + 1, 0.0}, p);
  for (std::size_t c = 0; c < batch.shear_force.size(); ++c)
    batch.shear_force[c] = 1e3 * (double(c) - 2.5); // history of an earlier frictional phase
  const std::vector<double> fs_before = batch.shear_force;
  std::vector<double> out(4 * batch.pairs.size(), -1.0), full(out);
  LinearBatch reference = batch;
  UpdateContext ctx;
  ctx.track_energy = false;
  BatchEnergy energy;
  const double dt = 1e-8;
  batch.update(p, dt, ctx, ForceSpan{out.data(), batch.pairs.size()}, energy);
  ctx.track_energy = true;
  reference.update(p, dt, ctx, ForceSpan{full.data(), batch.pairs.size()}, energy);
  for (std::size_t k = 0; k < out.size(); ++k) {
    INFO("force entry " << k);
    CHECK(out[k] == full[k]);
  }
  CHECK(batch.shear_force == reference.shear_force);
  std::size_t n_touching = 0;
  for (std::size_t c = 0; c < batch.pairs.size(); ++c) {
    const std::uint32_t a = batch.pairs.i1[c], b = batch.pairs.i2[c];
    const PairKinematics k{p.x[a], p.y[a], p.vx[a], p.vy[a], p.omega[a], p.radius[a],
                           p.x[b], p.y[b], p.vx[b], p.vy[b], p.omega[b], p.radius[b]};
    const double kn = batch.model.normal_stiffness(p.radius[a], p.radius[b]);
    const double ks = kn / batch.model.stiffness_ratio;
    double fs = fs_before[c], strain = 0.0, friction = 0.0;
    const ContactForce f =
        linear_contact_force(k, kn, ks, 1.0 / ks, 0.0, dt, fs, false, strain, friction);
    INFO("contact " << c);
    n_touching += f.fx != 0.0 ? 1 : 0;
    // 1e-12 relative: the lanes compute k_n as 2 E* min(R)^2 / (min(R) (R1 + R2)).
    CHECK(out[4 * c] == doctest::Approx(f.fx).epsilon(1e-12));
    CHECK(out[4 * c + 1] == doctest::Approx(f.fy).epsilon(1e-12));
    CHECK(out[4 * c + 2] == f.m1);
    CHECK(out[4 * c + 3] == f.m2);
    CHECK(batch.shear_force[c] == fs);
  }
  CHECK(n_touching == 5); // five touching pairs and one open one were compared
}

namespace {
struct ImpactResult {
  double duration, restitution, t_contact;
};

// Two equal disks approaching head-on at 2 v0; returns the contact duration (gap < 0), found
// with linear interpolation of the gap between steps, and the restitution v_out / v_in.
ImpactResult two_disk_impact(double alpha, double dt_fraction) {
  const double r = 0.25e-3, rho = 2800.0, v0 = 0.1;
  LinearSimulation sim;
  sim.linear_model().effective_modulus = 30e9;
  sim.linear_model().friction = 0.0;
  const double m = rho * std::numbers::pi * r * r, kn = 30e9; // equal radii: k_n = E* (§2.1)
  const double t_c = std::numbers::pi * std::sqrt(0.5 * m / kn);
  const double dt = dt_fraction * t_c;
  const double gap0 = 20.0 * 2.0 * v0 * dt;
  auto& p = sim.particles();
  p.add(0.0, 0.0, r, rho);
  p.add(2.0 * r + gap0, 0.0, r, rho);
  p.vx[0] = v0;
  p.vx[1] = -v0;
  sim.settings().timestep = dt;
  sim.settings().local_damping = alpha;
  sim.settings().skin = 10.0 * gap0;
  auto gap = [&] { return p.x[p.index_of(1)] - p.x[p.index_of(0)] - 2.0 * r; };
  double t_in = -1.0, t_out = -1.0, g_prev = gap();
  for (int s = 0; s < 100000 && t_out < 0.0; ++s) {
    sim.step();
    const double g = gap();
    const double t = sim.time();
    if (t_in < 0.0 && g < 0.0)
      t_in = t - dt * g / (g - g_prev);
    if (t_in >= 0.0 && g >= 0.0 && g_prev < 0.0)
      t_out = t - dt * g / (g - g_prev);
    g_prev = g;
  }
  const double v_out = p.vx[p.index_of(1)] - p.vx[p.index_of(0)];
  return ImpactResult{t_out - t_in, v_out / (2.0 * v0), t_c};
}
} // namespace

TEST_CASE("two-disk normal impact: duration pi sqrt(m*/k) and restitution (issue 2 test 1)") {
  // dt = t_c / 1000: the leapfrog duration error is O((omega dt)^2) ~ 1e-5, far below 0.5 %.
  const ImpactResult free = two_disk_impact(0.0, 1e-3);
  const double err_t = std::abs(free.duration / free.t_contact - 1.0);
  MESSAGE("impact duration error = " << err_t << " (duration " << free.duration
                                     << " s, pi sqrt(m*/k) = " << free.t_contact << " s)");
  MESSAGE("undamped restitution = " << free.restitution);
  CHECK(err_t < 0.005);                                          // issue 2: within 0.5 %
  CHECK(free.restitution == doctest::Approx(1.0).epsilon(1e-3)); // issue 2: 1 +- 1e-3
  for (double alpha : {0.3, 0.7}) {
    const ImpactResult damped = two_disk_impact(alpha, 1e-3);
    const double e_exact = std::sqrt((1.0 - alpha) / (1.0 + alpha)); // spec §1.3, §10.1
    const double err = std::abs(damped.restitution / e_exact - 1.0);
    MESSAGE("alpha = " << alpha << ": restitution " << damped.restitution << " vs " << e_exact
                       << ", error " << err);
    CHECK(err < 0.005); // issue 2: within 0.5 %
  }
}
