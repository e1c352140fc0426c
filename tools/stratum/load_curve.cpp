#include "load_curve.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace stratum::driver {

PeakTracker::PeakTracker(std::size_t window, double f_stop)
    : window_(std::max<std::size_t>(window, 1)), f_stop_(f_stop), ring_(window_, 0.0) {
  if (!(f_stop > 0.0 && f_stop < 1.0)) {
    throw std::invalid_argument("stop fraction f_stop must lie in (0, 1)");
  }
}

void PeakTracker::add(double x, double force) {
  if (count_ == window_) {
    sum_ -= ring_[next_];
  } else {
    ++count_;
  }
  ring_[next_] = force;
  sum_ += force;
  next_ = (next_ + 1) % window_;
  filtered_ = sum_ / static_cast<double>(count_);
  // The peak is tracked on full windows only: a partly filled window is start-up noise.
  if (count_ == window_ && filtered_ > peak_) {
    peak_ = filtered_;
    peak_at_ = x;
  }
}

void PeakTracker::restore(const State& s) {
  if (s.ring.size() != window_ || s.next >= window_ || s.count > window_) {
    throw std::invalid_argument("peak tracker state: window " + std::to_string(s.ring.size()) +
                                " (position " + std::to_string(s.next) + ", count " +
                                std::to_string(s.count) + ") does not fit the window " +
                                std::to_string(window_));
  }
  ring_ = s.ring;
  next_ = s.next;
  count_ = s.count;
  sum_ = s.sum;
  filtered_ = s.filtered;
  peak_ = s.peak;
  peak_at_ = s.peak_at;
}

bool PeakTracker::stop_reached() const {
  // A full window is required so that start-up noise cannot end the test.
  return count_ == window_ && peak_ > 0.0 && filtered_ <= f_stop_ * peak_;
}

double brazilian_strength(double peak_force, double diameter, double thickness) {
  return 2.0 * peak_force / (std::numbers::pi * diameter * thickness);
}

std::vector<double> normalised_strength(const std::vector<double>& strengths) {
  const double m = strengths.empty() ? 0.0 : *std::max_element(strengths.begin(), strengths.end());
  std::vector<double> out(strengths.size(), 0.0);
  if (m > 0.0) {
    for (std::size_t i = 0; i < strengths.size(); ++i) {
      out[i] = strengths[i] / m;
    }
  }
  return out;
}

namespace {
// Strain at which the loading branch [0, ipeak] first reaches stress s (linear interpolation).
double strain_at_stress(const std::vector<double>& e, const std::vector<double>& s,
                        std::size_t ipeak, double target) {
  for (std::size_t i = 1; i <= ipeak; ++i) {
    if (s[i] >= target) {
      const double ds = s[i] - s[i - 1];
      const double w = ds > 0.0 ? (target - s[i - 1]) / ds : 1.0;
      return e[i - 1] + w * (e[i] - e[i - 1]);
    }
  }
  return e[ipeak];
}
} // namespace

UniaxialModuli uniaxial_moduli(const std::vector<double>& strain,
                               const std::vector<double>& stress) {
  if (strain.size() != stress.size() || strain.size() < 3) {
    throw std::invalid_argument("uniaxial curve needs at least 3 (strain, stress) samples");
  }
  const auto ipeak = static_cast<std::size_t>(
      std::distance(stress.begin(), std::max_element(stress.begin(), stress.end())));
  UniaxialModuli m;
  m.peak_stress = stress[ipeak];
  if (ipeak < 2 || m.peak_stress <= 0.0) {
    throw std::invalid_argument("uniaxial curve has no loading branch before its peak");
  }
  const double e_half = strain_at_stress(strain, stress, ipeak, 0.5 * m.peak_stress);
  const double e0 = strain.front();
  m.e50 = e_half > e0 ? 0.5 * m.peak_stress / (e_half - e0) : 0.0;
  // Tangent: least squares over the samples of the loading branch between 25 % and 75 % of peak.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i <= ipeak; ++i) {
    if (stress[i] >= 0.25 * m.peak_stress && stress[i] <= 0.75 * m.peak_stress) {
      sx += strain[i];
      sy += stress[i];
      sxx += strain[i] * strain[i];
      sxy += strain[i] * stress[i];
      ++n;
    }
  }
  const double det = static_cast<double>(n) * sxx - sx * sx;
  if (n >= 2 && det > 0.0) {
    m.e_tangent = (static_cast<double>(n) * sxy - sx * sy) / det;
  } else {
    throw std::invalid_argument("uniaxial curve has fewer than 2 samples between 25 % and 75 % of "
                                "its peak; record the curve more often");
  }
  return m;
}

} // namespace stratum::driver
