#include "stratum/coupling/dem_wall_view.hpp"

#include <stdexcept>

namespace stratum::coupling {

DemWallView::DemWallView(dem::SimulationCore& sim, std::vector<std::size_t> segment_walls)
    : sim_(sim), walls_(std::move(segment_walls)) {
  segment_of_wall_.assign(sim_.walls().size(), -1);
  for (std::size_t s = 0; s < walls_.size(); ++s) {
    const std::size_t w = walls_[s];
    if (w >= sim_.walls().size())
      throw std::invalid_argument("interface segment " + std::to_string(s) + ": wall index " +
                                  std::to_string(w) + " does not exist");
    if (sim_.walls()[w].kind != dem::WallKind::segment)
      throw std::invalid_argument("interface segment " + std::to_string(s) + ": wall '" +
                                  sim_.walls()[w].name + "' is not a segment");
    if (segment_of_wall_[w] != -1)
      throw std::invalid_argument("interface segment " + std::to_string(s) + ": wall '" +
                                  sim_.walls()[w].name + "' is already segment " +
                                  std::to_string(segment_of_wall_[w]));
    segment_of_wall_[w] = static_cast<long>(s);
  }
  contacts_.assign(walls_.size(), {});
}

std::vector<std::size_t> DemWallView::add_interface_walls(dem::SimulationCore& sim,
                                                          std::span<const Vec2> nodes,
                                                          const dem::LinearModel& contact,
                                                          const std::string& prefix) {
  const std::size_t n = nodes.size();
  if (n < 3)
    throw std::invalid_argument("coupling interface: " + std::to_string(n) +
                                " nodes; a closed interface needs at least 3");
  std::vector<std::size_t> out;
  out.reserve(n);
  for (std::size_t s = 0; s < n; ++s) {
    const Vec2 a = nodes[s], b = nodes[(s + 1) % n];
    out.push_back(sim.walls().add_segment(prefix + std::to_string(s), a.x, a.y, b.x, b.y, contact));
    // End-point velocities from the start (zero), so the segment never translates rigidly.
    sim.walls().set_segment_motion(out.back(), a.x, a.y, b.x, b.y, 0.0, 0.0, 0.0, 0.0);
  }
  return out;
}

void DemWallView::set_segment(std::size_t s, Vec2 a, Vec2 b, Vec2 v_a, Vec2 v_b) {
  sim_.walls().set_segment_motion(walls_[s], a.x, a.y, b.x, b.y, v_a.x, v_a.y, v_b.x, v_b.y);
}

void DemWallView::collect_contacts() {
  if (segment_of_wall_.size() != sim_.walls().size())
    segment_of_wall_.resize(sim_.walls().size(), -1); // walls added after the view
  for (auto& c : contacts_)
    c.clear();
  n_touching_ = 0;
  const std::size_t n = sim_.n_wall_pairs();
  for (std::size_t k = 0; k < n; ++k) {
    const dem::WallContactRecord r = sim_.wall_contact(k);
    const long s = segment_of_wall_[r.wall];
    if (s < 0 || r.stiffness == 0.0)
      continue;
    contacts_[static_cast<std::size_t>(s)].push_back(
        SegmentContact{Vec2{r.x, r.y}, Vec2{r.force_x, r.force_y}, r.stiffness});
    ++n_touching_;
  }
}

} // namespace stratum::coupling
