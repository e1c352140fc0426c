#pragma once
// The platen speed of a loading test (spec dem.md §1.6, §7.2, §8). "constant": the speed is ramped
// from 0 to v over the start ramp and held at v (the quasi-static speed). "adaptive": the same
// start ramp, then on the elastic branch the speed may rise toward v_max while the specimen is
// calm, and it returns to v for the rest of the test at the first bond that breaks:
//   v_target = clamp(v · u / u_ramp, v, v_max),   u = platen closure, u_ramp = 2·ramp_travel
// (the closure at the end of the start ramp). With rigid platens the specimen's velocity field
// scales with the platen speed and its elastic state with the closure, so the quasi-static errors
// grow with v/u: the lag across the specimen relative to the force, v·t_transit/u, and the
// kinetic-to-strain energy ratio of §1.6 check 3, ∝ (v/u)². Keeping v/u at its end-of-ramp value
// bounds both by what the constant-speed run itself accepts at the end of its ramp, whatever the
// specimen size (no length or time constant enters). The speed rises no faster than the target
// does, dv/dt ≤ v_now·v/u_ramp (at v_now = v the start ramp's acceleration: no wave, §1.6), and
// drops at once (a lower platen speed is no shock: the platens keep closing). While the
// moving-average platen force imbalance exceeds monitor.balance_tolerance (§1.6 check 1) the
// target is v. The first crack (an FJ element or an SJ breaking) latches v: the peak and the
// post-peak branch, where bonds break and the test is rate-sensitive, run at the quasi-static
// speed as in the constant mode. Every input is a deterministic function of the simulation
// state, so the speed history does not depend on the thread count. Measured (docs/cases.md): bonds
// start breaking at 7-61 % of the peak closure, so a disc saves only 4-7 % of its steps; the
// default stays "constant".

#include <cmath>

namespace stratum::driver {

/// Platen force imbalance |F_top - F_bot| / ((F_top + F_bot) / 2) of two (moving-average) platen
/// forces, 0 while their mean is not positive (spec §1.6 check 1): the speed rule's gate and the
/// quasi-static monitor of the loading test.
inline double platen_imbalance(double f_top, double f_bottom) {
  const double mean = 0.5 * (f_top + f_bottom);
  return mean > 0.0 ? std::abs(f_top - f_bottom) / mean : 0.0;
}

/// Case values of the speed rule (loading.platen_speed_control, loading.platen_velocity,
/// loading.platen_velocity_max, loading.ramp_travel, monitor.balance_tolerance).
struct PlatenSpeedRule {
  bool adaptive = false;
  double velocity = 0.05;          ///< quasi-static speed of each platen [m/s]
  double velocity_max = 0.05;      ///< adaptive: highest speed on the elastic branch [m/s]
  double ramp_travel = 2e-6;       ///< travel of each platen during the start ramp [m]
  double balance_tolerance = 0.02; ///< moving-average |F_top − F_bot| / F above which v is used
};

/// The speed of each platen, step by step (see the top of this file).
class PlatenSpeedControl {
public:
  explicit PlatenSpeedControl(const PlatenSpeedRule& rule);

  /// Speed for the next step. `time`: loading time so far [s]; `dt`: time step [s]; `travel`:
  /// total platen closure [m]; `imbalance`: moving-average platen force imbalance [-];
  /// `cracked`: a bond has broken since the loading started.
  double next(double time, double dt, double travel, double imbalance, bool cracked);

  double velocity() const { return v_; }
  /// Highest speed used so far [m/s].
  double velocity_peak() const { return v_peak_; }
  /// True once the speed is held at the quasi-static speed for the rest of the test.
  bool latched() const { return latched_; }
  /// Closure at which the speed latched (-1: not latched) [m].
  double latched_at_travel() const { return latched_travel_; }

  /// Everything next() changes, for checkpoints (a restored control continues bitwise).
  struct State {
    double v = 0.0, v_peak = 0.0, latched_travel = -1.0;
    bool latched = false;
  };
  State state() const { return {v_, v_peak_, latched_travel_, latched_}; }
  void restore(const State& s);

private:
  PlatenSpeedRule rule_;
  double t_ramp_; // duration of the start ramp [s]
  double v_ = 0.0, v_peak_ = 0.0, latched_travel_ = -1.0;
  bool latched_ = false;
};

} // namespace stratum::driver
