#include "tunnel_region.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace stratum::driver {

RingNodes ring_nodes(double vessel_radius, double segment_length) {
  RingNodes r;
  // A multiple of 4 (make_ring_grid's circle: nodes on both axes), at least 8.
  const double quarter = 0.5 * std::numbers::pi * vessel_radius / segment_length;
  r.n_around = 4 * std::max(2, static_cast<int>(std::lround(quarter)));
  r.radius = vessel_radius / std::cos(std::numbers::pi / r.n_around);
  return r;
}

void TunnelServo::set_targets(double sigma_x, double sigma_y) {
  if (box_)
    box_->settings().sigma_x = sigma_x, box_->settings().sigma_y = sigma_y;
  else
    ring_->settings().sigma_x = sigma_x, ring_->settings().sigma_y = sigma_y;
}

void TunnelServo::update() {
  if (box_)
    box_->update();
  else
    ring_->update();
}

double TunnelServo::max_stress_error() const {
  return box_ ? box_->max_stress_error() : ring_->max_stress_error();
}

std::vector<coupling::Vec2> TunnelServo::node_positions() const {
  return box_ ? box_->node_positions() : ring_->node_positions();
}

std::array<double, 4> TunnelServo::hole() const {
  if (box_)
    return box_->box();
  const auto s = ring_->stretch();
  return {s[0], s[1], s[2], 0.0};
}

std::string TunnelServo::status() const {
  char buf[120];
  if (box_)
    std::snprintf(buf, sizeof buf, "side stresses %.3g %.3g %.3g %.3g MPa",
                  box_->side_stress(0) * 1e-6, box_->side_stress(1) * 1e-6,
                  box_->side_stress(2) * 1e-6, box_->side_stress(3) * 1e-6);
  else
    std::snprintf(buf, sizeof buf, "mean stress xx %.3g yy %.3g xy %.3g MPa",
                  ring_->stress(0) * 1e-6, ring_->stress(1) * 1e-6, ring_->stress(2) * 1e-6);
  return buf;
}

double distance_to_polyline(const std::vector<coupling::Vec2>& nodes, double x, double y) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const coupling::Vec2 a = nodes[k], b = nodes[(k + 1) % nodes.size()];
    const double ex = b.x - a.x, ey = b.y - a.y;
    const double t = std::clamp(((x - a.x) * ex + (y - a.y) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    d = std::min(d, std::hypot(x - a.x - t * ex, y - a.y - t * ey));
  }
  return d;
}

} // namespace stratum::driver
