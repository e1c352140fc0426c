#include "stratum/coupling/lever_rule.hpp"

#include <algorithm>

namespace stratum::coupling {

double segment_parameter(Vec2 a, Vec2 b, Vec2 p) {
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  if (len2 <= 0.0) {
    return 0.0; // degenerate segment: both nodes coincide, any split is the same
  }
  const double xi = ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2;
  return std::clamp(xi, 0.0, 1.0);
}

Vec2 interpolate_velocity(Vec2 v_a, Vec2 v_b, double xi) {
  return {(1.0 - xi) * v_a.x + xi * v_b.x, (1.0 - xi) * v_a.y + xi * v_b.y};
}

std::array<Vec2, 2> split_force(Vec2 force_on_segment, double xi) {
  return {Vec2{(1.0 - xi) * force_on_segment.x, (1.0 - xi) * force_on_segment.y},
          Vec2{xi * force_on_segment.x, xi * force_on_segment.y}};
}

} // namespace stratum::coupling
