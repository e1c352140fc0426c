#pragma once
// In-situ stress installation with the future interface segments as the four sides of a
// servo-controlled box (issue 6 tunnel step 3; spec continuum_coupling.md §5.2, §5.3, §4.5 item 5).
// The DEM region is a rectangle whose boundary is already divided into the segments that will be
// coupled to the grid (node k at fixed fractions (f_x, f_y) of the box), so the particle-wall
// contacts do not change at the switch: only the segment velocities change source.
// Each pair of opposite sides servoes its normal velocity (Itasca `wall servo`):
//     u_in = G (F_target - F_measured),  G = alpha / (K dt),  |u_in| <= max_velocity,
// with F_target = sigma x side length (unit thickness), F_measured the mean of the two sides'
// normal forces of the last step, K the mean of n_contacts x k_n,wall; both sides move in by u_in
// (no rigid translation of the box). The box deforms affinely: every
// node moves with the velocity interpolated from the sides, so each segment gets end-point
// velocities (linearly varying wall velocity) and the corners stay shared.
#include "stratum/coupling/coupling_state.hpp"
#include "stratum/coupling/lever_rule.hpp"
#include "stratum/dem/simulation.hpp"

#include <array>
#include <cstddef>
#include <vector>

namespace stratum::coupling {

struct BoxServoSettings {
  double sigma_x = 0.0;       ///< target compressive stress on the left/right sides [Pa]
  double sigma_y = 0.0;       ///< target compressive stress on the bottom/top sides [Pa]
  double gain = 0.8;          ///< alpha (Itasca default)
  double max_velocity = 0.05; ///< cap on |u_in| [m/s]
};

class BoxServo {
public:
  enum Side : int { left = 0, right = 1, bottom = 2, top = 3 };

  /// nodes: the closed boundary polyline of the rectangle [x_min, x_max] x [y_min, y_max] (every
  /// node on a side, the four corners among them); segment s = sim wall segment_walls[s] joins
  /// nodes s and s+1. Throws std::invalid_argument for a node off the rectangle or a segment that
  /// is not along one side.
  BoxServo(dem::SimulationCore& sim, std::vector<std::size_t> segment_walls,
           const std::vector<Vec2>& nodes, double x_min, double y_min, double x_max, double y_max,
           BoxServoSettings settings);

  /// Call before each DEM step: measures the side forces of the last step, sets the side
  /// velocities and the segments' end points and end velocities.
  void update();
  /// Relative error |F_measured - F_target| / F_target of the worst side at the last update.
  double max_stress_error() const;
  /// Measured mean compressive stress on side s at the last update [Pa].
  double side_stress(int s) const { return stress_[s]; }
  /// Current box x_min, x_max, y_min, y_max [m] (the walls' position now: the steps since the
  /// last update moved them at the side velocities).
  std::array<double, 4> box() const;
  /// Node positions on the current box (same order as the constructor's nodes).
  std::vector<Vec2> node_positions() const;
  BoxServoSettings& settings() { return settings_; }
  /// Checkpoints (coupling_state.hpp): the state, and its restore into a servo built on the same
  /// nodes and walls. restore throws std::invalid_argument for settings a servo cannot have.
  BoxServoState state() const;
  void restore(const BoxServoState& s);

private:
  Vec2 node_at(std::size_t k) const;
  dem::SimulationCore& sim_;
  std::vector<std::size_t> walls_;
  std::vector<Vec2> frac_;     ///< node fractions (f_x, f_y) in the box
  std::vector<int> side_of_;   ///< per segment
  double x_[2], y_[2];         ///< box x_min, x_max, y_min, y_max [m]
  double v_[4] = {0, 0, 0, 0}; ///< side velocities: left/right along x, bottom/top along y
  double stress_[4] = {0, 0, 0, 0};
  BoxServoSettings settings_;
  double last_time_ = 0.0;
  bool started_ = false;
};

} // namespace stratum::coupling
