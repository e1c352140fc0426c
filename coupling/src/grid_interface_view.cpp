#include "stratum/coupling/grid_interface_view.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace stratum::coupling {

ContinuumInterfaceView::ContinuumInterfaceView(continuum::ContinuumModel& grid)
    : ContinuumInterfaceView(grid, grid.grid().inner_nodes) {}

ContinuumInterfaceView::ContinuumInterfaceView(continuum::ContinuumModel& grid,
                                               std::vector<int> nodes)
    : grid_(grid), nodes_(std::move(nodes)) {
  if (nodes_.size() < 3)
    throw std::invalid_argument("grid interface: " + std::to_string(nodes_.size()) +
                                " nodes; the grid needs a closed inner boundary of >= 3 nodes");
  std::vector<char> seen(static_cast<std::size_t>(grid_.n_nodes()), 0);
  for (int n : nodes_) {
    if (n < 0 || n >= grid_.n_nodes())
      throw std::invalid_argument("grid interface: node " + std::to_string(n) +
                                  " does not exist (grid has " + std::to_string(grid_.n_nodes()) +
                                  " nodes)");
    if (seen[static_cast<std::size_t>(n)]++)
      throw std::invalid_argument("grid interface: node " + std::to_string(n) +
                                  " listed twice; the interface must be a simple closed polyline");
  }
  cycle_k_.assign(nodes_.size(), 0.0);
  max_k_.assign(nodes_.size(), 0.0);
}

Vec2 ContinuumInterfaceView::node_position(std::size_t k) const {
  const int n = nodes_[k];
  return {grid_.node_x(n) + grid_.displacement_x(n), grid_.node_y(n) + grid_.displacement_y(n)};
}

Vec2 ContinuumInterfaceView::node_velocity(std::size_t k) const {
  const int n = nodes_[k];
  return {grid_.velocity_x(n), grid_.velocity_y(n)};
}

void ContinuumInterfaceView::add_node_force(std::size_t k, Vec2 force) {
  grid_.add_step_force(nodes_[k], force.x, force.y);
}

void ContinuumInterfaceView::add_node_stiffness(std::size_t k, double stiffness) {
  // The coupler calls this once per node per cycle (node 0 first): a call for node 0 starts a
  // new cycle, so the per-cycle value is kept and its running maximum taken.
  if (k == 0)
    std::fill(cycle_k_.begin(), cycle_k_.end(), 0.0);
  cycle_k_[k] += stiffness;
  max_k_[k] = std::max(max_k_[k], cycle_k_[k]);
}

void ContinuumInterfaceView::push_stiffness() {
  grid_.clear_nodal_stiffness();
  for (std::size_t k = 0; k < nodes_.size(); ++k)
    if (max_k_[k] > 0.0)
      grid_.add_nodal_stiffness(nodes_[k], 2.0 * max_k_[k]);
  std::fill(max_k_.begin(), max_k_.end(), 0.0);
}

void ContinuumInterfaceView::save_state(CouplingState& s) const {
  s.cycle_stiffness = cycle_k_;
  s.max_stiffness = max_k_;
}

void ContinuumInterfaceView::load_state(const CouplingState& s) {
  if (s.cycle_stiffness.size() != nodes_.size() || s.max_stiffness.size() != nodes_.size())
    throw std::invalid_argument(
        "coupling state: contact stiffness of " + std::to_string(s.max_stiffness.size()) +
        " interface nodes, this interface has " + std::to_string(nodes_.size()));
  cycle_k_ = s.cycle_stiffness;
  max_k_ = s.max_stiffness;
}

} // namespace stratum::coupling
