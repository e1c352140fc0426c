#pragma once
// Boundary particle/grid data transfer after Indraratna (Buddhima) et al. (spec
// continuum_coupling.md §4.1, §4.3): every edge of the grid's inner boundary is a DEM wall segment
// whose end points are the grid nodes. Each cycle:
//   1. move_segments(): segment end points and velocities := node positions and velocities;
//   2. (the DEM computes its contact forces, the grid its internal forces)
//   3. transfer_forces(): each segment contact's force goes to the two end nodes by the lever rule
//      F_a += (1 - xi) F, F_b += xi F — the transpose of the velocity interpolation, so the power
//      the segments receive equals the power the nodes receive (no energy is created or destroyed);
//      contact stiffness goes to the nodes' stability estimate with the same weights.
// Shared corner nodes: segment s ends at node s+1, which starts segment s+1, so corners cannot
// open.
//
// Exchange interval N (a speed/error knob, default 1 = every cycle): with N > 1 the segments are
// moved every N cycles only (they keep their last velocities in between) and the nodes receive,
// every cycle, the forces of the last exchange. The lag this introduces is measured in
// tests/coupling/test_interface_coupler.cpp.
#include "stratum/coupling/coupling_state.hpp"
#include "stratum/coupling/participant_views.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace stratum::coupling {

struct CouplerPower {
  double segments = 0.0; ///< sum over contacts of F_wall . v_wall(xi) [W/m]
  double nodes = 0.0;    ///< sum over nodes of F_node . v_node [W/m]
};

class InterfaceCoupler {
public:
  /// Throws std::invalid_argument when the views disagree (segments != nodes, fewer than 3 nodes)
  /// or when the interface does not close (a zero-length edge).
  InterfaceCoupler(GridInterfaceView& grid, ParticleWallView& particles, int exchange_interval = 1);

  /// Step 1 of the cycle.
  void move_segments();
  /// Step 3 of the cycle; returns the power balance of this transfer.
  CouplerPower transfer_forces();

  int exchange_interval() const { return interval_; }
  std::uint64_t n_cycles() const { return cycle_; }
  /// Sum of the last transferred node forces (for balance checks) [N/m].
  Vec2 total_node_force() const;
  /// Checkpoints (coupling_state.hpp): the exchange counter and the last exchange's node forces
  /// and stiffnesses. load_state throws std::invalid_argument for another node count or exchange
  /// interval.
  void save_state(CouplingState& s) const;
  void load_state(const CouplingState& s);

private:
  GridInterfaceView& grid_;
  ParticleWallView& particles_;
  int interval_;
  std::uint64_t cycle_ = 0;
  std::vector<Vec2> node_force_;
  std::vector<double> node_stiffness_;
};

} // namespace stratum::coupling
