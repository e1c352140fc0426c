#pragma once
// The coupled block of the coupling tests (tests/coupling/coupled_block_fixture.hpp: a hex lattice
// of disks pre-stressed by the interface segments acting as a servo box), coupled to a ring grid
// of any materials and resolution (issue 9 hard cases 5 and 6).
#include "../coupling/coupled_block_fixture.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace stability_test {

using namespace stratum;

/// Everything of the grid that the hard cases vary.
struct GridChoice {
  std::vector<continuum::TransverselyIsotropicConstants> materials;
  std::function<int(int zone, const continuum::Grid&)> zone_material; ///< empty: material 0
  int n_radial = 6;
  double grading = 2.0;
  double local_damping = 0.8; ///< grid α (spec §1.7: FLAC default)
  double outer_scale = 1.0;   ///< outer box half-size / block size (fixture: 1, twice the block)
};

/// Builds the ring grid on the post-installation box of `cb` (as CoupledBlock::couple does) with
/// the chosen materials and couples it. Tension positive in the grid; s_zz of plane strain from
/// the isotropic estimate ν (s_xx + s_yy) of material 0.
inline void couple_with(coupling_test::CoupledBlock& cb, const GridChoice& gc) {
  const auto b = cb.servo->box();
  cb.x_min = b[0], cb.x_max = b[1], cb.y_min = b[2], cb.y_max = b[3];
  continuum::RingGridSpec rs = cb.ring(cb.x_min, cb.y_min, cb.x_max, cb.y_max);
  rs.n_radial = gc.n_radial;
  rs.grading = gc.grading;
  const double hx = gc.outer_scale * (cb.x_max - cb.x_min),
               hy = gc.outer_scale * (cb.y_max - cb.y_min);
  rs.x_min = rs.center_x - hx, rs.x_max = rs.center_x + hx;
  rs.y_min = rs.center_y - hy, rs.y_max = rs.center_y + hy;
  continuum::Grid g = continuum::make_ring_grid(rs);
  std::vector<int> mat(static_cast<std::size_t>(g.n_zones()), 0);
  if (gc.zone_material)
    for (int z = 0; z < g.n_zones(); ++z)
      mat[static_cast<std::size_t>(z)] = gc.zone_material(z, g);
  cb.grid = std::make_unique<continuum::ContinuumModel>(std::move(g), gc.materials, mat);
  cb.grid->set_mass_mode(continuum::MassMode::dynamic);
  cb.grid->set_local_damping(gc.local_damping);
  const double nu = gc.materials[0].poisson_in_plane;
  cb.grid->set_in_situ_stress(-cb.setup.sigma_x, -cb.setup.sigma_y,
                              -nu * (cb.setup.sigma_x + cb.setup.sigma_y));
  for (int n : cb.grid->grid().outer_nodes)
    cb.grid->fix(n, true, true);
  auto& p = cb.dem.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    p.vx[i] = p.vy[i] = p.omega[i] = 0.0;
  cb.side_of.clear();
  const double tol = 1e-6 * (cb.x_max - cb.x_min);
  for (std::size_t k = 0; k < cb.walls.size(); ++k) {
    const dem::Wall& w = cb.dem.walls()[cb.walls[k]];
    if (std::abs(w.ax - w.bx) < tol)
      cb.side_of.push_back(std::abs(w.ax - cb.x_min) < std::abs(w.ax - cb.x_max) ? 0 : 1);
    else
      cb.side_of.push_back(std::abs(w.ay - cb.y_min) < std::abs(w.ay - cb.y_max) ? 2 : 3);
  }
  cb.system = std::make_unique<coupling::CoupledSystem>(cb.dem, *cb.grid, cb.walls);
}

/// Largest zone aspect ratio (longest / shortest edge) of a grid.
inline double max_aspect_ratio(const continuum::Grid& g) {
  double worst = 1.0;
  for (const auto& z : g.zones) {
    double lo = 1e300, hi = 0.0;
    for (int k = 0; k < 4; ++k) {
      const int a = z[static_cast<std::size_t>(k)], c = z[static_cast<std::size_t>((k + 1) % 4)];
      const double l =
          std::hypot(g.x[static_cast<std::size_t>(a)] - g.x[static_cast<std::size_t>(c)],
                     g.y[static_cast<std::size_t>(a)] - g.y[static_cast<std::size_t>(c)]);
      lo = std::min(lo, l), hi = std::max(hi, l);
    }
    worst = std::max(worst, hi / lo);
  }
  return worst;
}

/// Worst relative error of the mean side tractions against the in-situ stress.
inline double traction_error(const coupling_test::CoupledBlock& cb) {
  const auto t = cb.side_tractions();
  const double target[4] = {cb.setup.sigma_x, cb.setup.sigma_x, cb.setup.sigma_y, cb.setup.sigma_y};
  double worst = 0.0;
  for (int k = 0; k < 4; ++k)
    worst = std::max(worst, std::abs(t[static_cast<std::size_t>(k)] - target[k]) / target[k]);
  return worst;
}

} // namespace stability_test
