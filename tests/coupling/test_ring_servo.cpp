// ctest-labels: verification integration
// RingServo (issue 6 ring-shaped DEM region; ring_servo.hpp): a disc of disks with linear
// contacts packed in a circular vessel (dem::pack_specimen, as the tunnel scenario's ring), the
// interface a polygon tangent to the vessel circle; the in-situ stress installed by the affine
// stretch of the polygon, then the grid built on the stretched polygon (HoleShape::ellipse) and
// coupled. The in-situ state must be an equilibrium of the coupled system: the mean stress of the
// region stays at the target after the switch.
//
// History: the first version cut the disc out of a square box packing. Its rough boundary (the
// disks' outer edges up to a radius inside the enveloping circle) made the servo close the circle
// by ~2 % strain, compacting a loose skin; the packing kept compacting after the servo reached its
// stress (ratio 2e-3), and after the switch the region lost all its stress, with the segments
// fixed and without the grid too (measured: wall forces 3.6e7 -> 0 N/m in 5,000 steps, energy
// balance closed, i.e. the packing's own collapse, not the coupling). Packed against the final
// circle (spec continuum_coupling.md §4.5 item 2: "generate the assembly against the final
// walls") the region is at rest when the servo stops.
#include "stratum/continuum/continuum_model.hpp"
#include "stratum/continuum/grid.hpp"
#include "stratum/coupling/coupled_system.hpp"
#include "stratum/coupling/dem_wall_view.hpp"
#include "stratum/coupling/interface_stress.hpp"
#include "stratum/coupling/ring_servo.hpp"
#include "stratum/dem/genesis.hpp"
#include "stratum/dem/simulation.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <numbers>
#include <vector>

using namespace stratum;

namespace {

struct Disc {
  dem::LinearSimulation dem;
  std::vector<std::size_t> walls;
  std::vector<coupling::Vec2> nodes;
  double radius = 0.0; ///< circle of the polygon's nodes [m]
};

constexpr int kAround = 32;

// pack_specimen in a 1.2 m vessel (radii 2-3.3 cm, ~400 disks, 0.1 MPa locked-in), then linear
// contacts of friction 0.5; the polygon of kAround segments tangent to the vessel circle (nodes at
// R / cos(pi / n): no segment cuts into a disk touching the vessel).
void make_disc(Disc& d, double wall_friction) {
  dem::GenesisParameters g;
  g.shape = dem::VesselShape::circle;
  g.diameter = 1.2;
  g.min_radius = 0.02;
  g.density = 2600.0;
  g.effective_modulus = 10e9;
  g.porosity_tolerance = 0.03;
  g.seed = 1;
  const dem::Packing pk = dem::pack_specimen(g);
  for (std::size_t i = 0; i < pk.x.size(); ++i)
    d.dem.particles().add(pk.x[i], pk.y[i], pk.radius[i], 2600.0);
  d.dem.linear_model().effective_modulus = 10e9;
  d.dem.linear_model().friction = 0.5;
  dem::LinearModel wall = d.dem.linear_model();
  wall.friction = wall_friction;
  d.radius = 0.5 * g.diameter / std::cos(std::numbers::pi / kAround);
  for (int k = 0; k < kAround; ++k) {
    const double phi = 2.0 * std::numbers::pi * k / kAround;
    d.nodes.push_back({d.radius * std::cos(phi), d.radius * std::sin(phi)});
  }
  d.walls = coupling::DemWallView::add_interface_walls(d.dem, d.nodes, wall);
}

// Mean compressive stress {xx, yy, xy} of the disc from the segment forces and the polygon p
// (Love's formula over the boundary, independent of the servo's own bookkeeping) [Pa].
std::array<double, 3> boundary_stress(const Disc& d, const std::vector<coupling::Vec2>& p) {
  std::array<double, 3> m{0, 0, 0};
  double area = 0.0;
  const std::size_t n = p.size();
  for (std::size_t k = 0; k < n; ++k) {
    const coupling::Vec2 a = p[k], b = p[(k + 1) % n];
    area += 0.5 * (a.x * b.y - b.x * a.y);
    const dem::Wall& w = d.dem.walls()[d.walls[k]];
    const double mx = 0.5 * (a.x + b.x), my = 0.5 * (a.y + b.y);
    m[0] += w.force_x * mx, m[1] += w.force_y * my, m[2] += 0.5 * (w.force_x * my + w.force_y * mx);
  }
  return {m[0] / area, m[1] / area, m[2] / area};
}

// Installs the servo's targets; returns the servo steps. The tunnel scenario's criterion: stress
// within stress.tolerance (1 %) and the DEM ratio below 1e-3 (at rest, not still compacting).
std::uint64_t install(Disc& d, coupling::RingServo& servo, std::uint64_t max_steps) {
  std::uint64_t steps = 0;
  for (; steps < max_steps; ++steps) {
    servo.update();
    d.dem.step();
    if (steps > 200 && steps % 50 == 0 && servo.max_stress_error() < 0.01 &&
        d.dem.unbalanced_force_ratio() < 1e-3)
      break;
  }
  return steps;
}

// Builds the grid on the servo's stretched circle and runs the coupled system to ratio 1e-4;
// returns the region's mean stress from the segment contacts the coupler transferred and the
// stress measured inside r < R/2 (dem::measure_stress), {xx, yy, xy} each.
std::array<std::array<double, 3>, 2> couple(Disc& d, const coupling::RingServo& servo, double sx,
                                            double sy, double wall_friction) {
  const auto s = servo.stretch();
  continuum::RingGridSpec rs;
  rs.hole_shape = continuum::HoleShape::ellipse;
  rs.hole_half_width = s[0], rs.hole_half_height = s[1], rs.hole_shear = s[2];
  rs.x_min = rs.y_min = -4.0, rs.x_max = rs.y_max = 4.0;
  rs.n_around = kAround, rs.n_radial = 6, rs.grading = 2.0;
  continuum::ContinuumModel grid(
      continuum::make_ring_grid(rs),
      {continuum::TransverselyIsotropicConstants::isotropic(10e9, 0.25, 2600.0)});
  grid.set_mass_mode(continuum::MassMode::dynamic);
  grid.set_in_situ_stress(-sx, -sy, -0.25 * (sx + sy));
  for (int n : grid.grid().outer_nodes)
    grid.fix(n, true, true);
  for (std::size_t w : d.walls)
    d.dem.walls()[w].contact.friction = wall_friction;
  for (std::size_t i = 0; i < d.dem.particles().size(); ++i)
    d.dem.particles().vx[i] = d.dem.particles().vy[i] = d.dem.particles().omega[i] = 0.0;
  // Throws if the segments' ends are not on the grid's hole nodes.
  coupling::CoupledSystem system(d.dem, grid, d.walls);
  const auto eq = system.solve(1e-4, 40000, 500);
  const std::array<double, 3> mc = coupling::interface_mean_stress(system);
  std::cout << "  coupled, " << eq.steps << " cycles: mean stress " << mc[0] << " " << mc[1] << " "
            << mc[2] << " Pa, ratio " << system.combined_ratio() << "\n";
  CHECK(eq.converged);
  const dem::Stress2D in =
      d.dem.measure_stress(dem::StressRegion::circle(0.0, 0.0, 0.5 * d.radius));
  std::cout << "  interior (r < R/2) stress " << in.xx << " " << in.yy << " " << in.xy << " Pa\n";
  return {mc, std::array<double, 3>{in.xx, in.yy, in.xy}};
}

} // namespace

TEST_CASE("ring servo: isotropic in-situ stress on a disc; the grid on the stretched circle") {
  const double p0 = 5e6;
  Disc d;
  // Rough segments throughout (the tunnel scenario's ring: the rock's friction, ring_servo.hpp).
  make_disc(d, 0.5);
  coupling::RingServoSettings ss;
  ss.sigma_x = ss.sigma_y = p0, ss.max_velocity = 0.2;
  coupling::RingServo servo(d.dem, d.walls, d.nodes, 0.0, 0.0, d.radius, ss);
  const std::uint64_t steps = install(d, servo, 60000);
  const auto s = servo.stretch();
  const auto m = boundary_stress(d, servo.node_positions());
  std::cout << "ring servo: " << d.dem.particles().size() << " disks, R " << d.radius << " m, "
            << steps << " steps, error " << servo.max_stress_error() << ", ratio "
            << d.dem.unbalanced_force_ratio() << ", stretch a " << s[0] << " b " << s[1] << " s "
            << s[2] << ", boundary stress " << m[0] << " " << m[1] << " " << m[2] << " Pa\n";
  CHECK(steps < 60000);
  CHECK(servo.max_stress_error() < 0.01);
  // The boundary sum one step later (forces and polygon of the current step) agrees with the
  // servo's within the step-to-step fluctuation of a small unbonded packing (measured < 1 %).
  CHECK(m[0] == doctest::Approx(p0).epsilon(0.03));
  CHECK(m[1] == doctest::Approx(p0).epsilon(0.03));
  // Compression closes the circle: both semi-axes below R.
  CHECK(s[0] < d.radius);
  CHECK(s[1] < d.radius);

  const auto mc = couple(d, servo, p0, p0, 0.5)[0];
  // The in-situ state is an equilibrium of the coupled system: the mean stress stays at p0 within
  // 3 % (the servo's 1 % plus the settling of the unbonded packing at the switch).
  CHECK(mc[0] == doctest::Approx(p0).epsilon(0.03));
  CHECK(mc[1] == doctest::Approx(p0).epsilon(0.03));
  CHECK(std::abs(mc[2]) < 0.03 * p0);
}

TEST_CASE("ring servo: lambda = 2, rough segments carry the shear part of the traction") {
  // sigma_x = 2 sigma_y, mean 5 MPa. A circle under a uniform stress needs the boundary shear
  // (sigma_x - sigma_y) sin phi cos phi, at most 1/3 of the normal traction here, below the
  // friction 0.5; frictionless segments load the disc by the normal traction alone.
  const double sx = 6.67e6, sy = 3.33e6;
  std::array<double, 2> interior_ratio{};
  for (int rough = 0; rough < 2; ++rough) {
    Disc d;
    make_disc(d, rough ? 0.5 : 0.0);
    coupling::RingServoSettings ss;
    ss.sigma_x = sx, ss.sigma_y = sy, ss.max_velocity = 0.2;
    coupling::RingServo servo(d.dem, d.walls, d.nodes, 0.0, 0.0, d.radius, ss);
    const std::uint64_t steps = install(d, servo, 60000);
    std::cout << (rough ? "rough" : "frictionless") << " segments, lambda 2: " << steps
              << " steps, error " << servo.max_stress_error() << ", ratio "
              << d.dem.unbalanced_force_ratio() << "\n";
    CHECK(steps < 60000);
    const auto r = couple(d, servo, sx, sy, rough ? 0.5 : 0.0);
    if (rough) {
      // The mean stress stays at the target after the switch: 3 % as at lambda = 1 (measured
      // -2.7 % and +1.2 %).
      CHECK(r[0][0] == doctest::Approx(sx).epsilon(0.03));
      CHECK(r[0][1] == doctest::Approx(sy).epsilon(0.03));
      CHECK(std::abs(r[0][2]) < 0.03 * sx);
    }
    interior_ratio[static_cast<std::size_t>(rough)] = r[1][0] / r[1][1];
  }
  // Inside r < R/2 the rough boundary gives the in-situ anisotropy: sigma_xx / sigma_yy within
  // 30 % of 2 (measured 2.39; the interior of this 400-disk packing reads 6 % anisotropic at
  // lambda = 1, and its absolute level 15 % above the boundary's, the measurement's own bias),
  // the frictionless one does not (measured 3.17: the normal traction alone concentrates the
  // load along x).
  CHECK(interior_ratio[1] == doctest::Approx(sx / sy).epsilon(0.3));
  CHECK(interior_ratio[0] > interior_ratio[1]);
}

TEST_CASE("ring servo: state round trip and bad input") {
  Disc d;
  make_disc(d, 0.0);
  coupling::RingServoSettings ss;
  ss.sigma_x = ss.sigma_y = 1e6;
  coupling::RingServo servo(d.dem, d.walls, d.nodes, 0.0, 0.0, d.radius, ss);
  for (int k = 0; k < 50; ++k) {
    servo.update();
    d.dem.step();
  }
  const coupling::RingServoState st = servo.state();
  coupling::RingServo other(d.dem, d.walls, d.nodes, 0.0, 0.0, d.radius, ss);
  other.restore(st);
  CHECK(other.stretch() == servo.stretch());
  CHECK(other.max_rate() == servo.max_rate());
  coupling::RingServoState bad = st;
  bad.stretch[2] = 2.0 * bad.stretch[0]; // not positive definite: the nodes would turn over
  CHECK_THROWS_AS(other.restore(bad), std::invalid_argument);

  auto off = d.nodes;
  off[3].x += 0.01;
  CHECK_THROWS_WITH_AS(coupling::RingServo(d.dem, d.walls, off, 0.0, 0.0, d.radius, ss),
                       doctest::Contains("not on the circle"), std::invalid_argument);
  std::vector<std::size_t> few(d.walls.begin(), d.walls.begin() + 4);
  CHECK_THROWS_AS(coupling::RingServo(d.dem, few, d.nodes, 0.0, 0.0, d.radius, ss),
                  std::invalid_argument);
}
