#include "stratum/coupling/box_servo.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stratum::coupling {

BoxServo::BoxServo(dem::SimulationCore& sim, std::vector<std::size_t> segment_walls,
                   const std::vector<Vec2>& nodes, double x_min, double y_min, double x_max,
                   double y_max, BoxServoSettings settings)
    : sim_(sim), walls_(std::move(segment_walls)), settings_(settings) {
  if (!(x_max > x_min) || !(y_max > y_min))
    throw std::invalid_argument("servo box: x_max > x_min and y_max > y_min required");
  if (walls_.size() != nodes.size() || nodes.size() < 4)
    throw std::invalid_argument("servo box: " + std::to_string(walls_.size()) + " segments for " +
                                std::to_string(nodes.size()) + " nodes (need equal, >= 4)");
  if (!(settings_.sigma_x >= 0.0) || !(settings_.sigma_y >= 0.0) || !(settings_.gain > 0.0) ||
      !(settings_.max_velocity > 0.0))
    throw std::invalid_argument("servo box: sigma_x, sigma_y >= 0, gain > 0 and max_velocity > 0 "
                                "required");
  x_[0] = x_min, x_[1] = x_max, y_[0] = y_min, y_[1] = y_max;
  const double tol = 1e-9 * std::max(x_max - x_min, y_max - y_min);
  for (const Vec2& p : nodes) {
    Vec2 f{(p.x - x_min) / (x_max - x_min), (p.y - y_min) / (y_max - y_min)};
    const bool on_x = std::abs(p.x - x_min) <= tol || std::abs(p.x - x_max) <= tol;
    const bool on_y = std::abs(p.y - y_min) <= tol || std::abs(p.y - y_max) <= tol;
    if (!(on_x || on_y) || f.x < -1e-9 || f.x > 1 + 1e-9 || f.y < -1e-9 || f.y > 1 + 1e-9)
      throw std::invalid_argument("servo box: node (" + std::to_string(p.x) + ", " +
                                  std::to_string(p.y) + ") is not on the box boundary");
    // Snap the fractions of nodes on a side to exactly 0 or 1.
    if (std::abs(p.x - x_min) <= tol)
      f.x = 0.0;
    if (std::abs(p.x - x_max) <= tol)
      f.x = 1.0;
    if (std::abs(p.y - y_min) <= tol)
      f.y = 0.0;
    if (std::abs(p.y - y_max) <= tol)
      f.y = 1.0;
    frac_.push_back(f);
  }
  const std::size_t n = frac_.size();
  for (std::size_t s = 0; s < n; ++s) {
    const Vec2 a = frac_[s], b = frac_[(s + 1) % n];
    int side = -1;
    if (a.x == 0.0 && b.x == 0.0)
      side = left;
    else if (a.x == 1.0 && b.x == 1.0)
      side = right;
    else if (a.y == 0.0 && b.y == 0.0)
      side = bottom;
    else if (a.y == 1.0 && b.y == 1.0)
      side = top;
    if (side < 0)
      throw std::invalid_argument("servo box: segment " + std::to_string(s) +
                                  " does not lie along one side of the box");
    side_of_.push_back(side);
  }
}

Vec2 BoxServo::node_at(std::size_t k) const {
  const Vec2 f = frac_[k];
  return {x_[0] + f.x * (x_[1] - x_[0]), y_[0] + f.y * (y_[1] - y_[0])};
}

std::array<double, 4> BoxServo::box() const {
  const double h = started_ ? sim_.time() - last_time_ : 0.0;
  return {x_[0] + v_[left] * h, x_[1] + v_[right] * h, y_[0] + v_[bottom] * h, y_[1] + v_[top] * h};
}

std::vector<Vec2> BoxServo::node_positions() const {
  const auto b = box();
  std::vector<Vec2> out;
  for (const Vec2& f : frac_)
    out.push_back({b[0] + f.x * (b[1] - b[0]), b[2] + f.y * (b[3] - b[2])});
  return out;
}

void BoxServo::update() {
  // Advance the box by the velocities of the last step (the walls moved by the same amounts).
  const double t = sim_.time();
  if (started_) {
    const double h = t - last_time_;
    x_[0] += v_[left] * h, x_[1] += v_[right] * h;
    y_[0] += v_[bottom] * h, y_[1] += v_[top] * h;
  }
  started_ = true;
  last_time_ = t;

  // Measured inward normal force and contact stiffness per side (forces of the last step).
  double force[4] = {0, 0, 0, 0}, stiff[4] = {0, 0, 0, 0};
  const dem::WallSet& ws = sim_.walls();
  for (std::size_t s = 0; s < walls_.size(); ++s) {
    const dem::Wall& w = ws[walls_[s]];
    const int side = side_of_[s];
    const double f = side == left     ? -w.force_x
                     : side == right  ? w.force_x
                     : side == bottom ? -w.force_y
                                      : w.force_y;
    force[side] += f;
    stiff[side] += static_cast<double>(w.n_contacts) * w.contact.wall_normal_stiffness();
  }
  const double lx = x_[1] - x_[0], ly = y_[1] - y_[0];
  const double target[4] = {settings_.sigma_x * ly, settings_.sigma_x * ly, settings_.sigma_y * lx,
                            settings_.sigma_y * lx};
  const double length[4] = {ly, ly, lx, lx};
  const double dt = sim_.timestep() > 0.0 ? sim_.timestep() : 0.0;
  for (int s = 0; s < 4; ++s)
    stress_[s] = force[s] / length[s];
  // Opposite sides move symmetrically on their mean force: servoing each side on its own force
  // lets the box translate (one side chasing, the other retreating) while friction on the other
  // two sides holds the difference, a steady drift that never reaches the target.
  for (int pair = 0; pair < 2; ++pair) {
    const int s0 = 2 * pair, s1 = 2 * pair + 1;
    const double f = 0.5 * (force[s0] + force[s1]), k = 0.5 * (stiff[s0] + stiff[s1]);
    double u_in = settings_.max_velocity; // no contact yet: close in at the cap
    if (k > 0.0 && dt > 0.0)
      u_in = settings_.gain / (k * dt) * (target[s0] - f);
    u_in = std::clamp(u_in, -settings_.max_velocity, settings_.max_velocity);
    v_[s0] = u_in;  // left / bottom move in along +x / +y
    v_[s1] = -u_in; // right / top move in along -x / -y
  }
  // Affine box motion: node velocities interpolated from the sides.
  const std::size_t n = frac_.size();
  dem::WallSet& wm = sim_.walls();
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t b = (s + 1) % n;
    const Vec2 pa = node_at(s), pb = node_at(b);
    const Vec2 fa = frac_[s], fb = frac_[b];
    wm.set_segment_motion(
        walls_[s], pa.x, pa.y, pb.x, pb.y, (1 - fa.x) * v_[left] + fa.x * v_[right],
        (1 - fa.y) * v_[bottom] + fa.y * v_[top], (1 - fb.x) * v_[left] + fb.x * v_[right],
        (1 - fb.y) * v_[bottom] + fb.y * v_[top]);
  }
}

BoxServoState BoxServo::state() const {
  BoxServoState s;
  s.box = {x_[0], x_[1], y_[0], y_[1]};
  std::copy(v_, v_ + 4, s.velocity.begin());
  std::copy(stress_, stress_ + 4, s.stress.begin());
  s.sigma_x = settings_.sigma_x, s.sigma_y = settings_.sigma_y;
  s.gain = settings_.gain, s.max_velocity = settings_.max_velocity;
  s.last_time = last_time_;
  s.started = started_;
  return s;
}

void BoxServo::restore(const BoxServoState& s) {
  if (!(s.box[1] > s.box[0]) || !(s.box[3] > s.box[2]))
    throw std::invalid_argument("servo state: the box has x_max <= x_min or y_max <= y_min");
  if (!(s.sigma_x >= 0.0) || !(s.sigma_y >= 0.0) || !(s.gain > 0.0) || !(s.max_velocity > 0.0))
    throw std::invalid_argument("servo state: sigma_x, sigma_y >= 0, gain > 0 and max_velocity > "
                                "0 required");
  x_[0] = s.box[0], x_[1] = s.box[1], y_[0] = s.box[2], y_[1] = s.box[3];
  std::copy(s.velocity.begin(), s.velocity.end(), v_);
  std::copy(s.stress.begin(), s.stress.end(), stress_);
  settings_.sigma_x = s.sigma_x, settings_.sigma_y = s.sigma_y;
  settings_.gain = s.gain, settings_.max_velocity = s.max_velocity;
  last_time_ = s.last_time;
  started_ = s.started;
}

double BoxServo::max_stress_error() const {
  double e = 0.0;
  const double target[4] = {settings_.sigma_x, settings_.sigma_x, settings_.sigma_y,
                            settings_.sigma_y};
  for (int s = 0; s < 4; ++s)
    e = std::max(e, std::abs(stress_[s] - target[s]) / std::max(target[s], 1e-300));
  return e;
}

} // namespace stratum::coupling
