#include "stratum/dem/thread_governor.hpp"

#include <algorithm>

namespace stratum::dem {

void ThreadGovernor::switch_to_(int n) {
  if (n != current_)
    skip_ = true;
  current_ = n;
  n_ = 0;
  sum_ = 0.0;
}

void ThreadGovernor::set_max_threads(int max_threads) {
  const int m = max_threads > 1 ? max_threads : 1;
  if (m == max_)
    return;
  max_ = m;
  phase_ = Phase::kept;
  interval_ = first_interval;
  since_ = 0;
  switch_to_(m);
}

void ThreadGovernor::record(double step_seconds) {
  if (max_ <= 1)
    return;
  if (current_ > 1)
    ++steps_parallel_;
  if (phase_ == Phase::settled) {
    if (++since_ < interval_ - window)
      return;
    phase_ = Phase::kept; // time the kept count just before the trial
    switch_to_(current_);
    return;
  }
  if (skip_) {
    skip_ = false;
    return;
  }
  sum_ += step_seconds;
  if (++n_ < window)
    return;
  const double mean = sum_ / n_;
  if (phase_ == Phase::kept) {
    kept_count_ = current_;
    kept_ = mean;
    phase_ = Phase::trial;
    switch_to_(current_ > 1 ? 1 : max_);
    return;
  }
  // The trial's count wins only if it is faster: a switch resets the interval, a loss doubles it.
  if (mean < kept_) {
    interval_ = first_interval;
    switch_to_(current_);
  } else {
    interval_ = std::min(2 * interval_, max_interval);
    switch_to_(kept_count_);
  }
  phase_ = Phase::settled;
  since_ = 0;
}

} // namespace stratum::dem
