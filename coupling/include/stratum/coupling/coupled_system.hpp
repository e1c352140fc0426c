#pragma once
// One process, one explicit cycle for particles and grid together (issue 6; spec
// continuum_coupling.md §4.3 ordering, §4.4 one global dt, §1.9 combined ratio).
//
// cycle():
//   1. segments := interface node positions x^n and velocities v^{n-1/2} (InterfaceCoupler);
//   2. DEM step: contact detection, force update (ball-ball and ball-segment, the segment velocity
//      interpolated along it), ball law of motion (local damping of the DEM settings);
//   3. the last force update's segment contacts -> interface nodes by the lever rule, with their
//      stiffness (InterfaceCoupler::transfer_forces, power balance recorded);
//   4. FD cycle: internal forces at u^n plus the coupling forces, node law of motion (grid local
//      damping), u^{n+1}. The DEM's force update of step 2 and the grid's of step 4 both use the
//      state at time n, so this is the no-lag ordering of §4.3.
// One global dt = min(dt_DEM, dt_FD): the DEM's automatic dt (which counts its ball-segment
// contacts) caps the grid's dynamic-mode dt (ContinuumModel::set_timestep_limit), and the
// interface nodes' stability estimate counts the contact stiffness (pushed every
// stiffness_interval cycles). If the grid's own limit is the smaller one, the DEM runs at that
// dt until the next refresh, when it re-estimates its own. Real masses on both sides (§4.4
// decision): the grid must be in MassMode::dynamic.
//
// Combined unbalanced-force ratio (§1.9): max(DEM ratio, grid mean ratio), the stricter of the two
// parts (both are sum |F_unbal| / sum |F_applied| over their own nodes).
#include "stratum/continuum/continuum_model.hpp"
#include "stratum/coupling/coupling_state.hpp"
#include "stratum/coupling/dem_wall_view.hpp"
#include "stratum/coupling/grid_interface_view.hpp"
#include "stratum/coupling/interface_coupler.hpp"
#include "stratum/dem/simulation.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace stratum::coupling {

struct CoupledSettings {
  int exchange_interval = 1;   ///< InterfaceCoupler exchange interval N (>= 1)
  int stiffness_interval = 50; ///< cycles between pushes of contact stiffness to the grid (>= 1)
};

/// Wall-clock cost split of the cycles run so far [s].
struct CostSplit {
  double dem = 0.0;
  double grid = 0.0;
  double coupling = 0.0;
};

struct CoupledSolveReport {
  std::uint64_t steps = 0;
  bool converged = false;
  double ratio = 0.0; ///< combined ratio at the last check
};

class CoupledSystem {
public:
  /// dem: any Simulation<...>; segment_walls[s] = dem wall of interface edge s, whose end points
  /// must coincide with interface nodes s and s+1 of the grid (grid.grid().inner_nodes). Throws
  /// std::invalid_argument when the grid is not in dynamic mode, the counts differ, or a segment's
  /// end points are more than 1e-9 x its length away from the nodes (the interface does not close
  /// on the grid boundary).
  template <class Sim>
  CoupledSystem(Sim& dem, continuum::ContinuumModel& grid, std::vector<std::size_t> segment_walls,
                CoupledSettings settings = {})
      : CoupledSystem(
            static_cast<dem::SimulationCore&>(dem), [&dem] { dem.step(); }, grid,
            std::move(segment_walls), settings) {}

  CoupledSystem(dem::SimulationCore& dem, std::function<void()> dem_step,
                continuum::ContinuumModel& grid, std::vector<std::size_t> segment_walls,
                CoupledSettings settings);

  /// Restart (coupling_state.hpp): the coupled system of a run continued from a checkpoint, with
  /// `dem` and `grid` already holding their restored states. The closure check of the first
  /// constructor is not repeated: it was made when the run that wrote the state set the interface
  /// up, and since then the segments have followed the nodes one half step behind (a segment moves
  /// with v^{n-1/2} during the DEM step, the node with v^{n+1/2}), so they no longer coincide to
  /// round-off. Throws std::invalid_argument when the state does not fit (another node count,
  /// exchange or stiffness interval).
  template <class Sim>
  CoupledSystem(Sim& dem, continuum::ContinuumModel& grid, std::vector<std::size_t> segment_walls,
                CoupledSettings settings, const CouplingState& restored)
      : CoupledSystem(
            static_cast<dem::SimulationCore&>(dem), [&dem] { dem.step(); }, grid,
            std::move(segment_walls), settings, &restored) {}

  /// Either of the above with the DEM step given as a function (the tunnel's step is governed by
  /// dem::ThreadGovernor): `dem_step` advances `dem` by one step; restored: nullptr for a new run
  /// (the first constructor's checks), else the checkpoint's coupling state (the second's).
  CoupledSystem(dem::SimulationCore& dem, std::function<void()> dem_step,
                continuum::ContinuumModel& grid, std::vector<std::size_t> segment_walls,
                CoupledSettings settings, const CouplingState* restored);

  /// The dynamic state, for a checkpoint.
  CouplingState state() const;

  void cycle(std::uint64_t n_cycles = 1);
  /// Cycles until combined_ratio() <= target (checked every check_interval cycles) or max_cycles.
  CoupledSolveReport solve(double target_ratio, std::uint64_t max_cycles,
                           std::uint64_t check_interval = 100);

  double timestep() const { return dt_; } ///< global dt of the last cycle [s]
  double dem_ratio() const { return dem_.unbalanced_force_ratio(); }
  double grid_ratio() const { return grid_.ratio().mean; }
  double combined_ratio() const;
  std::uint64_t n_cycles() const { return n_cycles_; }
  const CostSplit& cost() const { return cost_; }
  /// Power balance of the last transfer and cumulative work sum P dt of both sides [J/m].
  const CouplerPower& last_power() const { return last_power_; }
  double segment_work() const { return segment_work_; }
  double node_work() const { return node_work_; }
  /// Largest relative power mismatch |P_seg - P_node| / max(|P_seg|, tiny) over the cycles run.
  double max_power_mismatch() const { return max_power_mismatch_; }
  bool grid_governs_timestep() const { return grid_governs_; }
  /// Cycles in which the DEM ran at a larger dt than the grid (refresh cycles when the grid
  /// governs the global dt).
  std::uint64_t n_mismatched_cycles() const { return n_mismatched_; }

  DemWallView& walls() { return *walls_; }
  ContinuumInterfaceView& nodes() { return *nodes_; }
  InterfaceCoupler& coupler() { return *coupler_; }

private:
  void restore_(const CouplingState& s);

  dem::SimulationCore& dem_;
  std::function<void()> dem_step_;
  continuum::ContinuumModel& grid_;
  CoupledSettings settings_;
  std::unique_ptr<DemWallView> walls_;
  std::unique_ptr<ContinuumInterfaceView> nodes_;
  std::unique_ptr<InterfaceCoupler> coupler_;
  double dt_ = 0.0;
  std::uint64_t n_cycles_ = 0;
  CostSplit cost_;
  CouplerPower last_power_;
  double segment_work_ = 0.0, node_work_ = 0.0, max_power_mismatch_ = 0.0;
  bool grid_governs_ = false;
  std::uint64_t n_mismatched_ = 0;
  double user_dem_timestep_ = 0.0;
};

} // namespace stratum::coupling
