#pragma once
// Lever rule between a wall segment and its two end nodes (spec continuum_coupling.md §4.3).
// The velocity at a point of the segment is interpolated linearly from the end nodes; a force at
// that point goes back to the nodes with the same weights (the transpose of the velocity map), so
// the power on the segment equals the power on the nodes and the coupling creates no energy.
#include <array>

namespace stratum::coupling {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

/// Parameter xi in [0, 1] of the point on segment (a, b) closest to p (clamped to the end points).
double segment_parameter(Vec2 a, Vec2 b, Vec2 p);

/// Velocity at parameter xi: (1 - xi) v_a + xi v_b.
Vec2 interpolate_velocity(Vec2 v_a, Vec2 v_b, double xi);

/// Node forces from a force on the segment at parameter xi: {(1 - xi) f, xi f}.
std::array<Vec2, 2> split_force(Vec2 force_on_segment, double xi);

} // namespace stratum::coupling
