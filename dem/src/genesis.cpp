#include "stratum/dem/genesis.hpp"

#include "stratum/dem/parameter_check.hpp"
#include "stratum/dem/simulation.hpp"
#include "stratum/dem/thread_governor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numbers>
#include <random>
#include <sstream>
#include <utility>

namespace stratum::dem {

GenesisError::GenesisError(std::string parameter, const std::string& unit, double value,
                           std::string reason)
    : std::runtime_error([&] {
        std::ostringstream os;
        os << "genesis." << parameter << " [" << unit << "] = " << value << ": " << reason;
        return os.str();
      }()),
      parameter_(std::move(parameter)), unit_(unit), reason_(std::move(reason)), value_(value) {}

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
  if (check_interval < 1) {
    throw InvalidParameter("genesis.check_interval", check_interval, "must be >= 1");
  }
  if (max_relax_steps < 1) {
    throw InvalidParameter("genesis.max_relax_steps", max_relax_steps, "must be >= 1");
  }
  require_in_left_open("genesis.max_growth_step [-]", max_growth_step, 0.0, 0.5);
  if (max_stress_iterations < 1) {
    throw InvalidParameter("genesis.max_stress_iterations", max_stress_iterations, "must be >= 1");
  }
  require_in_closed("genesis.floater_fraction [-]", floater_fraction, 0.0, 1.0);
  if (max_floater_iterations < 0) {
    throw InvalidParameter("genesis.max_floater_iterations", max_floater_iterations,
                           "must be >= 0");
  }
  require_in_left_open("genesis.max_floater_growth [-]", max_floater_growth, 0.0, 0.5);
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
  os << ", wall time " << wall_seconds << " s, CPU " << cpu_seconds << " s";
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

// FIRE constants (Bitzek et al. 2006, PRL 97:170201, their Table): start mixing α_start, its decay
// f_α, the number of downhill steps N_min before α decays. The timestep adaptation of FIRE is not
// used: with density scaling every body already runs at its own stability limit (spec §1.5), so a
// larger dt would only mean larger inertial masses.
constexpr double fire_alpha_start = 0.1;
constexpr double fire_alpha_decay = 0.99;
constexpr int fire_n_min = 5;

class Packer {
public:
  Packer(const GenesisParameters& gp, const std::vector<double>& x, const std::vector<double>& y,
         const std::vector<double>& r)
      : gp_(gp), sim_(settings(gp)), threads_(gp.adaptive_threads ? gp.n_threads : 1) {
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
  }

  static SimulationSettings settings(const GenesisParameters& gp) {
    SimulationSettings s;
    // Local damping (spec §1.3, α = 0.7) plus the FIRE velocity update of fire_step(): local
    // damping is force-proportional, so alone it never stops a rattler in free flight (which keeps
    // a kinetic pressure that hides σ0); FIRE's restart on uphill motion does. FIRE without local
    // damping was tried and gained energy until it blew up (suspected cause: the density-scaled
    // masses are re-set at every neighbour rebuild while the velocities are kept).
    s.local_damping = gp.local_damping;
    // Density scaling, PFC "scaled" mode (spec §1.5): packing has no rate meaning, so one common dt
    // is chosen large enough that every body with a neighbour gets a scaled inertial mass that puts
    // it exactly at its own stability limit (uniform convergence per step). The core scales only
    // up, so dt/S must exceed sqrt(m_i/K_i) of every body: a disc of R_max with one neighbour has
    // K ≥ 2 E*/(1 + R_max/R_min), hence dt = max(1, 0.4 sqrt(1 + ratio)) sqrt(2 m_max/E*) with
    // margin for floaters grown beyond R_max.
    const double r_max = gp.max_radius();
    const double m_max = gp.density * std::numbers::pi * r_max * r_max;
    s.density_scaling_timestep = std::max(1.0, 0.4 * std::sqrt(1.0 + gp.radius_ratio)) *
                                 std::sqrt(2.0 * m_max / gp.effective_modulus);
    s.n_threads = gp.n_threads;
    s.track_energy = false;
    s.timestep_interval = gp.check_interval;
    return s;
  }

  // Spec §6.1(4): grows every radius from R/m0 to R in n_stages geometric increments, each spread
  // over n_grow steps and followed by relaxation to the expansion tolerance.
  void expand(const std::vector<double>& target_r, int n_stages, int n_grow) {
    const double m0 = gp_.initial_radius_factor;
    ParticleStore& p = sim_.particles();
    for (int st = 0; st < n_stages; ++st) {
      for (int k = 1; k <= n_grow; ++k) {
        // Radius as a function of the step, so no round-off accumulates.
        const double e = (st * n_grow + k) / static_cast<double>(n_stages * n_grow);
        const double f = std::pow(m0, e - 1.0);
        sim_.apply_velocity_mix(); // with the masses of the radii it was computed for
        for (std::size_t i = 0; i < p.size(); ++i) {
          p.set_radius(i, target_r[p.id[i]] * f);
        }
        fire_step();
      }
      relax(gp_.expansion_ratio_tolerance, gp_.max_relax_steps);
    }
  }

  void scale_radii(double s) {
    ParticleStore& p = sim_.particles();
    for (std::size_t k = 0; k < p.size(); ++k) {
      p.set_radius(k, p.radius[k] * s);
    }
  }

  // One step of FIRE: the core's leapfrog step (with local damping), then the FIRE velocity update
  // with the power P = F·v: downhill, v ← (1 − α) v + α |v| â (â = a/|a|, a = F/m_inertial);
  // uphill, all velocities are zeroed and α restarts. Sums in storage order: deterministic.
  void fire_step() {
    if (gp_.adaptive_threads && gp_.n_threads > 1)
      threads_.timed_step(sim_.settings().n_threads, [&] { sim_.step(); });
    else
      sim_.step();
    ParticleStore& p = sim_.particles();
    const std::size_t n = p.size();
    double power = 0.0, v2 = 0.0, a2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      power += p.fx[i] * p.vx[i] + p.fy[i] * p.vy[i];
      v2 += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i];
      const double ax = p.fx[i] * p.inv_mass[i], ay = p.fy[i] * p.inv_mass[i];
      a2 += ax * ax + ay * ay;
    }
    if (power > 0.0) {
      // FIRE's downhill mixing v <- (1 - alpha) v + c a with c = alpha |v| / |a|, per particle,
      // done by the next step's particle pass (defer_velocity_mix: one parallel loop less per
      // step, 9 % of a 50 mm disc's genesis in the slow state). The sums that make c stay serial:
      // their order is part of the packing. The mix is pending only until the next fire_step:
      // relax() applies it before it returns and expand() before it changes the radii, so the
      // rest of the Packer sees mixed velocities.
      if (a2 > 0.0)
        sim_.defer_velocity_mix(1.0 - fire_alpha_, fire_alpha_ * std::sqrt(v2 / a2));
      if (++fire_downhill_ > fire_n_min)
        fire_alpha_ *= fire_alpha_decay;
    } else {
      calm();
      fire_alpha_ = fire_alpha_start;
      fire_downhill_ = 0;
    }
  }

  // FIRE steps until the unbalanced-force ratio is below tol (checked every check_interval steps)
  // or max_steps. Returns the steps used.
  int relax(double tol, int max_steps) {
    const int every = gp_.check_interval;
    int s = 0;
    while (s < max_steps) {
      for (int k = 0; k < every; ++k)
        fire_step();
      s += every;
      if (sim_.unbalanced_force_ratio() < tol) // forces only: a deferred mix may wait
        break;
    }
    sim_.apply_velocity_mix(); // a deferred mix lives only between fire_steps (see fire_step)
    return s;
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
    const std::vector<double> gw = wall_gaps();
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (gw[i] < 0.0)
        sum += lin.model.wall_normal_stiffness() * p.radius[i] * p.radius[i];
    }
    return sum / (2.0 * gp_.vessel_area());
  }

  // Per particle, the gap to the nearest vessel wall [m] (< 0: touching). For the rectangle the
  // second wall of a corner particle is counted by wall_contacts().
  std::vector<double> wall_gaps() const {
    const ParticleStore& p = sim_.particles();
    std::vector<double> g(p.size(), 0.0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (gp_.shape == VesselShape::circle) {
        g[i] = 0.5 * gp_.diameter - std::hypot(p.x[i] - gp_.center_x, p.y[i] - gp_.center_y) -
               p.radius[i];
      } else {
        const double dx = 0.5 * gp_.width - std::abs(p.x[i] - gp_.center_x);
        const double dy = 0.5 * gp_.height - std::abs(p.y[i] - gp_.center_y);
        g[i] = std::min(dx, dy) - p.radius[i];
      }
    }
    return g;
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

  // Touching contacts per particle (ball-ball + wall), and the ball-ball normals. Touching means
  // gap < 0, i.e. a contact that carries force; the bond installation (bond_installation.cpp)
  // calls gap ≤ 0 touching, which differs only for an exact zero.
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

  double floater_fraction() const {
    const std::vector<int> nc = coordination();
    std::size_t n_float = 0;
    for (int v : nc)
      n_float += v < 3 ? 1 : 0;
    return static_cast<double>(n_float) / static_cast<double>(nc.size());
  }

  // Locked-in stress by uniform radius scaling (spec §6.1(5)): relax (FIRE) to the ratio
  // tolerance, measure σ̄, and scale R ← R(1 + a) with a = 0.8 (σ0 − σ̄)/S_σ. The affine S_σ
  // over-estimates the stiffness of a granular packing, so the steps undershoot and σ̄ approaches
  // σ0 from one side; near jamming the secant stiffness of the last step is used when smaller.
  // Returns the number of iterations used.
  int install_stress(double ratio_tol, int max_iterations, double tolerance) {
    const double s0 = gp_.locked_in_stress;
    double s_prev = 0.0, a_prev = 0.0;
    // Every measurement is taken after relaxing to ratio_tol (or max_relax_steps): a frictionless
    // packing near jamming measured before it settles reads high and then sheds stress (measured
    // with a coarser ratio far from σ0: the servo then oscillated around σ0 for tens of thousands
    // of steps).
    for (int it = 0; it < max_iterations; ++it) {
      const int used = relax(ratio_tol, gp_.max_relax_steps);
      const double s = mean_stress();
      if (gp_.verbose) {
        std::fprintf(stderr,
                     "stress iteration %d: %d steps, stress %.4g ratio %.3g porosity %.5g "
                     "floaters %.4f\n",
                     it, used, s, sim_.unbalanced_force_ratio(), porosity(), floater_fraction());
      }
      if (std::abs(s - s0) <= tolerance * s0) {
        return it + 1;
      }
      double sens = stress_sensitivity();
      if (a_prev != 0.0) {
        // Near jamming the packing is far softer than affine, and while it still settles σ̄ may
        // even move against the last step (secant ≤ 0): then 2.5× the affine step is taken, or
        // the affine steps would not keep up with the settling (5× overshot and oscillated).
        const double secant = (s - s_prev) / a_prev;
        sens = secant > 0.0 ? std::clamp(secant, 0.2 * sens, sens) : 0.4 * sens;
      }
      // Far above σ0 the full step: S_σ (affine or secant) over-estimates the stiffness of the
      // unloading packing, so the step still undershoots. Near σ0 a gain of 0.8 keeps it from
      // overshooting into an unjammed state.
      const double gain = s > 10.0 * s0 ? 1.0 : 0.8;
      double a = sens > 0.0 ? gain * (s0 - s) / sens : gp_.max_growth_step;
      a = std::clamp(a, -gp_.max_growth_step, gp_.max_growth_step);
      scale_radii(1.0 + a);
      s_prev = s;
      a_prev = a;
    }
    return max_iterations;
  }

  // Floater reduction (spec §6.1(6)), geometric form: a particle with < 3 contacts (ball-ball +
  // wall) grows so that its third-nearest neighbour surface (or wall) just touches it, by at most
  // max_floater_growth of its radius; then the packing relaxes and σ0 is re-installed. Growing by
  // the measured gap instead of PC2004's fixed 1 % steps matters here: at σ0/E* ≈ 3e-6 the
  // overlaps are ~1e-5 R, so a 1 % step over-compresses the packing by a factor ~1000. Neighbours
  // are those of the Verlet list (within the skin); a floater with fewer grows by the cap.
  // Returns the rounds used.
  int reduce_floaters() {
    int rounds = 0;
    for (int it = 0; it < gp_.max_floater_iterations; ++it) {
      const std::vector<int> nc = coordination();
      std::size_t n_float = 0;
      for (int v : nc)
        n_float += v < 3 ? 1 : 0;
      if (static_cast<double>(n_float) <= gp_.floater_fraction * static_cast<double>(nc.size()))
        break;
      ParticleStore& p = sim_.particles();
      const LinearBatch& lin = sim_.linear();
      std::vector<std::vector<double>> gaps(p.size());
      const std::vector<double> gw = wall_gaps();
      for (std::size_t c = 0; c < lin.pairs.size(); ++c) {
        const std::uint32_t a = lin.pairs.i1[c], b = lin.pairs.i2[c];
        const double g = std::hypot(p.x[b] - p.x[a], p.y[b] - p.y[a]) - p.radius[a] - p.radius[b];
        if (nc[a] < 3)
          gaps[a].push_back(g);
        if (nc[b] < 3)
          gaps[b].push_back(g);
      }
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (nc[i] >= 3)
          continue;
        std::vector<double>& g = gaps[i];
        g.push_back(gw[i]);
        const double cap = gp_.max_floater_growth * p.radius[i];
        double grow = cap;
        if (g.size() >= 3) {
          std::nth_element(g.begin(), g.begin() + 2, g.end());
          // Just touching: the floater's present contacts gain the same overlap, which the
          // relaxation and σ0 re-installation settle.
          grow = std::min(cap, std::max(0.0, g[2]));
        }
        p.set_radius(i, p.radius[i] + grow);
      }
      ++rounds;
      install_stress(gp_.equilibrium_ratio_tolerance, gp_.max_stress_iterations,
                     gp_.stress_tolerance);
    }
    return rounds;
  }

  LinearSimulation& sim() { return sim_; }

private:
  const GenesisParameters& gp_;
  LinearSimulation sim_;
  ThreadGovernor threads_; // gp.adaptive_threads: the thread count of each step
  double fire_alpha_ = fire_alpha_start;
  int fire_downhill_ = 0;
};

} // namespace

Packing pack_specimen(const GenesisParameters& gp) {
  gp.validate();
  const auto t0 = Clock::now();
  const std::clock_t c0 = std::clock();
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

  // x, y were placed for the target radii r (stable id = index).
  Packer packer(gp, x, y, r);
  GenesisReport rep;
  // §6.1(4): frictionless expansion to the target radii. Porosity n_target is denser than the
  // jamming porosity of a frictionless random packing (≈ 0.165 for this size ratio), so the
  // packing ends over-compressed (σ̄ ~ 1e-3 E*), where FIRE equilibrates it quickly.
  packer.expand(r, gp.n_expansion_stages, gp.steps_per_stage);
  if (gp.verbose) {
    std::fprintf(stderr, "after expansion: step %zu stress %.4g ratio %.3g porosity %.5g\n",
                 static_cast<std::size_t>(packer.sim().step_count()), packer.mean_stress(),
                 packer.sim().unbalanced_force_ratio(), packer.porosity());
  }
  // §6.1(5): σ0 by uniform radius scaling, frictionless, each measurement at equilibrium.
  rep.n_stress_iterations = packer.install_stress(gp.equilibrium_ratio_tolerance,
                                                  gp.max_stress_iterations, gp.stress_tolerance);
  // §6.1(6): floater reduction (each round re-installs σ0).
  packer.reduce_floaters();
  // Final σ0 check at final_ratio_tolerance (spec §6.1(4) asks 1e-4; the default 1e-3, or
  // max_relax_steps, for run time: the frictionless packing at σ0/E* ≈ 3e-6 settles slowly).
  rep.n_stress_iterations += packer.install_stress(gp.final_ratio_tolerance,
                                                   gp.max_stress_iterations, gp.stress_tolerance);
  LinearSimulation& sim = packer.sim();
  packer.calm();        // the specimen is handed over at rest
  sim.compute_forces(); // forces of the final positions (v = 0: no history change)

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
  rep.cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  out.report = rep;
  if (std::abs(rep.porosity - gp.porosity) > gp.porosity_tolerance) {
    std::ostringstream os;
    os << "cannot be reached: the frictionless packing at the locked-in stress "
       << gp.locked_in_stress << " Pa has porosity " << rep.porosity << " (tolerance "
       << gp.porosity_tolerance << ")";
    throw GenesisError("porosity", "-", gp.porosity, os.str());
  }
  if (std::abs(rep.mean_stress - gp.locked_in_stress) >
      1.5 * gp.stress_tolerance * gp.locked_in_stress) {
    std::ostringstream os;
    os << "not reached in " << rep.n_steps << " steps (reached " << rep.mean_stress << " Pa)";
    throw GenesisError("locked_in_stress", "Pa", gp.locked_in_stress, os.str());
  }
  return out;
}

} // namespace stratum::dem
