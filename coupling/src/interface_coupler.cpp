#include "stratum/coupling/interface_coupler.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace stratum::coupling {

InterfaceCoupler::InterfaceCoupler(GridInterfaceView& grid, ParticleWallView& particles,
                                   int exchange_interval)
    : grid_(grid), particles_(particles), interval_(exchange_interval) {
  const std::size_t n = grid_.n_interface_nodes();
  if (n < 3) {
    throw std::invalid_argument("coupling interface: " + std::to_string(n) +
                                " nodes; a closed interface needs at least 3");
  }
  if (particles_.n_segments() != n) {
    throw std::invalid_argument("coupling interface: " + std::to_string(particles_.n_segments()) +
                                " wall segments for " + std::to_string(n) +
                                " interface nodes; a closed interface has one segment per node");
  }
  if (exchange_interval < 1) {
    throw std::invalid_argument(
        "coupling exchange interval = " + std::to_string(exchange_interval) + ": must be >= 1");
  }
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = grid_.node_position(k);
    const Vec2 b = grid_.node_position((k + 1) % n);
    if (std::hypot(b.x - a.x, b.y - a.y) <= 0.0) {
      throw std::invalid_argument("coupling interface does not close: edge " + std::to_string(k) +
                                  " has zero length");
    }
  }
  node_force_.assign(n, Vec2{});
  node_stiffness_.assign(n, 0.0);
}

void InterfaceCoupler::move_segments() {
  if (cycle_ % static_cast<std::uint64_t>(interval_) != 0) {
    return;
  }
  const std::size_t n = grid_.n_interface_nodes();
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t b = (s + 1) % n;
    particles_.set_segment(s, grid_.node_position(s), grid_.node_position(b),
                           grid_.node_velocity(s), grid_.node_velocity(b));
  }
}

CouplerPower InterfaceCoupler::transfer_forces() {
  const std::size_t n = grid_.n_interface_nodes();
  CouplerPower power;
  if (cycle_ % static_cast<std::uint64_t>(interval_) == 0) {
    node_force_.assign(n, Vec2{});
    node_stiffness_.assign(n, 0.0);
    for (std::size_t s = 0; s < n; ++s) {
      const std::size_t b = (s + 1) % n;
      const Vec2 xa = grid_.node_position(s), xb = grid_.node_position(b);
      const Vec2 va = grid_.node_velocity(s), vb = grid_.node_velocity(b);
      for (const SegmentContact& c : particles_.segment_contacts(s)) {
        const double xi = segment_parameter(xa, xb, c.point);
        const auto split = split_force(c.force, xi);
        node_force_[s].x += split[0].x;
        node_force_[s].y += split[0].y;
        node_force_[b].x += split[1].x;
        node_force_[b].y += split[1].y;
        node_stiffness_[s] += (1.0 - xi) * c.stiffness;
        node_stiffness_[b] += xi * c.stiffness;
        const Vec2 vw = interpolate_velocity(va, vb, xi);
        power.segments += c.force.x * vw.x + c.force.y * vw.y;
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    grid_.add_node_force(k, node_force_[k]);
    grid_.add_node_stiffness(k, node_stiffness_[k]);
    const Vec2 v = grid_.node_velocity(k);
    power.nodes += node_force_[k].x * v.x + node_force_[k].y * v.y;
  }
  ++cycle_;
  return power;
}

void InterfaceCoupler::save_state(CouplingState& s) const {
  s.exchange_interval = interval_;
  s.exchange_cycles = cycle_;
  s.node_fx.clear(), s.node_fy.clear();
  for (const Vec2& f : node_force_)
    s.node_fx.push_back(f.x), s.node_fy.push_back(f.y);
  s.node_stiffness = node_stiffness_;
}

void InterfaceCoupler::load_state(const CouplingState& s) {
  const std::size_t n = node_force_.size();
  if (s.node_fx.size() != n || s.node_fy.size() != n || s.node_stiffness.size() != n)
    throw std::invalid_argument("coupling state: node forces of " +
                                std::to_string(s.node_fx.size()) +
                                " interface nodes, this "
                                "interface has " +
                                std::to_string(n));
  if (s.exchange_interval != interval_)
    throw std::invalid_argument("coupling state: exchange interval " +
                                std::to_string(s.exchange_interval) + ", this coupler has " +
                                std::to_string(interval_));
  cycle_ = s.exchange_cycles;
  for (std::size_t k = 0; k < n; ++k)
    node_force_[k] = Vec2{s.node_fx[k], s.node_fy[k]};
  node_stiffness_ = s.node_stiffness;
}

Vec2 InterfaceCoupler::total_node_force() const {
  Vec2 t;
  for (const Vec2& f : node_force_) {
    t.x += f.x;
    t.y += f.y;
  }
  return t;
}

} // namespace stratum::coupling
