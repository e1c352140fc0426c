#include "stratum/coupling/interface_stress.hpp"

#include <cstddef>

namespace stratum::coupling {

std::array<double, 3> interface_mean_stress(CoupledSystem& system) {
  std::array<double, 3> m{0, 0, 0};
  for (std::size_t k = 0; k < system.walls().n_segments(); ++k)
    for (const auto& c : system.walls().segment_contacts(k)) {
      m[0] += c.force.x * c.point.x, m[1] += c.force.y * c.point.y;
      m[2] += 0.5 * (c.force.x * c.point.y + c.force.y * c.point.x);
    }
  // The polygon's area, the nodes where the grid holds them now.
  double area = 0.0;
  const std::size_t n = system.nodes().n_interface_nodes();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = system.nodes().node_position(k);
    const Vec2 b = system.nodes().node_position((k + 1) % n);
    area += 0.5 * (a.x * b.y - b.x * a.y);
  }
  for (double& v : m)
    v /= area;
  return m;
}

} // namespace stratum::coupling
