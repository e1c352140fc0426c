// ctest-labels: verification integration
// The coupled DEM block + FD ring (issue 6 verification items 1 and 2, spec continuum_coupling.md
// §4.3, §5.3): patch test (uniform stress stays uniform across the interface, no drift) and the
// power balance of the real adapters; plus the adapters' bad-input errors.
#include "coupled_block_fixture.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <iostream>

using namespace coupling_test;

TEST_CASE("patch test: a pre-stressed block coupled to the grid keeps the in-situ tractions") {
  BlockSetup s;
  CoupledBlock cb(s);
  cb.install();
  std::cout << "patch: servo steps " << cb.servo_steps << ", stress error " << cb.servo_error
            << ", particles " << cb.dem.particles().size() << "\n";
  // The servo stops at 0.2 % (its loop criterion); 1 % is the spec §5.2 installation target.
  REQUIRE(cb.servo_error < 0.01);
  cb.couple();
  const auto t0 = cb.side_tractions();
  cb.system->cycle(2000);
  const auto u_mid = cb.interface_displacements();
  cb.system->cycle(2000);
  const auto t = cb.side_tractions();
  const double target[4] = {s.sigma_x, s.sigma_x, s.sigma_y, s.sigma_y};
  double worst = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double e = std::abs(t[k] - target[k]) / target[k];
    worst = std::max(worst, e);
    std::cout << "patch: side " << k << " traction " << t[k] / 1e6 << " MPa (at switch "
              << t0[k] / 1e6 << "), target " << target[k] / 1e6 << " MPa, error " << e << "\n";
  }
  // Issue 6 item 1: mean traction on each side within 2 % of the applied stress.
  CHECK(worst < 0.02);
  // No drift: between cycles 2000 and 4000 no interface node moves by more than 1e-3 of the
  // elastic in-situ displacement scale sigma/E x L of the block (a drifting or leaking interface
  // keeps moving by a fraction of that scale). The settled displacement itself is reported: the
  // point forces of discrete contacts differ locally from the grid's consistent in-situ forces.
  const double scale = s.sigma_x / s.young * (cb.x_max - cb.x_min);
  const auto u_end = cb.interface_displacements();
  double drift = 0.0, settled = 0.0;
  for (std::size_t k = 0; k < u_end.size(); ++k) {
    drift = std::max(drift, std::abs(u_end[k] - u_mid[k]));
    settled = std::max(settled, std::abs(u_end[k]));
  }
  std::cout << "patch: interface displacement max " << settled << " m, change over the last 2000 "
            << "cycles " << drift << " m (scale " << scale << " m); dt " << cb.system->timestep()
            << " s (grid governs: " << cb.system->grid_governs_timestep() << "), DEM ratio "
            << cb.system->dem_ratio() << ", grid ratio " << cb.system->grid_ratio() << "\n";
  CHECK(drift < 1e-3 * scale);
}

TEST_CASE("energy: the power the segments give equals the power the nodes receive") {
  BlockSetup s;
  s.n_x = 8, s.n_y = 7, s.n_around = 12;
  CoupledBlock cb(s);
  cb.install();
  cb.couple();
  // Shake the block so that the interface carries real power both ways.
  auto& p = cb.dem.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 0.05 * std::sin(1.3 * static_cast<double>(i));
    p.vy[i] = 0.05 * std::cos(0.7 * static_cast<double>(i));
  }
  double dem_work0 = 0.0;
  for (std::size_t w : cb.walls)
    dem_work0 += cb.dem.walls()[w].work;
  double abs_work = 0.0;
  for (int c = 0; c < 1500; ++c) {
    cb.system->cycle(1);
    abs_work += std::abs(cb.system->last_power().segments) * cb.system->timestep();
  }
  const double diff = std::abs(cb.system->segment_work() - cb.system->node_work());
  std::cout << "energy: segment work " << cb.system->segment_work() << " J/m, node work "
            << cb.system->node_work() << " J/m, |diff| " << diff << ", sum |P| dt " << abs_work
            << ", worst per-cycle relative mismatch " << cb.system->max_power_mismatch()
            << ", cycles with DEM dt != grid dt " << cb.system->n_mismatched_cycles() << "\n";
  REQUIRE(abs_work > 0.0);
  // Round-off: the two sums hold the same products in a different order (~1e-16 each, a few
  // hundred terms per cycle), so 1e-12 of the gross work is round-off and nothing else.
  CHECK(diff < 1e-12 * abs_work);
  // The DEM books the walls' work on the particles (Wall::work, F . v_1 - M_1 omega per contact);
  // the interface walls received its negative. It differs from the coupler's F . v_w(xi) only by
  // the spin term omega F_s gap/2 (spec §4.3 "optional exact moment term"), gap/R ~ 1e-3 here.
  double dem_wall_work = -dem_work0;
  for (std::size_t w : cb.walls)
    dem_wall_work += cb.dem.walls()[w].work;
  const double spin_gap = std::abs(dem_wall_work + cb.system->segment_work());
  std::cout << "energy: DEM's record of the walls' work on the particles " << dem_wall_work
            << " J/m; + segment work = " << spin_gap << " J/m\n";
  // A few gap/R ~ 1e-3 of the gross work (see above); a wrong sign or a missing segment velocity
  // would give an O(1) gap.
  CHECK(spin_gap < 1e-2 * abs_work);
}

TEST_CASE("bad input: a DEM boundary off the grid, a static-mode grid, an open interface") {
  BlockSetup s;
  s.n_x = 6, s.n_y = 5, s.n_around = 12;
  CoupledBlock cb(s);
  cb.install(200);
  const auto b = cb.servo->box();
  // Grid built on a box 5 cm larger than the DEM region: the segments do not lie on its boundary.
  stratum::continuum::ContinuumModel off(
      stratum::continuum::make_ring_grid(
          cb.ring(b[0] - 0.05, b[2] - 0.05, b[1] + 0.05, b[3] + 0.05)),
      {stratum::continuum::TransverselyIsotropicConstants::isotropic(10e9, 0.25, 2600)});
  off.set_mass_mode(stratum::continuum::MassMode::dynamic);
  CHECK_THROWS_WITH_AS(stratum::coupling::CoupledSystem(cb.dem, off, cb.walls),
                       doctest::Contains("must lie on the grid's inner boundary"),
                       std::invalid_argument);
  stratum::continuum::ContinuumModel quasi(
      stratum::continuum::make_ring_grid(cb.ring(b[0], b[2], b[1], b[3])),
      {stratum::continuum::TransverselyIsotropicConstants::isotropic(10e9, 0.25, 2600)});
  CHECK_THROWS_WITH_AS(stratum::coupling::CoupledSystem(cb.dem, quasi, cb.walls),
                       doctest::Contains("mass mode must be dynamic"), std::invalid_argument);
  // Too few segments for the grid's interface nodes.
  quasi.set_mass_mode(stratum::continuum::MassMode::dynamic);
  std::vector<std::size_t> fewer(cb.walls.begin(), cb.walls.end() - 1);
  CHECK_THROWS_AS(stratum::coupling::CoupledSystem(cb.dem, quasi, fewer), std::invalid_argument);
  // An interface polyline with a repeated node does not close.
  std::vector<stratum::coupling::Vec2> open{{0, 0}, {1, 0}, {1, 0}, {0, 1}};
  stratum::dem::LinearSimulation sim;
  CHECK_THROWS(
      stratum::coupling::DemWallView::add_interface_walls(sim, open, stratum::dem::LinearModel{}));
}

TEST_CASE("exchange interval: the patch test with exchanges every 1, 2 and 4 cycles") {
  // The speed/error knob of InterfaceCoupler (issue 6 "its effect is measured"): between
  // exchanges the segments keep their last velocities and the nodes their last forces.
  for (int interval : {1, 2, 4}) {
    BlockSetup s;
    CoupledBlock cb(s);
    cb.install();
    cb.couple(interval);
    cb.system->cycle(4000);
    const auto t = cb.side_tractions();
    const double target[4] = {s.sigma_x, s.sigma_x, s.sigma_y, s.sigma_y};
    double worst = 0.0;
    for (int k = 0; k < 4; ++k)
      worst = std::max(worst, std::abs(t[k] - target[k]) / target[k]);
    std::cout << "exchange interval " << interval << ": worst side traction error " << worst
              << ", DEM ratio " << cb.system->dem_ratio() << ", grid ratio "
              << cb.system->grid_ratio() << ", cost (DEM, grid, coupling) " << cb.system->cost().dem
              << ", " << cb.system->cost().grid << ", " << cb.system->cost().coupling << " s\n";
    // Measured: intervals 1 and 2 keep the patch-test tolerance of 2 % (issue 6 item 1); at 4 the
    // lagged exchange with stiff ball-wall contacts goes unstable (traction error > 100 %), so the
    // knob is only safe at 1-2 here: the safe range is asserted, 4 is reported.
    if (interval <= 2)
      CHECK(worst < 0.02);
  }
}
