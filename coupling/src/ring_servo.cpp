#include "stratum/coupling/ring_servo.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stratum::coupling {

RingServo::RingServo(dem::SimulationCore& sim, std::vector<std::size_t> segment_walls,
                     const std::vector<Vec2>& nodes, double center_x, double center_y,
                     double radius, RingServoSettings settings)
    : sim_(sim), walls_(std::move(segment_walls)), cx_(center_x),
      cy_(center_y), s_{radius, radius, 0.0}, settings_(settings) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("servo ring: radius must be > 0");
  if (walls_.size() != nodes.size() || nodes.size() < 8)
    throw std::invalid_argument("servo ring: " + std::to_string(walls_.size()) + " segments for " +
                                std::to_string(nodes.size()) + " nodes (need equal, >= 8)");
  if (!(settings_.sigma_x >= 0.0) || !(settings_.sigma_y >= 0.0) || !(settings_.gain > 0.0) ||
      !(settings_.max_velocity > 0.0))
    throw std::invalid_argument("servo ring: sigma_x, sigma_y >= 0, gain > 0 and max_velocity > "
                                "0 required");
  for (const Vec2& p : nodes) {
    const double dx = p.x - cx_, dy = p.y - cy_;
    if (!(std::abs(std::hypot(dx, dy) - radius) <= 1e-9 * radius))
      throw std::invalid_argument("servo ring: node (" + std::to_string(p.x) + ", " +
                                  std::to_string(p.y) + ") is not on the circle");
    u_.push_back({dx / radius, dy / radius});
  }
}

std::array<double, 3> RingServo::stretch() const {
  const double h = started_ ? sim_.time() - last_time_ : 0.0;
  return {s_[0] + v_[0] * h, s_[1] + v_[1] * h, s_[2] + v_[2] * h};
}

std::vector<Vec2> RingServo::node_positions() const {
  const auto s = stretch();
  std::vector<Vec2> out;
  for (const Vec2& u : u_)
    out.push_back(map(s, u, cx_, cy_));
  return out;
}

void RingServo::update() {
  const double t = sim_.time();
  if (started_) {
    const double h = t - last_time_;
    for (int c = 0; c < 3; ++c)
      s_[c] += v_[c] * h;
  }
  started_ = true;
  last_time_ = t;

  const std::size_t n = u_.size();
  std::vector<Vec2> p(n);
  for (std::size_t k = 0; k < n; ++k)
    p[k] = map(s_, u_[k], cx_, cy_);
  // Love's formula over the boundary (forces of the last step) and K = -dM/dS per component.
  double m[3] = {0, 0, 0}, stiff[3] = {0, 0, 0}, area = 0.0;
  const dem::WallSet& ws = sim_.walls();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = p[k], b = p[(k + 1) % n];
    area += 0.5 * ((a.x - cx_) * (b.y - cy_) - (b.x - cx_) * (a.y - cy_));
    const dem::Wall& w = ws[walls_[k]];
    const double mx = 0.5 * (a.x + b.x) - cx_, my = 0.5 * (a.y + b.y) - cy_;
    m[0] += w.force_x * mx, m[1] += w.force_y * my;
    m[2] += 0.5 * (w.force_x * my + w.force_y * mx);
    // Outward unit normal of the segment; the midpoint's reference vector (d midpoint / d S).
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    double nx = (b.y - a.y) / len, ny = -(b.x - a.x) / len;
    if (nx * mx + ny * my < 0.0)
      nx = -nx, ny = -ny;
    const Vec2 um{0.5 * (u_[k].x + u_[(k + 1) % n].x), 0.5 * (u_[k].y + u_[(k + 1) % n].y)};
    const double kw = static_cast<double>(w.n_contacts) * w.contact.wall_normal_stiffness();
    stiff[0] += kw * nx * nx * um.x * mx;
    stiff[1] += kw * ny * ny * um.y * my;
    stiff[2] += 0.5 * kw * (nx * um.y + ny * um.x) * (nx * my + ny * mx);
  }
  const double target[3] = {settings_.sigma_x * area, settings_.sigma_y * area, 0.0};
  for (int c = 0; c < 3; ++c)
    stress_[c] = m[c] / area;
  const double dt = sim_.timestep() > 0.0 ? sim_.timestep() : 0.0;
  for (int c = 0; c < 3; ++c) {
    // No contact yet: the diagonal closes in at the cap, the shear waits.
    double rate = c < 2 ? -settings_.max_velocity : 0.0;
    if (stiff[c] > 0.0 && dt > 0.0)
      rate = -settings_.gain / (stiff[c] * dt) * (target[c] - m[c]);
    v_[c] = std::clamp(rate, -settings_.max_velocity, settings_.max_velocity);
  }
  dem::WallSet& wm = sim_.walls();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t j = (k + 1) % n;
    const Vec2 va = map(v_, u_[k], 0.0, 0.0), vb = map(v_, u_[j], 0.0, 0.0);
    wm.set_segment_motion(walls_[k], p[k].x, p[k].y, p[j].x, p[j].y, va.x, va.y, vb.x, vb.y);
  }
}

RingServoState RingServo::state() const {
  RingServoState st;
  st.stretch = s_, st.velocity = v_;
  st.stress = {stress_[0], stress_[1], stress_[2]};
  st.sigma_x = settings_.sigma_x, st.sigma_y = settings_.sigma_y;
  st.gain = settings_.gain, st.max_velocity = settings_.max_velocity;
  st.last_time = last_time_, st.started = started_;
  return st;
}

void RingServo::restore(const RingServoState& st) {
  for (double v : {st.stretch[0], st.stretch[1], st.stretch[2], st.velocity[0], st.velocity[1],
                   st.velocity[2], st.stress[0], st.stress[1], st.stress[2], st.last_time})
    if (!std::isfinite(v))
      throw std::invalid_argument("servo ring state: non-finite value");
  if (!(st.stretch[0] * st.stretch[1] - st.stretch[2] * st.stretch[2] > 0.0) || !(st.gain > 0.0) ||
      !(st.max_velocity > 0.0) || !(st.sigma_x >= 0.0) || !(st.sigma_y >= 0.0))
    throw std::invalid_argument("servo ring state: stretch not positive definite, or bad settings");
  s_ = st.stretch, v_ = st.velocity;
  for (int c = 0; c < 3; ++c)
    stress_[c] = st.stress[static_cast<std::size_t>(c)];
  settings_.sigma_x = st.sigma_x, settings_.sigma_y = st.sigma_y;
  settings_.gain = st.gain, settings_.max_velocity = st.max_velocity;
  last_time_ = st.last_time, started_ = st.started;
}

double RingServo::max_stress_error() const {
  const double sx = std::max(settings_.sigma_x, 1e-300), sy = std::max(settings_.sigma_y, 1e-300);
  return std::max({std::abs(stress_[0] - settings_.sigma_x) / sx,
                   std::abs(stress_[1] - settings_.sigma_y) / sy,
                   std::abs(stress_[2]) / std::max(sx, sy)});
}

} // namespace stratum::coupling
