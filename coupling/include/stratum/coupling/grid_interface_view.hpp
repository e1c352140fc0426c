#pragma once
// GridInterfaceView over a ContinuumModel's inner-boundary nodes (issue 6 "coupling/"; spec
// continuum_coupling.md §4.3, §1.8). Node k of the interface is grid node nodes[k] (by default the
// grid's inner_nodes, counter-clockwise around the hole that holds the particles). Positions are
// reference + displacement (the grid is small-strain, so the segments follow x^n = X + u^n);
// forces go to ContinuumModel::add_step_force (cleared by the grid after its cycle).
//
// Contact stiffness is held here, not pushed every cycle: a change of the grid's nodal stiffness
// re-runs its stability estimate, so push_stiffness() hands the grid the largest value seen since
// the last push, times 2 (the conservative Gershgorin bound of spec §4.3), every few cycles.
#include "stratum/continuum/continuum_model.hpp"
#include "stratum/coupling/coupling_state.hpp"
#include "stratum/coupling/participant_views.hpp"

#include <vector>

namespace stratum::coupling {

class ContinuumInterfaceView : public GridInterfaceView {
public:
  /// Uses grid.grid().inner_nodes. Throws std::invalid_argument if the grid has no inner boundary.
  explicit ContinuumInterfaceView(continuum::ContinuumModel& grid);
  /// Explicit node list (closed polyline, in order). Throws std::invalid_argument for fewer than 3
  /// nodes, an unknown node or a node listed twice.
  ContinuumInterfaceView(continuum::ContinuumModel& grid, std::vector<int> nodes);

  std::size_t n_interface_nodes() const override { return nodes_.size(); }
  Vec2 node_position(std::size_t k) const override;
  Vec2 node_velocity(std::size_t k) const override;
  void add_node_force(std::size_t k, Vec2 force) override;
  void add_node_stiffness(std::size_t k, double stiffness) override;

  /// Replaces the grid's added nodal stiffness by 2 x the largest contact stiffness each node got
  /// since the last push (spec §4.3: "use 2x these for a conservative Gershgorin bound").
  void push_stiffness();
  int grid_node(std::size_t k) const { return nodes_[k]; }
  const std::vector<int>& grid_nodes() const { return nodes_; }
  /// Checkpoints (coupling_state.hpp): the per-cycle and running-maximum contact stiffness.
  /// load_state throws std::invalid_argument for another node count.
  void save_state(CouplingState& s) const;
  void load_state(const CouplingState& s);

private:
  continuum::ContinuumModel& grid_;
  std::vector<int> nodes_;
  std::vector<double> cycle_k_; ///< stiffness added this cycle (reset when a new cycle starts)
  std::vector<double> max_k_;   ///< largest per-cycle stiffness since the last push
};

} // namespace stratum::coupling
