#include "tunnel_damage_axis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace stratum::driver {

double principal_axis_deg(const std::vector<std::array<double, 2>>& points) {
  if (points.size() < 3)
    return std::numeric_limits<double>::quiet_NaN();
  double xx = 0, yy = 0, xy = 0;
  for (const auto& p : points)
    xx += p[0] * p[0], yy += p[1] * p[1], xy += p[0] * p[1];
  const double d = 0.5 * std::atan2(2.0 * xy, xx - yy) * 180.0 / std::numbers::pi;
  return d < 0 ? d + 180.0 : d;
}

double axis_spread_deg(const std::vector<std::array<double, 2>>& points, int n_resamples,
                       std::uint64_t seed) {
  const double axis = principal_axis_deg(points);
  if (!std::isfinite(axis) || n_resamples < 1)
    return std::numeric_limits<double>::quiet_NaN();
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  std::vector<std::array<double, 2>> sample(points.size());
  std::vector<double> dev;
  dev.reserve(static_cast<std::size_t>(n_resamples));
  for (int b = 0; b < n_resamples; ++b) {
    for (auto& s : sample)
      s = points[pick(rng)];
    // Axes are directions mod 180 deg: the deviation in [-90, 90).
    const double a = principal_axis_deg(sample);
    dev.push_back(std::abs(std::fmod(a - axis + 270.0, 180.0) - 90.0));
  }
  const auto k = static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(dev.size()))) - 1;
  std::nth_element(dev.begin(), dev.begin() + static_cast<std::ptrdiff_t>(k), dev.end());
  return dev[k];
}

} // namespace stratum::driver
