#include "stratum/dem/box_packing.hpp"

#include "stratum/dem/parameter_check.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

namespace stratum::dem {

namespace {
// Uniform [0, 1) from the raw 64-bit engine output: the same numbers on every standard library
// (std::uniform_real_distribution is implementation-defined).
double uniform01(std::mt19937_64& rng) {
  return double(rng() >> 11) * 0x1.0p-53;
}
} // namespace

BoxPacking make_box_packing(LinearSimulation& sim, const BoxPackingOptions& o) {
  if (!sim.particles().empty() || sim.walls().size() != 0)
    throw std::invalid_argument("make_box_packing: the simulation must be empty");
  if (o.n_particles < 2)
    throw InvalidParameter("box_packing.n_particles", double(o.n_particles), "must be >= 2");
  require_positive("box_packing.radius_min [m]", o.radius_min);
  require_positive("box_packing.radius_max [m]", o.radius_max);
  if (o.radius_max < o.radius_min)
    throw InvalidParameter("box_packing.radius_max [m]", o.radius_max, "must be >= radius_min");
  require_positive("box_packing.density [kg/m^3]", o.density);
  require_in_left_open("box_packing.area_fraction [-]", o.area_fraction, 0.0, 0.95);
  require_positive("box_packing.pressure [Pa]", o.pressure);

  std::mt19937_64 rng(o.seed);
  std::vector<double> r(o.n_particles);
  double solid = 0.0;
  for (double& ri : r) {
    ri = o.radius_min + (o.radius_max - o.radius_min) * uniform01(rng);
    solid += std::numbers::pi * ri * ri;
  }
  const double side = std::sqrt(solid / o.area_fraction);
  const auto n_side = std::size_t(std::ceil(std::sqrt(double(o.n_particles))));
  const double h = side / double(n_side);
  // Start radii so that the largest disk fits its grid cell with 2% play.
  const double c0 = std::min(1.0, 0.98 * h / (2.0 * o.radius_max));
  ParticleStore& p = sim.particles();
  for (std::size_t k = 0; k < o.n_particles; ++k) {
    const double rk = c0 * r[k];
    const double play = 0.5 * h - rk;
    const std::size_t column = k % n_side, row = k / n_side; // grid cell of disk k
    const double x = (double(column) + 0.5) * h + play * (2.0 * uniform01(rng) - 1.0);
    const double y = (double(row) + 0.5) * h + play * (2.0 * uniform01(rng) - 1.0);
    p.add(x, y, rk, o.density);
  }
  LinearModel wall;
  wall.effective_modulus = o.wall_modulus;
  wall.friction = 0.0;
  sim.walls().add_segment("bottom", 0.0, 0.0, side, 0.0, wall);
  sim.walls().add_segment("right", side, 0.0, side, side, wall);
  sim.walls().add_segment("top", side, side, 0.0, side, wall);
  sim.walls().add_segment("left", 0.0, side, 0.0, 0.0, wall);

  const double friction = sim.linear_model().friction;
  sim.linear_model().friction = 0.0;
  const std::size_t n_exp = std::max<std::size_t>(1, o.expansion_steps);
  const double growth = std::pow(1.0 / c0, 1.0 / double(n_exp));
  for (std::size_t s = 0; s < n_exp; ++s) {
    const double scale = s + 1 == n_exp ? 0.0 : std::pow(growth, double(s + 1));
    for (std::size_t i = 0; i < p.size(); ++i)
      p.set_radius(i, s + 1 == n_exp ? r[p.id[i]] : c0 * r[p.id[i]] * scale);
    sim.step();
  }
  // Isotropic stress installation (§6.1 step 5): uniform radius scaling R <- R (1 + a) with
  // a = (sigma0 - mean stress) / S, S = (1/(2A)) sum_c K_n |l|^2, every 20 steps, limited to
  // |a| <= 1e-3 per update, until the mean stress is within 5 % of the target and the unbalanced
  // force ratio is below 0.1 (a frictionless packing near jamming creeps for a long time; the
  // relaxation with friction that follows brings the ratio to ~1e-3). In 2D the stress of a packing
  // does not change when all lengths are scaled by one factor (K_n is scale-free, F ~ L, l ~ L, A ~
  // L^2), so afterwards positions, radii and walls are scaled back so that the radii are exactly
  // the drawn ones.
  const StressRegion box = StressRegion::rectangle(0.0, 0.0, side, side);
  double c = 1.0; // current radius / drawn radius
  std::size_t s_done = 0;
  double sigma = 0.0;
  const LinearModel& lin = sim.linear_model();
  for (; s_done < o.max_contraction_steps; s_done += 20) {
    const Stress2D st = sim.measure_stress(box);
    sigma = 0.5 * (st.xx + st.yy);
    const double err = (o.pressure - sigma) / o.pressure;
    if (std::abs(err) < 0.05 && sim.unbalanced_force_ratio() < 0.1)
      break;
    double stiff = 0.0;
    const auto& pairs = sim.linear().pairs;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const std::uint32_t a1 = pairs.i1[k], a2 = pairs.i2[k];
      const double l2 =
          (p.x[a2] - p.x[a1]) * (p.x[a2] - p.x[a1]) + (p.y[a2] - p.y[a1]) * (p.y[a2] - p.y[a1]);
      const double rs = p.radius[a1] + p.radius[a2];
      if (l2 < rs * rs)
        stiff += lin.normal_stiffness(p.radius[a1], p.radius[a2]) * l2;
    }
    stiff /= 2.0 * box.area();
    const double a = stiff > 0.0 ? std::clamp((o.pressure - sigma) / stiff, -1e-3, 1e-3) : 1e-3;
    c *= 1.0 + a;
    for (std::size_t i = 0; i < p.size(); ++i)
      p.set_radius(i, c * r[p.id[i]]);
    sim.run(20);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] /= c, p.y[i] /= c;
    p.set_radius(i, r[p.id[i]]);
  }
  const double final_side = side / c;
  WallSet& walls = sim.walls();
  for (std::size_t k = 0; k < walls.size(); ++k) {
    walls[k].ax /= c, walls[k].ay /= c, walls[k].bx /= c, walls[k].by /= c;
  }
  sim.request_rebuild();
  sim.linear_model().friction = friction;
  // Relax with friction until the unbalanced-force ratio is below relaxation_ratio (checked every
  // 100 steps) or relaxation_steps have run.
  for (std::size_t s = 0; s < o.relaxation_steps; s += 100) {
    sim.run(100);
    if (sim.unbalanced_force_ratio() < o.relaxation_ratio)
      break;
  }
  BoxPacking out;
  out.side = final_side;
  out.area_fraction = solid / (final_side * final_side);
  out.contraction_steps = s_done;
  out.n_touching = sim.linear().n_touching(p);
  const Stress2D s = sim.measure_stress(StressRegion::rectangle(0.0, 0.0, final_side, final_side));
  out.mean_pressure = 0.5 * (s.xx + s.yy);
  out.unbalanced_force_ratio = sim.unbalanced_force_ratio();
  return out;
}

} // namespace stratum::dem
