#include "stratum/dem/walls.hpp"

#include "stratum/dem/parameter_check.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stratum::dem {

std::size_t WallSet::add_segment(std::string name, double ax, double ay, double bx, double by,
                                 const LinearModel& contact) {
  const std::string tag = "wall '" + name + "'";
  require_finite(tag + ".ax [m]", ax);
  require_finite(tag + ".ay [m]", ay);
  require_finite(tag + ".bx [m]", bx);
  require_finite(tag + ".by [m]", by);
  const double length = std::hypot(bx - ax, by - ay);
  if (!(length > 0.0))
    throw InvalidParameter(tag + ".length [m]", length, "a wall segment must have non-zero length");
  contact.validate(tag + ".contact");
  Wall w;
  w.kind = WallKind::segment;
  w.name = std::move(name);
  w.ax = ax, w.ay = ay, w.bx = bx, w.by = by;
  w.contact = contact;
  walls_.push_back(w);
  return walls_.size() - 1;
}

std::size_t WallSet::add_vessel(std::string name, double cx, double cy, double radius,
                                const LinearModel& contact) {
  const std::string tag = "wall '" + name + "'";
  require_finite(tag + ".cx [m]", cx);
  require_finite(tag + ".cy [m]", cy);
  require_positive(tag + ".radius [m]", radius);
  contact.validate(tag + ".contact");
  Wall w;
  w.kind = WallKind::vessel;
  w.name = std::move(name);
  w.ax = cx, w.ay = cy, w.radius = radius;
  w.contact = contact;
  walls_.push_back(w);
  return walls_.size() - 1;
}

std::size_t WallSet::index_of(const std::string& name) const {
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].name == name)
      return w;
  throw std::out_of_range("no wall named '" + name + "'");
}

void WallSet::set_segment_motion(std::size_t wi, double ax, double ay, double bx, double by,
                                 double vax, double vay, double vbx, double vby) {
  Wall& w = walls_.at(wi);
  const std::string tag = "wall '" + w.name + "'";
  if (w.kind != WallKind::segment)
    throw InvalidParameter(tag + ".kind", 0.0, "end-point velocities apply to segments only");
  require_finite(tag + ".ax [m]", ax);
  require_finite(tag + ".ay [m]", ay);
  require_finite(tag + ".bx [m]", bx);
  require_finite(tag + ".by [m]", by);
  require_finite(tag + ".vax [m/s]", vax);
  require_finite(tag + ".vay [m/s]", vay);
  require_finite(tag + ".vbx [m/s]", vbx);
  require_finite(tag + ".vby [m/s]", vby);
  const double length = std::hypot(bx - ax, by - ay);
  if (!(length > 0.0))
    throw InvalidParameter(tag + ".length [m]", length, "a wall segment must have non-zero length");
  // The cumulative translation follows the segment's midpoint.
  w.displacement_x += 0.5 * ((ax + bx) - (w.ax + w.bx));
  w.displacement_y += 0.5 * ((ay + by) - (w.ay + w.by));
  w.ax = ax, w.ay = ay, w.bx = bx, w.by = by;
  w.end_velocities = true;
  w.vax = vax, w.vay = vay, w.vbx = vbx, w.vby = vby;
  w.vx = 0.5 * (vax + vbx), w.vy = 0.5 * (vay + vby);
}

void WallSet::move(double dt) {
  for (Wall& w : walls_) {
    if (w.end_velocities) {
      w.ax += w.vax * dt, w.ay += w.vay * dt, w.bx += w.vbx * dt, w.by += w.vby * dt;
      w.displacement_x += 0.5 * (w.vax + w.vbx) * dt;
      w.displacement_y += 0.5 * (w.vay + w.vby) * dt;
      continue;
    }
    const double dx = w.vx * dt, dy = w.vy * dt;
    w.ax += dx, w.ay += dy, w.bx += dx, w.by += dy;
    w.displacement_x += dx, w.displacement_y += dy;
    if (w.kind == WallKind::vessel) {
      w.radius += w.radial_velocity * dt;
      if (!(w.radius > 0.0))
        throw InvalidParameter("wall '" + w.name + "'.radius [m]", w.radius,
                               "the vessel shrank to a non-positive radius");
    }
  }
}

bool WallSet::closest_point(std::size_t wi, double px, double py, double& qx, double& qy) const {
  const Wall& w = walls_[wi];
  if (w.kind == WallKind::segment) {
    const double ex = w.bx - w.ax, ey = w.by - w.ay;
    double s = ((px - w.ax) * ex + (py - w.ay) * ey) / (ex * ex + ey * ey);
    s = std::clamp(s, 0.0, 1.0); // clamping makes the end points point contacts
    qx = w.ax + s * ex;
    qy = w.ay + s * ey;
    return true;
  }
  const double dx = px - w.ax, dy = py - w.ay;
  const double d = std::hypot(dx, dy);
  if (!(d > 0.0))
    return false;
  qx = w.ax + w.radius * dx / d;
  qy = w.ay + w.radius * dy / d;
  return true;
}

void WallSet::velocity_at(std::size_t wi, double qx, double qy, double& ux, double& uy) const {
  const Wall& w = walls_[wi];
  if (w.end_velocities) {
    // v_w(xi) = (1 - xi) v_a + xi v_b (spec §4.3), xi of the point's projection on A-B.
    const double ex = w.bx - w.ax, ey = w.by - w.ay;
    const double xi =
        std::clamp(((qx - w.ax) * ex + (qy - w.ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    ux = (1.0 - xi) * w.vax + xi * w.vbx;
    uy = (1.0 - xi) * w.vay + xi * w.vby;
    return;
  }
  ux = w.vx, uy = w.vy;
  if (w.kind == WallKind::vessel) {
    const double dx = qx - w.ax, dy = qy - w.ay;
    const double d = std::hypot(dx, dy);
    if (d > 0.0)
      ux += w.radial_velocity * dx / d, uy += w.radial_velocity * dy / d;
  }
}

double WallSet::angular_velocity(std::size_t wi) const {
  const Wall& w = walls_[wi];
  if (!w.end_velocities)
    return 0.0;
  const double ex = w.bx - w.ax, ey = w.by - w.ay;
  const double dvx = w.vbx - w.vax, dvy = w.vby - w.vay;
  return (ex * dvy - ey * dvx) / (ex * ex + ey * ey);
}

} // namespace stratum::dem
