#pragma once
// The complete dynamic state of a ContinuumModel as plain data (issue 7 "Checkpoints": the grid).
// The continuum library knows no file format and no archive of the other libraries: the driver
// copies these fields into its checkpoint (tools/stratum/tunnel_checkpoint.cpp).
//
// Bitwise continuation. A model continued from a GridState takes exactly the cycles the straight
// model takes, so everything a later cycle reads is stored as it is, never recomputed: node
// displacements and half-step velocities, the last cycle's nodal forces, the persistent and the
// pending per-step forces (coupling), the fixities and prescribed displacements, the added nodal
// stiffness of the coupling contacts, the per-triangle stresses (4 triangles per zone, spec
// continuum_coupling.md §1.2; the grid is small-strain, so stresses are the whole constitutive
// history of the elastic law), the stability bound, masses and dt with the flag that says whether
// they are due for an update, the timestep limit of the coupled partner, the last measured ratios
// and the step count. The settings (mass mode, damping, safety, ratio interval) are stored too:
// they change the dynamics, and a restart must not silently continue with others.
// The geometry (grid, materials, quiet boundaries) is not state: the restarted run rebuilds the
// model from its case; node_x / node_y let ContinuumModel::restore check that it rebuilt the same
// grid.
#include <cstdint>
#include <vector>

namespace stratum::continuum {

struct GridState {
  // --- checks of the rebuilt model
  std::vector<double> node_x, node_y; ///< reference node positions [m]
  std::int64_t n_zones = 0;

  // --- settings
  int mass_mode = 0; ///< MassMode as int
  double local_damping = 0.0, timestep_safety = 0.0;
  int ratio_interval = 0;

  // --- per node (interleaved x, y)
  std::vector<double> u, v, f, f_ext, f_step, target_u; ///< [m], [m/s], [N/m] x 3, [m]
  std::vector<std::uint8_t> fixed;
  bool have_step_forces = false;
  std::vector<double> added_stiffness, stiffness_bound, mass; ///< per node [N/m/m], [kg/m]
  std::vector<double> applied_force;                          ///< |F_app| per node of the last
                                                              ///< measured cycle [N/m]
  // --- per triangle (4 per zone) [Pa], tension positive
  std::vector<double> sxx, syy, sxy, szz;
  double in_situ_xx = 0.0, in_situ_yy = 0.0, in_situ_xy = 0.0, in_situ_zz = 0.0;

  // --- stepping
  double dt = 0.0, dt_limit = 0.0;
  bool timestep_dirty = true;
  double ratio_mean = 0.0, ratio_max = 0.0, ratio_local = 0.0;
  std::int64_t total_steps = 0;
};

} // namespace stratum::continuum
