#pragma once
// In-situ stress installation on a circular DEM region (issue 6 genesis option "a ring-shaped
// region around the tunnel"; spec continuum_coupling.md §5.2, §5.3): the future interface
// segments, a polygon inscribed in a circle of radius R, deform affinely,
//     x_k = c + S u_k,   S = [[a, s], [s, b]],   u_k = (x_k0 - c) / R (unit vectors),
// and the three components of the symmetric stretch S are servo-controlled (Itasca `wall servo`
// generalised to the mean stress of the region) on the region's mean stress measured from the
// segment forces (Love's formula over the boundary, compression positive),
//     sigma_ij A = sum_w F_w,i m_w,j   (F_w: force of the particles on segment w, m_w: its
//                                        midpoint relative to c, A: the polygon's area),
// to the targets sigma_xx = sigma_x, sigma_yy = sigma_y, sigma_xy = 0. Why affine: a homogeneous
// elastic body under a uniform stress has a uniform strain, so its boundary moves affinely; with
// rough segments (friction) the affine motion also imposes the shear part
// (sigma_x - sigma_y) sin phi cos phi of the in-situ traction, which frictionless segments on a
// circle cannot carry (they would load the disc by sigma.n.n alone, a non-uniform state for
// sigma_x != sigma_y). The off-diagonal s lets an anisotropic region (layers at 45 deg) take the
// shear strain of a uniform stress without a spurious sigma_xy. Gains as the box servo:
//     dS/dt = -alpha (T - M) / (K dt),  |dS/dt| <= max_velocity,
// with K = -dM/dS from the segments' contact stiffness (no contact yet: the circle closes at the
// cap). Each component ignores the others' cross terms (Poisson), as the box servo does.
#include "stratum/coupling/lever_rule.hpp"
#include "stratum/dem/simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace stratum::coupling {

/// Everything RingServo::update carries between calls (checkpoints, tunnel_checkpoint.hpp).
struct RingServoState {
  std::array<double, 3> stretch{};  ///< a, b, s at the last update [m]
  std::array<double, 3> velocity{}; ///< their rates [m/s]
  std::array<double, 3> stress{};   ///< mean stress xx, yy, xy measured at the last update [Pa]
  double sigma_x = 0.0, sigma_y = 0.0, gain = 0.0, max_velocity = 0.0; ///< settings now
  double last_time = 0.0;                                              ///< [s]
  bool started = false;
};

struct RingServoSettings {
  double sigma_x = 0.0; ///< target compressive mean stress sigma_xx [Pa]
  double sigma_y = 0.0; ///< target compressive mean stress sigma_yy [Pa]
  /// alpha. 3/4 of the Itasca 0.8 of the box servo: each component's stiffness K leaves out the
  /// cross terms, and on a circle the isotropic mode's response to da is (sum cos^4 + sum cos^2
  /// sin^2) / sum cos^4 = 4/3 of the diagonal one, so 0.8 would be an effective 1.07 (measured:
  /// a +-6 % limit cycle at the velocity cap; 0.4 and 0.6 settle in ~6,000 steps).
  double gain = 0.6;
  double max_velocity = 0.05; ///< cap on |da/dt|, |db/dt|, |ds/dt| [m/s]
};

class RingServo {
public:
  /// nodes: the closed polygon of the interface (>= 8 nodes, counter-clockwise), every node at
  /// distance `radius` from (center_x, center_y); segment k = sim wall segment_walls[k] joins
  /// nodes k and k+1. Throws std::invalid_argument for a node off the circle or mismatched counts.
  RingServo(dem::SimulationCore& sim, std::vector<std::size_t> segment_walls,
            const std::vector<Vec2>& nodes, double center_x, double center_y, double radius,
            RingServoSettings settings);

  /// Call before each DEM step: measures the segment forces of the last step, sets the stretch
  /// rates and the segments' end points and end velocities.
  void update();
  /// Worst of |sigma_xx - sigma_x| / sigma_x, |sigma_yy - sigma_y| / sigma_y and
  /// |sigma_xy| / max(sigma_x, sigma_y) at the last update.
  double max_stress_error() const;
  /// Measured mean compressive stress at the last update: 0 = xx, 1 = yy, 2 = xy [Pa].
  double stress(int component) const { return stress_[component]; }
  /// Current stretch {a, b, s} [m] (advanced to the walls' position now, like BoxServo::box()).
  std::array<double, 3> stretch() const;
  /// Node positions for the current stretch (same order as the constructor's nodes).
  std::vector<Vec2> node_positions() const;
  double center_x() const { return cx_; }
  double center_y() const { return cy_; }
  RingServoSettings& settings() { return settings_; }
  /// Largest |rate| of a, b, s set by the last update [m/s] (0 when the boundary is at rest: the
  /// installation is complete only when the region stopped compacting too, not just when the mean
  /// stress passes the target on its way).
  double max_rate() const { return std::max({std::abs(v_[0]), std::abs(v_[1]), std::abs(v_[2])}); }

  RingServoState state() const;
  /// Throws std::invalid_argument for non-finite or non-positive values.
  void restore(const RingServoState& s);

private:
  static Vec2 map(const std::array<double, 3>& s, Vec2 u, double cx, double cy) {
    return {cx + s[0] * u.x + s[2] * u.y, cy + s[2] * u.x + s[1] * u.y};
  }
  dem::SimulationCore& sim_;
  std::vector<std::size_t> walls_;
  std::vector<Vec2> u_; ///< node unit vectors on the reference circle
  double cx_, cy_;
  std::array<double, 3> s_;             ///< a, b, s [m]
  std::array<double, 3> v_ = {0, 0, 0}; ///< their rates [m/s]
  double stress_[3] = {0, 0, 0};
  RingServoSettings settings_;
  double last_time_ = 0.0;
  bool started_ = false;
};

} // namespace stratum::coupling
