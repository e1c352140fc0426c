#include "stratum/dem/joint_set.hpp"

#include "stratum/dem/parameter_check.hpp"

#include <algorithm>
#include <cmath>

namespace stratum::dem {

void JointSet::validate() const {
  require_finite("joint_set.angle [rad]", angle);
  require_positive("joint_set.spacing [m]", spacing);
  require_finite("joint_set.offset [m]", offset);
  require_finite("joint_set.origin_x [m]", origin_x);
  require_finite("joint_set.origin_y [m]", origin_y);
}

double JointSet::normal_x() const {
  return std::cos(angle);
}
double JointSet::normal_y() const {
  return -std::sin(angle);
}

std::int64_t JointSet::slab(double x, double y) const {
  const double d = (x - origin_x) * normal_x() + (y - origin_y) * normal_y() - offset;
  return static_cast<std::int64_t>(std::floor(d / spacing));
}

bool JointSet::crosses(double x1, double y1, double x2, double y2, std::int64_t& plane) const {
  const std::int64_t k1 = slab(x1, y1), k2 = slab(x2, y2);
  if (k1 == k2) {
    return false;
  }
  // Plane k separates slab k−1 from slab k.
  plane = k2 > k1 ? k1 + 1 : k1;
  return true;
}

double JointSet::length_in_circle(double cx, double cy, double radius) const {
  const double nx = normal_x(), ny = normal_y();
  const double dc = (cx - origin_x) * nx + (cy - origin_y) * ny - offset;
  const auto k_lo = static_cast<std::int64_t>(std::ceil((dc - radius) / spacing));
  const auto k_hi = static_cast<std::int64_t>(std::floor((dc + radius) / spacing));
  double total = 0.0;
  for (std::int64_t k = k_lo; k <= k_hi; ++k) {
    const double h = static_cast<double>(k) * spacing - dc;
    total += 2.0 * std::sqrt(std::max(radius * radius - h * h, 0.0));
  }
  return total;
}

double JointSet::length_in_rectangle(double xmin, double ymin, double xmax, double ymax) const {
  const double nx = normal_x(), ny = normal_y();
  // Each plane is the line {p : (p − o)·n = offset + k s}; clip it to the rectangle (Liang–Barsky
  // on the line parametrised along its direction t = (−n_y, n_x)).
  const double tx = -ny, ty = nx;
  const double corners[4][2] = {{xmin, ymin}, {xmax, ymin}, {xmin, ymax}, {xmax, ymax}};
  double dmin = 1e300, dmax = -1e300;
  for (const auto& c : corners) {
    const double d = (c[0] - origin_x) * nx + (c[1] - origin_y) * ny - offset;
    dmin = std::min(dmin, d);
    dmax = std::max(dmax, d);
  }
  double total = 0.0;
  for (auto k = static_cast<std::int64_t>(std::ceil(dmin / spacing));
       k <= static_cast<std::int64_t>(std::floor(dmax / spacing)); ++k) {
    const double d = static_cast<double>(k) * spacing + offset;
    const double px = origin_x + d * nx, py = origin_y + d * ny; // a point on the line
    double lo = -1e300, hi = 1e300;
    const double dir[2] = {tx, ty}, pt[2] = {px, py}, mn[2] = {xmin, ymin}, mx[2] = {xmax, ymax};
    bool empty = false;
    for (int a = 0; a < 2; ++a) {
      if (std::abs(dir[a]) < 1e-15) {
        if (pt[a] < mn[a] || pt[a] > mx[a]) {
          empty = true;
        }
        continue;
      }
      double t0 = (mn[a] - pt[a]) / dir[a], t1 = (mx[a] - pt[a]) / dir[a];
      if (t0 > t1) {
        std::swap(t0, t1);
      }
      lo = std::max(lo, t0);
      hi = std::min(hi, t1);
    }
    if (!empty && hi > lo) {
      total += hi - lo;
    }
  }
  return total;
}

std::optional<JointCrossing> find_joint_crossing(const std::vector<JointSet>& sets, double x1,
                                                 double y1, double x2, double y2) {
  for (std::size_t s = 0; s < sets.size(); ++s) {
    std::int64_t plane = 0;
    if (sets[s].crosses(x1, y1, x2, y2, plane)) {
      return JointCrossing{s, plane, sets[s].normal_x(), sets[s].normal_y()};
    }
  }
  return std::nullopt;
}

} // namespace stratum::dem
