#include "platen_test_speed.hpp"

#include <algorithm>

namespace stratum::driver {

PlatenSpeedControl::PlatenSpeedControl(const PlatenSpeedRule& rule)
    : rule_(rule), t_ramp_(2.0 * rule.ramp_travel / rule.velocity) {}

double PlatenSpeedControl::next(double time, double dt, double travel, double imbalance,
                                bool cracked) {
  const double v = rule_.velocity;
  if (time < t_ramp_ || !rule_.adaptive) {
    // The start ramp, the same in both modes (§1.6): 0 → v over a closure of 2·ramp_travel.
    v_ = v * std::min(1.0, time / t_ramp_);
  } else {
    if (cracked && !latched_) {
      latched_ = true;
      latched_travel_ = travel;
    }
    double target = v;
    if (!latched_ && imbalance <= rule_.balance_tolerance)
      target = std::clamp(v * travel / (2.0 * rule_.ramp_travel), v, rule_.velocity_max);
    // Rise no faster than the target itself does on the elastic branch, dv/dt = v_·v/u_ramp (at
    // v_ = v the start ramp's acceleration v / t_ramp), also after the imbalance gate opens; drop
    // at once.
    const double rise = v_ * v / (2.0 * rule_.ramp_travel) * dt;
    v_ = target > v_ ? std::min(target, v_ + rise) : target;
  }
  v_peak_ = std::max(v_peak_, v_);
  return v_;
}

void PlatenSpeedControl::restore(const State& s) {
  v_ = s.v;
  v_peak_ = s.v_peak;
  latched_travel_ = s.latched_travel;
  latched_ = s.latched;
}

} // namespace stratum::driver
