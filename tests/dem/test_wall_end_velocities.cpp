// ctest-labels: unit model
// Segment walls with end-point velocities (walls.hpp, issue 6; spec continuum_coupling.md §4.3):
// the wall velocity at a point is (1 - xi) v_a + xi v_b, the segment spins at
// ((B - A) x (v_b - v_a)) / L^2, equal end velocities reproduce the rigidly translating wall
// exactly, and each wall contact reports its wall point, the force on the wall and k_n + k_s.
#include "stratum/dem/simulation.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <exception>

using namespace stratum::dem;

TEST_CASE("end velocities: interpolated wall velocity and spin") {
  WallSet ws;
  LinearModel m;
  const std::size_t w = ws.add_segment("s", 0.0, 0.0, 2.0, 0.0, m);
  ws.set_segment_motion(w, 0.0, 0.0, 2.0, 0.0, 1.0, 0.0, 3.0, 4.0);
  double ux, uy;
  ws.velocity_at(w, 0.5, 0.0, ux, uy); // xi = 0.25
  CHECK(ux == doctest::Approx(1.5));
  CHECK(uy == doctest::Approx(1.0));
  ws.velocity_at(w, 7.0, 0.0, ux, uy); // beyond B: clamped to xi = 1
  CHECK(ux == doctest::Approx(3.0));
  CHECK(uy == doctest::Approx(4.0));
  // (B - A) x (v_b - v_a) / L^2 = (2 * 4 - 0 * 2) / 4 = 2 rad/s
  CHECK(ws.angular_velocity(w) == doctest::Approx(2.0));
  ws.move(0.5); // each end moves with its own velocity
  CHECK(ws[w].ax == doctest::Approx(0.5));
  CHECK(ws[w].bx == doctest::Approx(3.5));
  CHECK(ws[w].by == doctest::Approx(2.0));
  CHECK_THROWS_AS(ws.set_segment_motion(w, 1.0, 1.0, 1.0, 1.0, 0, 0, 0, 0), std::exception);
  const std::size_t v = ws.add_vessel("v", 0.0, 0.0, 1.0, m);
  CHECK_THROWS_AS(ws.set_segment_motion(v, 0, 0, 1, 0, 0, 0, 0, 0), std::exception);
}

namespace {
// A disk pressed onto a horizontal floor that slides and sinks; the floor moves either as a rigid
// translation (vx, vy) or with the same velocity given at both ends.
std::vector<double> run_floor(bool end_velocities) {
  LinearSimulation sim;
  LinearModel m;
  m.friction = 0.3;
  const std::size_t w = sim.walls().add_segment("floor", -1e-3, 0.0, 1e-3, 0.0, m);
  if (end_velocities)
    sim.walls().set_segment_motion(w, -1e-3, 0.0, 1e-3, 0.0, 0.01, 0.002, 0.01, 0.002);
  else
    sim.walls()[w].vx = 0.01, sim.walls()[w].vy = 0.002;
  sim.particles().add(0.0, 0.25e-3 - 1e-7, 0.25e-3, 2800.0);
  sim.settings().timestep = 1e-8;
  std::vector<double> out;
  for (int s = 0; s < 300; ++s) {
    sim.step();
    out.push_back(sim.particles().fx[0]);
    out.push_back(sim.particles().fy[0]);
    out.push_back(sim.particles().omega[0]);
  }
  return out;
}
} // namespace

TEST_CASE("end velocities: equal end velocities reproduce the translating wall") {
  const auto a = run_floor(false), b = run_floor(true);
  REQUIRE(a.size() == b.size());
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    worst = std::max(worst, std::abs(a[k] - b[k]));
    scale = std::max(scale, std::abs(a[k]));
  }
  REQUIRE(scale > 0.0);
  // Same arithmetic up to the order of the end-point update (A + v dt for each end instead of a
  // shared dx): round-off of 1e-3 m coordinates, 1e-16 relative, amplified by 1/overlap.
  CHECK(worst <= 1e-6 * scale);
}

TEST_CASE("wall contact record: point, force on the wall, stiffness") {
  LinearSimulation sim;
  LinearModel m;
  m.friction = 0.0;
  sim.walls().add_segment("floor", -1e-3, 0.0, 1e-3, 0.0, m);
  sim.particles().add(0.3e-3, 0.25e-3 - 1e-7, 0.25e-3, 2800.0);
  sim.settings().timestep = 1e-9;
  sim.compute_forces();
  REQUIRE(sim.n_wall_pairs() == 1);
  const WallContactRecord r = sim.wall_contact(0);
  CHECK(r.wall == 0);
  CHECK(r.x == doctest::Approx(0.3e-3));
  CHECK(r.y == doctest::Approx(0.0));
  CHECK(r.force_x == doctest::Approx(-sim.particles().fx[0]));
  CHECK(r.force_y == doctest::Approx(-sim.particles().fy[0]));
  CHECK(r.force_y < 0.0); // the particle pushes the floor down
  const double kn = m.wall_normal_stiffness();
  CHECK(r.stiffness == doctest::Approx(kn + kn / m.stiffness_ratio));
}
