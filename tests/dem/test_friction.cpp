// ctest-labels: verification
// Friction and rolling (issue 2 verification test 4, spec dem.md §10.2): a disk pressed on a wall
// with N starts to slide exactly at mu N; a disk rolling without slip accumulates no shear.
#include "stratum/dem/simulation.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace stratum::dem;

namespace {
struct Slide {
  double displacement; ///< x displacement at the end [m]
  double shear;        ///< |tangential wall force| at the end [N/m]
  double vx;           ///< velocity at the end [m/s]
};

// A disk (R = 0.25 mm) pressed on a floor segment (mu = 0.5) by N, rotation locked (zero inverse
// inertia, so a push at the centre cannot make it roll), pushed along x by T ramped from 0 to
// t_ratio mu N over 4000 steps and then held for 4000 steps, alpha = 0.7.
Slide push(double t_ratio) {
  const double r = 0.25e-3, estar = 30e9, mu = 0.5, n_force = 1000.0;
  LinearSimulation sim;
  LinearModel floor;
  floor.effective_modulus = estar;
  floor.friction = mu;
  sim.walls().add_segment("floor", -0.1, 0.0, 0.1, 0.0, floor);
  auto& p = sim.particles();
  const double overlap = n_force / (2.0 * estar); // ball-wall k_n = 2 E* (§2.1): at equilibrium
  p.add(0.0, r - overlap, r, 2800.0);
  p.fy_applied[0] = -n_force;
  p.inv_inertia[0] = 0.0;
  sim.settings().local_damping = 0.7;
  const int ramp = 4000, hold = 4000;
  for (int s = 0; s < ramp + hold; ++s) {
    p.fx_applied[0] = t_ratio * mu * n_force * std::min(1.0, double(s) / ramp);
    sim.step();
  }
  return Slide{p.x[0], std::abs(sim.walls()[0].force_x), p.vx[0]};
}
} // namespace

TEST_CASE("friction: sliding starts at mu N (issue 2 test 4)") {
  const double mu_n = 0.5 * 1000.0;
  const double ks = 2.0 * 30e9 / 2.5;
  const Slide below = push(0.99);
  const Slide above = push(1.01);
  MESSAGE("T = 0.99 mu N: displacement " << below.displacement << " m (elastic T/k_s = "
                                         << 0.99 * mu_n / ks << "), wall shear " << below.shear);
  MESSAGE("T = 1.01 mu N: displacement " << above.displacement << " m, wall shear " << above.shear
                                         << " (mu N = " << mu_n << "), relative error "
                                         << above.shear / mu_n - 1.0);
  // Below the limit the disk stays where the elastic shear spring holds it: 1e-3 allows for the
  // damped ringing left after the ramp (the spring displacement itself is T/k_s).
  CHECK(below.displacement == doctest::Approx(0.99 * mu_n / ks).epsilon(1e-3));
  CHECK(below.shear == doctest::Approx(0.99 * mu_n).epsilon(1e-3));
  // Above it the disk slides: it has moved far beyond the elastic range and keeps accelerating,
  // while the wall carries exactly mu N (the Coulomb cap; 1e-9: rounding of N at equilibrium).
  CHECK(above.displacement > 100.0 * mu_n / ks);
  CHECK(above.vx > 0.0);
  CHECK(above.shear == doctest::Approx(mu_n).epsilon(1e-9));
}

TEST_CASE("friction: a disk rolling without slip accumulates no shear (issue 2 test 4)") {
  const double r = 0.25e-3, estar = 30e9, n_force = 1000.0, v = 0.5;
  LinearSimulation sim;
  LinearModel floor;
  floor.effective_modulus = estar;
  floor.friction = 0.5;
  sim.walls().add_segment("floor", -0.1, 0.0, 0.1, 0.0, floor);
  auto& p = sim.particles();
  const double overlap = n_force / (2.0 * estar);
  p.add(0.0, r - overlap, r, 2800.0);
  p.fy_applied[0] = -n_force;
  // Rolling: the contact point (mid-overlap, d = R - overlap/2 below the centre) is at rest:
  // v + omega d = 0 (spec §2.2).
  const double d = r - 0.5 * overlap;
  p.vx[0] = v;
  p.omega[0] = -v / d;
  sim.settings().local_damping = 0.0;
  const int n = 20000;
  double worst = 0.0;
  for (int s = 0; s < n; ++s) {
    sim.step();
    worst = std::max(worst, std::abs(sim.walls()[0].force_x));
  }
  MESSAGE("rolled " << p.x[0] << " m; largest shear force " << worst << " N/m (mu N = 500)");
  CHECK(p.x[0] == doctest::Approx(v * sim.time()).epsilon(1e-9)); // it really rolled
  // No shear displacement: the only shear force is rounding (1e-9 of mu N ~ k_s x 1e-20 m).
  CHECK(worst < 1e-9 * 500.0);

  SUBCASE("the same disk sliding without spin does accumulate shear") {
    LinearSimulation s2;
    s2.walls().add_segment("floor", -0.1, 0.0, 0.1, 0.0, floor);
    auto& q = s2.particles();
    q.add(0.0, r - overlap, r, 2800.0);
    q.fy_applied[0] = -n_force;
    q.vx[0] = v;
    s2.settings().local_damping = 0.0;
    s2.step();
    s2.step();
    CHECK(std::abs(s2.walls()[0].force_x) > 1.0);
  }
}
