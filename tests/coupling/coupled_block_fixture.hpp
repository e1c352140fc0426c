#pragma once
// A small coupled system for the coupling tests (issue 6 verification items 1 and 2): a hex lattice
// of equal disks with linear contacts fills a rectangle whose boundary is divided into the
// interface segments; a BoxServo installs (sigma_x, sigma_y); then a ring grid is built on the
// post-installation box and the segments are handed to the grid (spec §5.2, §5.3).
// Every lattice contact stays compressed under the stresses used (the three contact directions of
// a hex lattice carry sigma_yy = 1.5 f_60/(...) and sigma_xx = (f_0 + f_60/2)/(...), positive for
// 0.5 <= sigma_x/sigma_y <= 2), and a triangular lattice of normal springs is rigid, so the block
// behaves as a bonded, unbreakable, unlayered solid without depending on the bond models.
#include "stratum/continuum/continuum_model.hpp"
#include "stratum/continuum/grid.hpp"
#include "stratum/coupling/box_servo.hpp"
#include "stratum/coupling/coupled_system.hpp"
#include "stratum/coupling/dem_wall_view.hpp"
#include "stratum/dem/simulation.hpp"

#include <cmath>
#include <memory>
#include <vector>

namespace coupling_test {

using namespace stratum;

struct BlockSetup {
  double radius = 0.1;                  ///< disk radius [m]
  int n_x = 14;                         ///< disks per even row
  int n_y = 13;                         ///< rows
  double modulus = 10e9;                ///< contact E* [Pa] (k_n = E* ball-ball, 2 E* ball-wall)
  double sigma_x = 10e6, sigma_y = 6e6; ///< in-situ compression [Pa]
  int n_around = 20;                    ///< interface segments (rectangle: even)
  int n_radial = 6;
  double young = 10e9, poisson = 0.25, density = 2600; ///< grid (isotropic)
};

struct CoupledBlock {
  BlockSetup setup;
  dem::LinearSimulation dem;
  std::vector<std::size_t> walls;
  std::unique_ptr<coupling::BoxServo> servo;
  std::unique_ptr<continuum::ContinuumModel> grid;
  std::unique_ptr<coupling::CoupledSystem> system;
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  std::vector<int> side_of; ///< per segment: 0 left, 1 right, 2 bottom, 3 top (set by couple())
  std::uint64_t servo_steps = 0;
  double servo_error = 0;

  explicit CoupledBlock(BlockSetup s) : setup(s) {}

  continuum::RingGridSpec ring(double x0, double y0, double x1, double y1) const {
    continuum::RingGridSpec r;
    r.hole_shape = continuum::HoleShape::rectangle;
    r.center_x = 0.5 * (x0 + x1), r.center_y = 0.5 * (y0 + y1);
    r.hole_half_width = 0.5 * (x1 - x0), r.hole_half_height = 0.5 * (y1 - y0);
    // Outer box twice the block (the paper's 80 m around 40 m).
    r.x_min = r.center_x - (x1 - x0), r.x_max = r.center_x + (x1 - x0);
    r.y_min = r.center_y - (y1 - y0), r.y_max = r.center_y + (y1 - y0);
    r.n_around = setup.n_around, r.n_radial = setup.n_radial, r.grading = 2.0;
    return r;
  }

  /// Lattice, segments, servo to the in-situ stress. Returns the servo's final stress error.
  void install(std::uint64_t max_steps = 30000) {
    const double R = setup.radius, h = std::sqrt(3.0) * R;
    for (int j = 0; j < setup.n_y; ++j) {
      const int n = (j % 2 == 0) ? setup.n_x : setup.n_x - 1;
      for (int i = 0; i < n; ++i)
        dem.particles().add(R + (j % 2) * R + 2.0 * R * i, R + h * j, R, setup.density);
    }
    x_min = 0.0, x_max = 2.0 * R * setup.n_x, y_min = 0.0, y_max = 2.0 * R + h * (setup.n_y - 1);
    dem.linear_model().effective_modulus = setup.modulus;
    dem.linear_model().friction = 0.5;
    dem::LinearModel wall_contact = dem.linear_model();
    const continuum::Grid g0 = continuum::make_ring_grid(ring(x_min, y_min, x_max, y_max));
    std::vector<coupling::Vec2> nodes;
    for (int n : g0.inner_nodes)
      nodes.push_back({g0.x[n], g0.y[n]});
    walls = coupling::DemWallView::add_interface_walls(dem, nodes, wall_contact);
    coupling::BoxServoSettings ss;
    ss.sigma_x = setup.sigma_x, ss.sigma_y = setup.sigma_y, ss.max_velocity = 0.05;
    servo = std::make_unique<coupling::BoxServo>(dem, walls, nodes, x_min, y_min, x_max, y_max, ss);
    for (servo_steps = 0; servo_steps < max_steps; ++servo_steps) {
      servo->update();
      dem.step();
      if (servo_steps > 200 && servo_steps % 50 == 0 && servo->max_stress_error() < 2e-3 &&
          dem.unbalanced_force_ratio() < 1e-5)
        break;
    }
    servo_error = servo->max_stress_error();
  }

  /// Builds the grid on the post-installation box, calms the particles and couples.
  void couple(int exchange_interval = 1) {
    const auto b = servo->box();
    x_min = b[0], x_max = b[1], y_min = b[2], y_max = b[3];
    grid = std::make_unique<continuum::ContinuumModel>(
        continuum::make_ring_grid(ring(x_min, y_min, x_max, y_max)),
        std::vector<continuum::TransverselyIsotropicConstants>{
            continuum::TransverselyIsotropicConstants::isotropic(setup.young, setup.poisson,
                                                                 setup.density)});
    grid->set_mass_mode(continuum::MassMode::dynamic);
    // Tension positive in the grid; plane strain s_zz = nu (s_xx + s_yy).
    grid->set_in_situ_stress(-setup.sigma_x, -setup.sigma_y,
                             -setup.poisson * (setup.sigma_x + setup.sigma_y));
    for (int n : grid->grid().outer_nodes)
      grid->fix(n, true, true);
    for (std::size_t i = 0; i < dem.particles().size(); ++i)
      dem.particles().vx[i] = dem.particles().vy[i] = dem.particles().omega[i] = 0.0;
    side_of.clear();
    const double tol = 1e-6 * (x_max - x_min);
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const dem::Wall& w = dem.walls()[walls[k]];
      if (std::abs(w.ax - w.bx) < tol)
        side_of.push_back(std::abs(w.ax - x_min) < std::abs(w.ax - x_max) ? 0 : 1);
      else
        side_of.push_back(std::abs(w.ay - y_min) < std::abs(w.ay - y_max) ? 2 : 3);
    }
    coupling::CoupledSettings cs;
    cs.exchange_interval = exchange_interval;
    system = std::make_unique<coupling::CoupledSystem>(dem, *grid, walls, cs);
  }

  /// Mean compressive traction the particles put on each side (left, right, bottom, top) [Pa],
  /// from the segment contacts of the last cycle.
  std::array<double, 4> side_tractions() const {
    std::array<double, 4> f{0, 0, 0, 0};
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const dem::Wall& w = dem.walls()[walls[k]];
      const int side = side_of[k];
      f[side] += side == 0   ? -w.force_x
                 : side == 1 ? w.force_x
                 : side == 2 ? -w.force_y
                             : w.force_y;
    }
    const double ly = y_max - y_min, lx = x_max - x_min;
    return {f[0] / ly, f[1] / ly, f[2] / lx, f[3] / lx};
  }

  /// Interface-node displacements (interleaved x, y) [m].
  std::vector<double> interface_displacements() const {
    std::vector<double> u;
    for (int n : grid->grid().inner_nodes) {
      u.push_back(grid->displacement_x(n));
      u.push_back(grid->displacement_y(n));
    }
    return u;
  }
};

} // namespace coupling_test
