#pragma once
// The DEM thread count of a run whose steps are timed: a platen test's loading (issue 4
// acceptance 5: one disc on 2 cores), the genesis (GenesisParameters::adaptive_threads) and the
// tunnel's installation and coupled cycles (tools/stratum/scenario_tunnel.cpp).
//
// A step gives bitwise the same result for any thread count (simulation.hpp), so the count may
// change from one step to the next. Two threads pay only when both get a core: on a shared
// machine whose other core is busy they wait at every barrier and a 25 mm disc took 204 s wall on
// two threads against 15 s on one (2026-12-12, load average 4; OMP_WAIT_POLICY=passive: 75 s).
// ThreadGovernor therefore measures: it runs `window` steps on each count, keeps the faster, and
// tries the other again after `interval` steps, the interval doubling (up to `max_interval`) each
// time the trial loses, so that a losing count costs a few windows per disc.
#include <chrono>
#include <cstdint>

namespace stratum::dem {

class ThreadGovernor {
public:
  /// max_threads <= 1: always one thread (no trials). Starts on max_threads.
  explicit ThreadGovernor(int max_threads)
      : max_(max_threads > 1 ? max_threads : 1), current_(max_) {}

  /// The thread count for the next step.
  int threads() const { return current_; }

  /// A new upper bound (the cores a run's other specimens have left, SpecimenTask::
  /// dem_threads_now): when it changes, the governor starts over on it as at construction (runs a
  /// window on it, then tries one thread).
  void set_max_threads(int max_threads);

  /// Records the wall time [s] of the step just run on threads(); may change threads().
  void record(double step_seconds);

  /// One governed step: sets `n_threads` (the simulation's SimulationSettings::n_threads) to
  /// threads(), runs `step` and records its wall time.
  template <class Step> void timed_step(int& n_threads, Step&& step) {
    n_threads = current_;
    const auto t0 = std::chrono::steady_clock::now();
    step();
    record(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }

  static constexpr int window = 100;                   ///< steps timed per count and trial
  static constexpr std::int64_t first_interval = 4000; ///< steps between trials after a switch
  static constexpr std::int64_t max_interval = 64000;  ///< longest gap between trials [steps]

  /// Steps recorded on more than one thread (reporting, tests).
  std::int64_t steps_parallel() const { return steps_parallel_; }

private:
  // kept: time the kept count for a window; trial: the other count for a window, then decide;
  // settled: run the kept count until the next trial is due.
  enum class Phase { kept, trial, settled };
  void switch_to_(int n);

  int max_;
  int current_;
  int kept_count_ = 1;
  Phase phase_ = Phase::kept;
  bool skip_ = true;       ///< the first step after a switch is not timed (thread wake-up)
  int n_ = 0;              ///< steps timed in this window
  double sum_ = 0.0;       ///< their wall time [s]
  double kept_ = 0.0;      ///< mean step time of the kept count's last window [s]
  std::int64_t since_ = 0; ///< steps since the last decision
  std::int64_t interval_ = first_interval;
  std::int64_t steps_parallel_ = 0;
};

} // namespace stratum::dem
