#include "stratum/dem/genesis.hpp"

#include "stratum/dem/parameter_check.hpp"
#include "stratum/dem/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <sstream>

namespace stratum::dem {

void GenesisParameters::validate() const {
  if (shape == VesselShape::circle) {
    require_positive("genesis.diameter [m]", diameter);
  } else {
    require_positive("genesis.width [m]", width);
    require_positive("genesis.height [m]", height);
  }
  require_finite("genesis.center_x [m]", center_x);
  require_finite("genesis.center_y [m]", center_y);
  require_positive("genesis.min_radius [m]", min_radius);
  if (!(radius_ratio >= 1.0) || !std::isfinite(radius_ratio)) {
    throw InvalidParameter("genesis.radius_ratio [-]", radius_ratio, "must be >= 1");
  }
  // The densest disc packing (hexagonal, equal discs) has porosity 1 − π/(2√3) = 0.0931.
  const double hex = 1.0 - std::numbers::pi / (2.0 * std::sqrt(3.0));
  if (!(porosity > hex && porosity < 1.0)) {
    throw InvalidParameter("genesis.porosity [-]", porosity,
                           "cannot be reached: a disc packing needs 0.0931 < porosity < 1");
  }
  require_positive("genesis.porosity_tolerance [-]", porosity_tolerance);
  if (!(local_damping >= 0.0 && local_damping < 1.0)) {
    throw InvalidParameter("genesis.local_damping [-]", local_damping, "must be in [0, 1)");
  }
  require_positive("genesis.locked_in_stress [Pa]", locked_in_stress);
  require_in_left_open("genesis.stress_tolerance [-]", stress_tolerance, 0.0, 1.0);
  require_positive("genesis.density [kg/m3]", density);
  require_positive("genesis.effective_modulus [Pa]", effective_modulus);
  require_positive("genesis.stiffness_ratio [-]", stiffness_ratio);
  if (!(initial_radius_factor >= 1.0) || !std::isfinite(initial_radius_factor)) {
    throw InvalidParameter("genesis.initial_radius_factor [-]", initial_radius_factor,
                           "must be >= 1");
  }
  if (n_expansion_stages < 1) {
    throw InvalidParameter("genesis.n_expansion_stages", n_expansion_stages, "must be >= 1");
  }
  if (steps_per_stage < 1) {
    throw InvalidParameter("genesis.steps_per_stage", steps_per_stage, "must be >= 1");
  }
  require_positive("genesis.expansion_ratio_tolerance [-]", expansion_ratio_tolerance);
  require_positive("genesis.equilibrium_ratio_tolerance [-]", equilibrium_ratio_tolerance);
  require_positive("genesis.final_ratio_tolerance [-]", final_ratio_tolerance);
  require_non_negative("genesis.final_friction [-]", final_friction);
  if (stress_cycle_steps < 1) {
    throw InvalidParameter("genesis.stress_cycle_steps", stress_cycle_steps, "must be >= 1");
  }
  if (max_stress_iterations < 1) {
    throw InvalidParameter("genesis.max_stress_iterations", max_stress_iterations, "must be >= 1");
  }
  if (max_relax_steps < 1) {
    throw InvalidParameter("genesis.max_relax_steps", max_relax_steps, "must be >= 1");
  }
  require_in_closed("genesis.floater_fraction [-]", floater_fraction, 0.0, 1.0);
  if (max_floater_iterations < 0) {
    throw InvalidParameter("genesis.max_floater_iterations", max_floater_iterations,
                           "must be >= 0");
  }
  if (n_threads < 1) {
    throw InvalidParameter("genesis.n_threads", n_threads, "must be >= 1");
  }
  // The vessel must hold a few particles across (the smallest useful specimen).
  const double size = shape == VesselShape::circle ? diameter : std::min(width, height);
  if (size < 6.0 * max_radius()) {
    throw InvalidParameter("genesis vessel size [m]", size, "must be >= 6 R_max");
  }
}

double GenesisParameters::vessel_area() const {
  return shape == VesselShape::circle ? 0.25 * std::numbers::pi * diameter * diameter
                                      : width * height;
}

std::string GenesisReport::summary() const {
  std::ostringstream os;
  os.precision(5);
  os << "particles " << n_particles << ", porosity " << porosity << ", mean coordination "
     << mean_coordination << ", fabric eigenvalue ratio " << fabric_ratio
     << ", locked-in mean stress " << mean_stress << " Pa, floaters " << floater_fraction
     << ", steps " << n_steps << ", stress iterations " << n_stress_iterations;
  if (n_flat_joints > 0 || n_smooth_joints > 0) {
    os << "; FJ " << n_flat_joints << " (B " << n_bonded << ", G " << n_gapped << ", S " << n_slit
       << "), SJ " << n_smooth_joints << " (of them gapped " << n_smooth_joints_gapped
       << "), mean stress after release " << mean_stress_after_release << " Pa";
  }
  os << ", wall time " << wall_seconds << " s";
  return os.str();
}

double fabric_eigenvalue_ratio(const std::vector<double>& nx, const std::vector<double>& ny) {
  double a = 0.0, b = 0.0, c = 0.0; // Σ n⊗n = [[a, b], [b, c]]
  for (std::size_t k = 0; k < nx.size(); ++k) {
    a += nx[k] * nx[k];
    b += nx[k] * ny[k];
    c += ny[k] * ny[k];
  }
  const double mean = 0.5 * (a + c);
  const double dev = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  return mean + dev > 0.0 ? (mean - dev) / (mean + dev) : 0.0;
}

namespace {

using Clock = std::chrono::steady_clock;

// Random sequential addition of discs of radius r_i/m0 without overlap (spec §6.1(3)).
void place_particles(const GenesisParameters& gp, const std::vector<double>& r,
                     std::mt19937_64& rng, std::vector<double>& x, std::vector<double>& y) {
  const double m0 = gp.initial_radius_factor;
  const double cell = 2.0 * gp.max_radius() / m0;
  double xmin, ymin, xmax, ymax;
  if (gp.shape == VesselShape::circle) {
    const double rv = 0.5 * gp.diameter;
    xmin = gp.center_x - rv, xmax = gp.center_x + rv, ymin = gp.center_y - rv,
    ymax = gp.center_y + rv;
  } else {
    xmin = gp.center_x - 0.5 * gp.width, xmax = gp.center_x + 0.5 * gp.width;
    ymin = gp.center_y - 0.5 * gp.height, ymax = gp.center_y + 0.5 * gp.height;
  }
  const auto nxc = static_cast<std::size_t>(std::ceil((xmax - xmin) / cell)) + 1;
  const auto nyc = static_cast<std::size_t>(std::ceil((ymax - ymin) / cell)) + 1;
  std::vector<std::vector<std::uint32_t>> grid(nxc * nyc);
  std::uniform_real_distribution<double> ux(xmin, xmax), uy(ymin, ymax);
  x.resize(r.size());
  y.resize(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double ri = r[i] / m0;
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const double px = ux(rng), py = uy(rng);
      if (gp.shape == VesselShape::circle) {
        if (std::hypot(px - gp.center_x, py - gp.center_y) > 0.5 * gp.diameter - ri)
          continue;
      } else if (px < xmin + ri || px > xmax - ri || py < ymin + ri || py > ymax - ri) {
        continue;
      }
      const auto cx = static_cast<std::size_t>((px - xmin) / cell);
      const auto cy = static_cast<std::size_t>((py - ymin) / cell);
      bool free = true;
      for (std::size_t gx = cx > 0 ? cx - 1 : 0; gx <= std::min(nxc - 1, cx + 1) && free; ++gx) {
        for (std::size_t gy = cy > 0 ? cy - 1 : 0; gy <= std::min(nyc - 1, cy + 1) && free; ++gy) {
          for (std::uint32_t j : grid[gx * nyc + gy]) {
            const double rj = r[j] / m0;
            const double dx = px - x[j], dy = py - y[j];
            if (dx * dx + dy * dy < (ri + rj) * (ri + rj)) {
              free = false;
              break;
            }
          }
        }
      }
      if (!free)
        continue;
      x[i] = px;
      y[i] = py;
      grid[cx * nyc + cy].push_back(static_cast<std::uint32_t>(i));
      placed = true;
    }
    if (!placed) {
      throw GenesisError("genesis: could not place particle " + std::to_string(i) + " of " +
                         std::to_string(r.size()) +
                         " without overlap; increase genesis.initial_radius_factor");
    }
  }
}

class Packer {
public:
  Packer(const GenesisParameters& gp, const std::vector<double>& x, const std::vector<double>& y,
         const std::vector<double>& r)
      : gp_(gp), sim_(settings(gp)) {
    LinearModel grain{gp.effective_modulus, gp.stiffness_ratio, 0.0}; // frictionless (§6.1(4))
    sim_.linear_model() = grain;
    if (gp.shape == VesselShape::circle) {
      sim_.walls().add_vessel("vessel", gp.center_x, gp.center_y, 0.5 * gp.diameter, grain);
    } else {
      const double x0 = gp.center_x - 0.5 * gp.width, x1 = gp.center_x + 0.5 * gp.width;
      const double y0 = gp.center_y - 0.5 * gp.height, y1 = gp.center_y + 0.5 * gp.height;
      sim_.walls().add_segment("bottom", x0, y0, x1, y0, grain);
      sim_.walls().add_segment("right", x1, y0, x1, y1, grain);
      sim_.walls().add_segment("top", x1, y1, x0, y1, grain);
      sim_.walls().add_segment("left", x0, y1, x0, y0, grain);
    }
    for (std::size_t i = 0; i < x.size(); ++i) {
      sim_.particles().add(x[i], y[i], r[i] / gp.initial_radius_factor, gp.density);
    }
    target_r_ = r;
  }

  static SimulationSettings settings(const GenesisParameters& gp) {
    SimulationSettings s;
    s.local_damping = gp.local_damping;
    // Density scaling (spec §1.5): packing has no rate meaning, so every particle runs at its own
    // stability limit with one common step, dt = 0.8 sqrt(m_min/k_wall) for the smallest grain.
    const double m_min = gp.density * std::numbers::pi * gp.min_radius * gp.min_radius /
                         (gp.initial_radius_factor * gp.initial_radius_factor);
    s.density_scaling_timestep = 0.8 * std::sqrt(m_min / (2.0 * gp.effective_modulus));
    s.n_threads = gp.n_threads;
    s.track_energy = false;
    s.timestep_interval = 50;
    return s;
  }

  // Spec §6.1(4): grows every radius from R/m0 to R in n_stages geometric increments, each spread
  // over n_grow steps and followed by cycling until the unbalanced-force ratio is below the
  // expansion tolerance (at most max_relax_steps).
  void expand(int n_stages, int n_grow) {
    const double per_step = std::pow(gp_.initial_radius_factor, 1.0 / (n_stages * n_grow));
    ParticleStore& p = sim_.particles();
    for (int st = 0; st < n_stages; ++st) {
      for (int k = 0; k < n_grow; ++k) {
        for (std::size_t i = 0; i < p.size(); ++i) {
          p.set_radius(i, p.radius[i] * per_step);
        }
        sim_.step();
      }
      if (st + 1 == n_stages) {
        for (std::size_t i = 0; i < p.size(); ++i) {
          p.set_radius(i, target_r_[p.id[i]]); // remove the round-off of the repeated products
        }
      }
      relax(gp_.expansion_ratio_tolerance, gp_.max_relax_steps);
    }
  }

  void scale_targets(double s) {
    for (double& t : target_r_)
      t *= s;
  }

  void scale_radii(double s) {
    ParticleStore& p = sim_.particles();
    for (std::size_t k = 0; k < p.size(); ++k) {
      p.set_radius(k, p.radius[k] * s);
    }
    for (double& t : target_r_)
      t *= s;
  }

  // Cycles until the unbalanced-force ratio is below tol (checked every 25 steps) or max steps.
  // Every 100 steps the particles are "calmed" (velocities and spins set to zero, as PFC's `calm`
  // in genesis scripts): local damping acts through forces only, so rattlers in free flight would
  // otherwise keep a kinetic pressure of order 0.05 MPa that hides the locked-in stress.
  void relax(double tol, int max_steps) {
    for (int s = 0; s < max_steps; s += 25) {
      if (gp_.calm_interval > 0 && s % gp_.calm_interval == 0)
        calm();
      sim_.run(25);
      if (sim_.unbalanced_force_ratio() < tol)
        return;
    }
  }

  void settle(int n_steps, double tol) {
    for (int s = 0; s < n_steps; s += 25) {
      sim_.run(25);
      if (sim_.unbalanced_force_ratio() < tol)
        return;
    }
  }

  void calm() {
    ParticleStore& p = sim_.particles();
    std::fill(p.vx.begin(), p.vx.end(), 0.0);
    std::fill(p.vy.begin(), p.vy.end(), 0.0);
    std::fill(p.omega.begin(), p.omega.end(), 0.0);
  }

  double porosity() const {
    const ParticleStore& p = sim_.particles();
    double solid = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      solid += std::numbers::pi * p.radius[i] * p.radius[i];
    return 1.0 - solid / gp_.vessel_area();
  }

  double mean_stress() const {
    // Whole-vessel average; the region reaches R_max beyond the wall so that the wall contacts'
    // points are inside, and the sum is divided by the vessel area.
    const double a = gp_.vessel_area();
    const double m = gp_.max_radius();
    StressRegion region =
        gp_.shape == VesselShape::circle
            ? StressRegion::circle(gp_.center_x, gp_.center_y, 0.5 * gp_.diameter + m)
            : StressRegion::rectangle(
                  gp_.center_x - 0.5 * gp_.width - m, gp_.center_y - 0.5 * gp_.height - m,
                  gp_.center_x + 0.5 * gp_.width + m, gp_.center_y + 0.5 * gp_.height + m);
    const Stress2D s = sim_.measure_stress(region);
    return 0.5 * (s.xx + s.yy) * region.area() / a;
  }

  // S_σ = dσ̄/da for a uniform radius change R ← R(1 + a): (1/2A) Σ K_n |l|² (spec §6.1(5)).
  double stress_sensitivity() const {
    const ParticleStore& p = sim_.particles();
    const LinearBatch& lin = sim_.linear();
    double sum = 0.0;
    for (std::size_t c = 0; c < lin.pairs.size(); ++c) {
      const std::uint32_t a = lin.pairs.i1[c], b = lin.pairs.i2[c];
      const double l = std::hypot(p.x[b] - p.x[a], p.y[b] - p.y[a]);
      if (l < p.radius[a] + p.radius[b]) {
        sum += lin.model.normal_stiffness(p.radius[a], p.radius[b]) * l * l;
      }
    }
    const std::vector<int> nc = wall_contacts();
    for (std::size_t i = 0; i < p.size(); ++i) {
      sum += nc[i] * lin.model.wall_normal_stiffness() * p.radius[i] * p.radius[i];
    }
    return sum / (2.0 * gp_.vessel_area());
  }

  std::vector<int> wall_contacts() const {
    const ParticleStore& p = sim_.particles();
    std::vector<int> nc(p.size(), 0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (gp_.shape == VesselShape::circle) {
        nc[i] = std::hypot(p.x[i] - gp_.center_x, p.y[i] - gp_.center_y) + p.radius[i] >
                        0.5 * gp_.diameter
                    ? 1
                    : 0;
      } else {
        const double dx = 0.5 * gp_.width - std::abs(p.x[i] - gp_.center_x);
        const double dy = 0.5 * gp_.height - std::abs(p.y[i] - gp_.center_y);
        nc[i] = (dx < p.radius[i] ? 1 : 0) + (dy < p.radius[i] ? 1 : 0);
      }
    }
    return nc;
  }

  // Touching contacts per particle (ball-ball + wall), and the ball-ball normals.
  std::vector<int> coordination(std::vector<double>* nx = nullptr,
                                std::vector<double>* ny = nullptr,
                                std::size_t* n_ball_ball = nullptr) const {
    const ParticleStore& p = sim_.particles();
    const LinearBatch& lin = sim_.linear();
    std::vector<int> nc = wall_contacts();
    std::size_t nbb = 0;
    for (std::size_t c = 0; c < lin.pairs.size(); ++c) {
      const std::uint32_t a = lin.pairs.i1[c], b = lin.pairs.i2[c];
      const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
      const double l = std::hypot(dx, dy);
      if (l < p.radius[a] + p.radius[b]) {
        ++nc[a];
        ++nc[b];
        ++nbb;
        if (nx != nullptr) {
          nx->push_back(dx / l);
          ny->push_back(dy / l);
        }
      }
    }
    if (n_ball_ball != nullptr)
      *n_ball_ball = nbb;
    return nc;
  }

  // Locked-in stress by uniform radius scaling (spec §6.1(5)): cycle (at most n_cycle steps, or
  // until the unbalanced-force ratio is below ratio_tol), measure σ̄, and scale R ← R(1 + a) with
  // a = 0.8 (σ0 − σ̄)/S_σ. The affine S_σ over-estimates the stiffness of a granular packing, so the
  // steps undershoot and σ̄ approaches σ0 from one side without unjamming the packing; ±1 % limits
  // a step while S_σ ≈ 0 (a loose packing). Returns the number of iterations used.
  int install_stress(double ratio_tol, int n_cycle, int max_iterations, double tolerance) {
    const double s0 = gp_.locked_in_stress;
    double s_prev = 0.0, a_prev = 0.0;
    for (int it = 0; it < max_iterations; ++it) {
      settle(n_cycle, ratio_tol);
      const double s = mean_stress();
      if (gp_.verbose) {
        std::fprintf(stderr, "stress iteration %d: stress %.4g ratio %.3g porosity %.5g\n", it, s,
                     sim_.unbalanced_force_ratio(), porosity());
      }
      if (std::abs(s - s0) <= tolerance * s0) {
        return it + 1;
      }
      double sens = stress_sensitivity();
      // Secant stiffness from the last step, when it is a usable estimate: near jamming the packing
      // is much softer than affine, and the affine steps alone would crawl.
      if (a_prev != 0.0) {
        const double secant = (s - s_prev) / a_prev;
        if (secant > 0.0) {
          sens = std::clamp(secant, 0.2 * sens, sens);
        }
      }
      double a = sens > 0.0 ? 0.8 * (s0 - s) / sens : gp_.max_growth_step;
      a = std::clamp(a, -gp_.max_growth_step, gp_.max_growth_step);
      scale_radii(1.0 + a);
      s_prev = s;
      a_prev = a;
    }
    return max_iterations;
  }

  void reduce_floaters() {
    double last = 2.0;
    for (int it = 0; it < gp_.max_floater_iterations; ++it) {
      const std::vector<int> nc = coordination();
      std::size_t n_float = 0;
      for (int v : nc)
        n_float += v < 3 ? 1 : 0;
      const double frac = static_cast<double>(n_float) / static_cast<double>(nc.size());
      if (frac <= gp_.floater_fraction || frac >= last)
        return;
      last = frac;
      ParticleStore& p = sim_.particles();
      for (std::size_t k = 0; k < p.size(); ++k) {
        if (nc[k] < 3) {
          p.set_radius(k, p.radius[k] * 1.01);
          target_r_[p.id[k]] *= 1.01;
        }
      }
      relax(gp_.equilibrium_ratio_tolerance, gp_.max_relax_steps / 8);
    }
  }

  LinearSimulation& sim() { return sim_; }

private:
  const GenesisParameters& gp_;
  LinearSimulation sim_;
  std::vector<double> target_r_;
};

} // namespace

Packing pack_specimen(const GenesisParameters& gp) {
  gp.validate();
  const auto t0 = Clock::now();
  std::mt19937_64 rng(gp.seed);
  const double area = gp.vessel_area();
  const double rmin = gp.min_radius, rmax = gp.max_radius();
  const double mean_r2 =
      rmax > rmin ? (rmax * rmax * rmax - rmin * rmin * rmin) / (3.0 * (rmax - rmin)) : rmin * rmin;
  const double solid = (1.0 - gp.porosity) * area;
  const auto n = static_cast<std::size_t>(std::llround(solid / (std::numbers::pi * mean_r2)));
  if (n < 10) {
    throw InvalidParameter("genesis vessel area / particle size", static_cast<double>(n),
                           "gives fewer than 10 particles");
  }
  std::uniform_real_distribution<double> ur(rmin, rmax);
  std::vector<double> r(n);
  double sum = 0.0;
  for (double& ri : r) {
    ri = ur(rng);
    sum += std::numbers::pi * ri * ri;
  }
  const double f = std::sqrt(solid / sum); // Σ π R² = (1 − n) A exactly (spec §6.1(2))
  for (double& ri : r)
    ri *= f;
  // Large particles first: random sequential addition then succeeds at higher density.
  std::sort(r.begin(), r.end(), std::greater<>());
  std::vector<double> x, y;
  place_particles(gp, r, rng, x, y);

  Packer packer(gp, x, y, r);
  GenesisReport rep;
  // Expansion to a loose state just below jamming (porosity n_target + approach_porosity), then
  // growth from below to σ0 (a packing brought to σ0 from below keeps its contact network; one
  // over-compressed and shrunk back loses most contacts and needs far more cycling to re-jam).
  const double f_start =
      std::sqrt((1.0 - gp.porosity - gp.approach_porosity) / (1.0 - gp.porosity));
  packer.scale_targets(f_start);
  packer.expand(gp.n_expansion_stages, gp.steps_per_stage);
  if (gp.verbose) {
    std::fprintf(stderr, "after expansion: step %zu stress %.4g porosity %.5g\n",
                 static_cast<std::size_t>(packer.sim().step_count()), packer.mean_stress(),
                 packer.porosity());
  }
  // Frictionless: only down to the order of σ0 (within a factor 2); close to jamming a
  // frictionless packing creeps, so the accurate installation is the frictional one below.
  rep.n_stress_iterations = packer.install_stress(
      gp.equilibrium_ratio_tolerance, gp.stress_cycle_steps, gp.max_stress_iterations, 1.0);
  if (gp.max_floater_iterations > 0) {
    packer.reduce_floaters();
  }
  // Final installation with the grain friction restored (as fistPkg and box_packing.hpp do): a
  // frictionless packing this close to jamming (σ0/E* ≈ 3e-6) creeps and sheds its stress, a
  // frictional one holds it. Porosity and fabric come from the frictionless stages.
  packer.sim().linear_model().friction = gp.final_friction;
  rep.n_stress_iterations += packer.install_stress(gp.final_ratio_tolerance, gp.stress_cycle_steps,
                                                   gp.max_stress_iterations, gp.stress_tolerance);
  LinearSimulation& sim = packer.sim();
  sim.step(); // forces of the final radii

  Packing out;
  out.parameters = gp;
  const ParticleStore& p = sim.particles();
  out.x.resize(p.size());
  out.y.resize(p.size());
  out.radius.resize(p.size());
  double solid_now = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    out.x[p.id[k]] = p.x[k];
    out.y[p.id[k]] = p.y[k];
    out.radius[p.id[k]] = p.radius[k];
    solid_now += std::numbers::pi * p.radius[k] * p.radius[k];
  }
  std::vector<double> nx, ny;
  std::size_t nbb = 0;
  const std::vector<int> nc = packer.coordination(&nx, &ny, &nbb);
  std::size_t n_float = 0;
  for (int v : nc)
    n_float += v < 3 ? 1 : 0;
  rep.n_particles = p.size();
  rep.porosity = 1.0 - solid_now / area;
  rep.mean_coordination = 2.0 * static_cast<double>(nbb) / static_cast<double>(p.size());
  rep.fabric_ratio = fabric_eigenvalue_ratio(nx, ny);
  rep.mean_stress = packer.mean_stress();
  rep.floater_fraction = static_cast<double>(n_float) / static_cast<double>(p.size());
  rep.n_steps = sim.step_count();
  rep.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  out.report = rep;
  if (std::abs(rep.porosity - gp.porosity) > gp.porosity_tolerance) {
    std::ostringstream os;
    os << "genesis.porosity [-] = " << gp.porosity
       << ": cannot be reached: the frictionless packing at the locked-in stress "
       << gp.locked_in_stress << " Pa has porosity " << rep.porosity << " (tolerance "
       << gp.porosity_tolerance << ")";
    throw GenesisError(os.str());
  }
  if (std::abs(rep.mean_stress - gp.locked_in_stress) >
      1.5 * gp.stress_tolerance * gp.locked_in_stress) {
    std::ostringstream os;
    os << "genesis.locked_in_stress [Pa] = " << gp.locked_in_stress << ": not reached in "
       << rep.n_steps << " steps (reached " << rep.mean_stress << " Pa)";
    throw GenesisError(os.str());
  }
  return out;
}

} // namespace stratum::dem
