#include "stratum/coupling/coupled_system.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace stratum::coupling {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

CoupledSystem::CoupledSystem(dem::SimulationCore& dem, std::function<void()> dem_step,
                             continuum::ContinuumModel& grid,
                             std::vector<std::size_t> segment_walls, CoupledSettings settings)
    : CoupledSystem(dem, std::move(dem_step), grid, std::move(segment_walls), settings, nullptr) {}

CoupledSystem::CoupledSystem(dem::SimulationCore& dem, std::function<void()> dem_step,
                             continuum::ContinuumModel& grid,
                             std::vector<std::size_t> segment_walls, CoupledSettings settings,
                             const CouplingState* restored)
    : dem_(dem), dem_step_(std::move(dem_step)), grid_(grid), settings_(settings) {
  user_dem_timestep_ = dem_.settings().timestep;
  if (grid_.mass_mode() != continuum::MassMode::dynamic)
    throw std::invalid_argument("coupled grid: mass mode must be dynamic (real masses on both "
                                "sides, spec continuum_coupling.md §4.4)");
  if (settings_.stiffness_interval < 1)
    throw std::invalid_argument("coupling stiffness_interval = " +
                                std::to_string(settings_.stiffness_interval) + ": must be >= 1");
  walls_ = std::make_unique<DemWallView>(dem_, std::move(segment_walls));
  nodes_ = std::make_unique<ContinuumInterfaceView>(grid_);
  coupler_ = std::make_unique<InterfaceCoupler>(*nodes_, *walls_, settings_.exchange_interval);
  if (restored) {
    restore_(*restored);
    return;
  }
  // The segments must start on the grid's interface nodes (issue 6 "an interface that does not
  // close" / "a DEM region outside the grid").
  const std::size_t n = nodes_->n_interface_nodes();
  for (std::size_t s = 0; s < n; ++s) {
    const dem::Wall& w = dem_.walls()[walls_->wall_index(s)];
    const Vec2 a = nodes_->node_position(s), b = nodes_->node_position((s + 1) % n);
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const double err =
        std::max(std::hypot(w.ax - a.x, w.ay - a.y), std::hypot(w.bx - b.x, w.by - b.y));
    // 1e-9 of the edge: round-off of the two constructions, far below any physical offset.
    if (!(err <= 1e-9 * len)) {
      std::ostringstream os;
      os << "coupling interface: wall '" << w.name << "' is " << err
         << " m away from grid interface nodes " << nodes_->grid_node(s) << "-"
         << nodes_->grid_node((s + 1) % n)
         << "; the DEM boundary must lie on the grid's inner boundary";
      throw std::invalid_argument(os.str());
    }
  }
}

CouplingState CoupledSystem::state() const {
  CouplingState s;
  s.stiffness_interval = settings_.stiffness_interval;
  s.n_cycles = n_cycles_;
  s.dt = dt_;
  s.user_dem_timestep = user_dem_timestep_;
  s.dem_timestep = dem_.settings().timestep;
  s.cost_dem = cost_.dem, s.cost_grid = cost_.grid, s.cost_coupling = cost_.coupling;
  s.last_power_segments = last_power_.segments, s.last_power_nodes = last_power_.nodes;
  s.segment_work = segment_work_, s.node_work = node_work_;
  s.max_power_mismatch = max_power_mismatch_;
  s.grid_governs = grid_governs_;
  s.n_mismatched = n_mismatched_;
  coupler_->save_state(s);
  nodes_->save_state(s);
  return s;
}

void CoupledSystem::restore_(const CouplingState& s) {
  if (s.stiffness_interval != settings_.stiffness_interval)
    throw std::invalid_argument("coupling state: stiffness interval " +
                                std::to_string(s.stiffness_interval) + ", this system has " +
                                std::to_string(settings_.stiffness_interval));
  if (!(s.dem_timestep >= 0.0) || !(s.user_dem_timestep >= 0.0))
    throw std::invalid_argument("coupling state: negative or non-finite DEM timestep setting");
  coupler_->load_state(s);
  nodes_->load_state(s);
  n_cycles_ = s.n_cycles;
  dt_ = s.dt;
  user_dem_timestep_ = s.user_dem_timestep;
  dem_.settings().timestep = s.dem_timestep;
  cost_ = CostSplit{s.cost_dem, s.cost_grid, s.cost_coupling};
  last_power_ = CouplerPower{s.last_power_segments, s.last_power_nodes};
  segment_work_ = s.segment_work, node_work_ = s.node_work;
  max_power_mismatch_ = s.max_power_mismatch;
  grid_governs_ = s.grid_governs;
  n_mismatched_ = s.n_mismatched;
}

void CoupledSystem::cycle(std::uint64_t n_cycles) {
  using clock = std::chrono::steady_clock;
  for (std::uint64_t c = 0; c < n_cycles; ++c) {
    auto t0 = clock::now();
    coupler_->move_segments(); // step 1
    cost_.coupling += seconds_since(t0);

    const bool refresh = n_cycles_ % static_cast<std::uint64_t>(settings_.stiffness_interval) == 0;
    if (refresh) {
      // Every stiffness_interval cycles: the grid gets the contact stiffness of the last interval
      // and the DEM re-estimates its own stable dt in this step (its automatic dt, or the user's
      // fixed one).
      nodes_->push_stiffness();
      dem_.settings().timestep = user_dem_timestep_;
      dem_.request_timestep_update();
    }
    t0 = clock::now();
    dem_step_(); // step 2 (and the ball law of motion)
    cost_.dem += seconds_since(t0);

    t0 = clock::now();
    walls_->collect_contacts(); // step 3
    last_power_ = coupler_->transfer_forces();
    cost_.coupling += seconds_since(t0);

    t0 = clock::now();
    // One global dt (spec §4.4): the DEM's dt of this step caps the grid's.
    const double dt_dem = dem_.timestep();
    grid_.set_timestep_limit(dt_dem);
    const double dt_grid = grid_.timestep();
    if (dt_grid < dt_dem * (1.0 - 1e-12)) {
      // The grid governs: the DEM runs at the grid's dt from the next cycle until the next
      // refresh. Only a refresh cycle can run the two sides at different steps (the DEM at its
      // own stable dt); those cycles are counted.
      dem_.settings().timestep = dt_grid;
      dem_.request_timestep_update();
      grid_governs_ = true;
      ++n_mismatched_;
    }
    dt_ = dt_grid;
    grid_.cycle(1); // step 4
    cost_.grid += seconds_since(t0);

    segment_work_ += last_power_.segments * dt_;
    node_work_ += last_power_.nodes * dt_;
    const double scale = std::max(std::abs(last_power_.segments), 1e-300);
    max_power_mismatch_ =
        std::max(max_power_mismatch_, std::abs(last_power_.segments - last_power_.nodes) / scale);
    ++n_cycles_;
  }
}

double CoupledSystem::combined_ratio() const {
  return std::max(dem_ratio(), grid_ratio());
}

CoupledSolveReport CoupledSystem::solve(double target_ratio, std::uint64_t max_cycles,
                                        std::uint64_t check_interval) {
  if (check_interval < 1)
    check_interval = 1;
  CoupledSolveReport r;
  while (r.steps < max_cycles) {
    const std::uint64_t n = std::min(check_interval, max_cycles - r.steps);
    cycle(n);
    r.steps += n;
    r.ratio = combined_ratio();
    if (r.ratio <= target_ratio) {
      r.converged = true;
      break;
    }
  }
  return r;
}

} // namespace stratum::coupling
