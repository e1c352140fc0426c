// ctest-labels: unit model
// Walls (walls.hpp): segment end points act as point contacts, moving walls push, the reaction on
// the wall balances the particles, a vessel keeps particles inside, and the stress measurement
// of a uniformly compressed assembly matches the wall pressure.
#include "dem_test_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace stratum::dem;

TEST_CASE("segment end point: a disk beyond the end is pushed radially from the end point") {
  LinearSimulation sim;
  LinearModel m;
  m.friction = 0.0;
  sim.walls().add_segment("stub", -1e-3, 0.0, 0.0, 0.0, m);
  // disk centre beyond end B = (0, 0), at 45 degrees, overlapping by 1e-8 m
  const double r = 0.25e-3, d = r - 1e-8;
  sim.particles().add(d / std::sqrt(2.0), d / std::sqrt(2.0), r, 2800.0);
  sim.settings().timestep = 1e-9;
  sim.compute_forces();
  const auto& p = sim.particles();
  const double f = 2.0 * m.effective_modulus * 1e-8; // k_n = 2 E* (§2.1) times overlap
  // 1e-6: the overlap 1e-8 m is a difference of ~2.5e-4 m numbers (rounding ~1e-20 m = 1e-12 rel).
  CHECK(p.fx[0] == doctest::Approx(f / std::sqrt(2.0)).epsilon(1e-6));
  CHECK(p.fy[0] == doctest::Approx(f / std::sqrt(2.0)).epsilon(1e-6));
  CHECK(sim.walls()[0].force_x == doctest::Approx(-p.fx[0]).epsilon(1e-12)); // reaction
  CHECK(sim.walls()[0].n_contacts == 1);
}

TEST_CASE("vessel keeps particles inside and reports its radial force") {
  LinearSimulation sim;
  LinearModel m;
  m.friction = 0.0;
  sim.walls().add_vessel("vessel", 0.0, 0.0, 2e-3, m);
  auto& p = sim.particles();
  p.add(1.5e-3, 0.0, 0.25e-3, 2800.0);
  p.vx[0] = 1.0; // flies outwards
  sim.settings().local_damping = 0.0;
  double max_r = 0.0;
  for (int s = 0; s < 10000; ++s) { // ~0.8 ms: there and back
    sim.step();
    max_r = std::max(max_r, std::hypot(p.x[0], p.y[0]) + p.radius[0]);
  }
  CHECK(p.vx[0] < 0.0);               // bounced back
  CHECK(max_r < 2e-3 * (1.0 + 1e-3)); // never more than a small overlap through the wall
  // Elastic bounce (alpha = 0): 1 %, the leapfrog error of a single impact with ~10 steps of
  // contact is O((omega dt)^2) of the impact energy, measured 0.35 %.
  CHECK(p.vx[0] == doctest::Approx(-1.0).epsilon(1e-2));
  // A shrinking vessel confines: radial force appears when it touches.
  p.vx[0] = p.vy[0] = 0.0;
  sim.walls()[0].radial_velocity = -5.0; // 2 mm - 1.75 mm at 5 m/s: ~50 us
  double radial = 0.0;
  for (int s = 0; s < 20000 && radial == 0.0; ++s) {
    sim.step();
    radial = sim.walls()[0].radial_force;
  }
  CHECK(radial > 0.0);
}

TEST_CASE("stress of the relaxed packing: box interior vs the wall pressure") {
  auto sim = test::relaxed_packing(1500, 4);
  const WallSet& w = sim->walls();
  const double side = w[0].bx - w[0].ax;
  const double p_walls = 0.25 * (-w[0].force_y + w[1].force_x + w[2].force_y - w[3].force_x) / side;
  const Stress2D s =
      sim->measure_stress(StressRegion::rectangle(w[3].ax, w[0].ay, w[1].ax, w[2].ay));
  const double p_inside = 0.5 * (s.xx + s.yy);
  MESSAGE("mean stress " << p_inside / 1e6 << " MPa, wall pressure " << p_walls / 1e6 << " MPa");
  // Static equilibrium: the mean stress of the whole box (wall contacts included) equals the mean
  // wall traction. 3 %: the packing is relaxed to an unbalanced-force ratio ~1e-3 only.
  CHECK(p_inside == doctest::Approx(p_walls).epsilon(0.03));
  CHECK(std::abs(s.xy - s.yx) < 0.03 * p_inside); // symmetric at equilibrium
  const Stress2D c = sim->measure_stress(
      StressRegion::circle(0.5 * side + w[3].ax, 0.5 * side + w[0].ay, 0.3 * side));
  // An interior circle of a random isotropic packing: same mean stress within 10 % (only ~400
  // contacts inside, so local fluctuations of several percent are expected).
  CHECK(0.5 * (c.xx + c.yy) == doctest::Approx(p_walls).epsilon(0.1));
}
