#pragma once
// The dynamic state of the coupling objects as plain data (issue 7 "Checkpoints": the coupling
// state). The coupling library writes no files: the driver copies these fields into its checkpoint
// (tools/stratum/tunnel_checkpoint.cpp), next to the DEM archive (stratum/dem/simulation_state.hpp)
// and the grid state (stratum/continuum/grid_state.hpp).
//
// Bitwise continuation: everything a later cycle reads is stored. For a CoupledSystem that is the
// cycle counter (it phases the stiffness refresh, spec continuum_coupling.md §4.4), the global dt,
// the DEM's timestep setting as the coupled system last set it (the grid's dt when the grid
// governs; the DEM archive holds no settings) and the user's own, the exchange counter of the
// InterfaceCoupler (it phases the exchange interval N) with the node forces and stiffnesses of
// the last exchange (applied every cycle until the next one), the interface view's per-cycle and
// running-maximum contact stiffness (pushed to the grid every stiffness_interval cycles), and the
// power and work records. Not stored: the DEM wall view's per-segment contact lists, which every
// cycle rebuilds from the DEM's wall contacts before anything reads them (CoupledSystem::cycle
// step 3). The wall segments' geometry and velocities are DEM walls (the DEM archive).
#include <array>
#include <cstdint>
#include <vector>

namespace stratum::coupling {

struct CouplingState {
  // CoupledSystem
  int stiffness_interval = 0;   ///< checked against the settings on restore
  std::uint64_t n_cycles = 0;   ///< cycles run so far
  double dt = 0.0;              ///< global dt of the last cycle [s]
  double user_dem_timestep = 0; ///< the DEM's timestep setting before coupling (0 = automatic)
  double dem_timestep = 0.0;    ///< the DEM's timestep setting now [s]
  double cost_dem = 0.0, cost_grid = 0.0, cost_coupling = 0.0; ///< wall seconds
  double last_power_segments = 0.0, last_power_nodes = 0.0;    ///< [W/m]
  double segment_work = 0.0, node_work = 0.0;                  ///< [J/m]
  double max_power_mismatch = 0.0;
  bool grid_governs = false;
  std::uint64_t n_mismatched = 0;
  // InterfaceCoupler
  int exchange_interval = 0;            ///< checked against the settings on restore
  std::uint64_t exchange_cycles = 0;    ///< transfers so far
  std::vector<double> node_fx, node_fy; ///< forces of the last exchange per node [N/m]
  std::vector<double> node_stiffness;   ///< contact stiffness of the last exchange [N/m/m]
  // ContinuumInterfaceView
  std::vector<double> cycle_stiffness; ///< stiffness added in the current cycle [N/m/m]
  std::vector<double> max_stiffness;   ///< largest per-cycle stiffness since the last push
};

/// BoxServo (box_servo.hpp): the box, the side velocities and stresses of the last update, the
/// (ramped) targets and the time of the last update, which box() extrapolates from.
struct BoxServoState {
  std::array<double, 4> box{};      ///< x_min, x_max, y_min, y_max at the last update [m]
  std::array<double, 4> velocity{}; ///< side velocities [m/s]
  std::array<double, 4> stress{};   ///< side stresses measured at the last update [Pa]
  double sigma_x = 0.0, sigma_y = 0.0, gain = 0.0, max_velocity = 0.0; ///< settings now
  double last_time = 0.0;                                              ///< [s]
  bool started = false;
};

} // namespace stratum::coupling
