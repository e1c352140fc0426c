#include "stratum/continuum/grid.hpp"

#include "stratum/continuum/parameter_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>
#include <string>

namespace stratum::continuum {

namespace {

void require_count(const std::string& name, int value, int minimum) {
  if (value < minimum) {
    std::ostringstream os;
    os << "must be >= " << minimum;
    throw InvalidParameter(name, value, os.str());
  }
}

// Radial node fraction of RingGridSpec: a fixed continuous map so refinement keeps the grading.
double radial_fraction(double t, double grading) {
  const double beta = std::log(grading);
  if (std::fabs(beta) < 1e-12) {
    return t;
  }
  return std::expm1(beta * t) / std::expm1(beta);
}

struct Point {
  double x, y;
};

// Point k of n on the perimeter of the rectangle [cx-hw, cx+hw] x [cy-hh, cy+hh], counter-clockwise
// from the lower-right corner, nx zones on the horizontal sides and ny on the vertical ones.
Point rectangle_point(int k, int nx, int ny, double cx, double cy, double hw, double hh) {
  if (k < ny) {
    return {cx + hw, cy - hh + 2.0 * hh * k / ny};
  }
  k -= ny;
  if (k < nx) {
    return {cx + hw - 2.0 * hw * k / nx, cy + hh};
  }
  k -= nx;
  if (k < ny) {
    return {cx - hw, cy + hh - 2.0 * hh * k / ny};
  }
  k -= ny;
  return {cx - hw + 2.0 * hw * k / nx, cy - hh};
}

// Distance from (cx, cy) along the unit direction (ux, uy) to the boundary of the box it lies in.
double ray_to_box(double cx, double cy, double ux, double uy, const RingGridSpec& s) {
  double t = 1e300;
  if (ux > 1e-14)
    t = std::min(t, (s.x_max - cx) / ux);
  if (ux < -1e-14)
    t = std::min(t, (s.x_min - cx) / ux);
  if (uy > 1e-14)
    t = std::min(t, (s.y_max - cy) / uy);
  if (uy < -1e-14)
    t = std::min(t, (s.y_min - cy) / uy);
  return t;
}

void fill_box_sides(Grid& g, double x_min, double x_max, double y_min, double y_max) {
  const double tol = 1e-9 * std::max(x_max - x_min, y_max - y_min);
  for (int n : g.outer_nodes) {
    if (std::fabs(g.x[n] - x_min) < tol)
      g.left_nodes.push_back(n);
    if (std::fabs(g.x[n] - x_max) < tol)
      g.right_nodes.push_back(n);
    if (std::fabs(g.y[n] - y_min) < tol)
      g.bottom_nodes.push_back(n);
    if (std::fabs(g.y[n] - y_max) < tol)
      g.top_nodes.push_back(n);
  }
}

void throw_outside(const std::string& name, double value, const char* side, double reach,
                   double limit) {
  std::ostringstream os;
  os << "the hole must lie inside the grid: it reaches " << side << " = " << reach
     << " m, the grid ends at " << limit << " m";
  throw InvalidParameter(name, value, os.str());
}

} // namespace

Grid make_block_grid(const BlockGridSpec& s) {
  require_finite("grid.x0", s.x0);
  require_finite("grid.y0", s.y0);
  require_positive("grid.zone_size_x", s.zone_size_x);
  require_positive("grid.zone_size_y", s.zone_size_y);
  require_count("grid.n_x", s.n_x, 1);
  require_count("grid.n_y", s.n_y, 1);
  Grid g;
  g.n_i = s.n_x;
  g.n_j = s.n_y;
  const int nx1 = s.n_x + 1;
  for (int j = 0; j <= s.n_y; ++j) {
    for (int i = 0; i <= s.n_x; ++i) {
      g.x.push_back(s.x0 + s.zone_size_x * i);
      g.y.push_back(s.y0 + s.zone_size_y * j);
    }
  }
  auto id = [nx1](int i, int j) { return j * nx1 + i; };
  for (int j = 0; j < s.n_y; ++j) {
    for (int i = 0; i < s.n_x; ++i) {
      g.zones.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  // Outer boundary counter-clockwise from the lower-left corner.
  for (int i = 0; i < s.n_x; ++i)
    g.outer_nodes.push_back(id(i, 0));
  for (int j = 0; j < s.n_y; ++j)
    g.outer_nodes.push_back(id(s.n_x, j));
  for (int i = s.n_x; i > 0; --i)
    g.outer_nodes.push_back(id(i, s.n_y));
  for (int j = s.n_y; j > 0; --j)
    g.outer_nodes.push_back(id(0, j));
  const auto n_out = g.outer_nodes.size();
  for (std::size_t k = 0; k < n_out; ++k) {
    g.outer_edges.push_back({g.outer_nodes[k], g.outer_nodes[(k + 1) % n_out]});
  }
  fill_box_sides(g, s.x0, s.x0 + s.zone_size_x * s.n_x, s.y0, s.y0 + s.zone_size_y * s.n_y);
  return g;
}

Grid make_ring_grid(const RingGridSpec& s) {
  require_finite("grid.center_x", s.center_x);
  require_finite("grid.center_y", s.center_y);
  require_count("grid.n_radial", s.n_radial, 1);
  require_positive("grid.grading", s.grading);
  const bool circle = s.hole_shape == HoleShape::circle;
  const bool ellipse = s.hole_shape == HoleShape::ellipse;
  if (circle) {
    require_positive("hole.radius", s.hole_radius);
    require_count("grid.n_around", s.n_around, 8);
  } else if (ellipse) {
    require_positive("hole.half_width", s.hole_half_width);
    require_positive("hole.half_height", s.hole_half_height);
    require_count("grid.n_around", s.n_around, 8);
    require_finite("hole.shear", s.hole_shear);
    require_positive("hole.half_width x hole.half_height - hole.shear^2",
                     s.hole_half_width * s.hole_half_height - s.hole_shear * s.hole_shear);
  } else {
    require_positive("hole.half_width", s.hole_half_width);
    require_positive("hole.half_height", s.hole_half_height);
    require_count("grid.n_around", s.n_around, 4);
    if (s.n_around % 2 != 0) {
      throw InvalidParameter("grid.n_around", s.n_around,
                             "must be even for a rectangular hole (opposite sides match)");
    }
  }
  const double hx = circle ? s.hole_radius : s.hole_half_width;
  const double hy = circle ? s.hole_radius : s.hole_half_height;
  const std::string hx_name = circle ? "hole.radius" : "hole.half_width";
  const std::string hy_name = circle ? "hole.radius" : "hole.half_height";
  // Extent of the hole along x and y from its centre (the ellipse's bounding box).
  const double ext_x = ellipse ? std::hypot(hx, s.hole_shear) : hx;
  const double ext_y = ellipse ? std::hypot(hy, s.hole_shear) : hy;
  if (s.outer_shape == OuterShape::box) {
    require_finite("grid.x_min", s.x_min);
    require_finite("grid.x_max", s.x_max);
    require_finite("grid.y_min", s.y_min);
    require_finite("grid.y_max", s.y_max);
    require_positive("grid.x_max - grid.x_min", s.x_max - s.x_min);
    require_positive("grid.y_max - grid.y_min", s.y_max - s.y_min);
    if (s.center_x + ext_x >= s.x_max)
      throw_outside(hx_name, hx, "x", s.center_x + ext_x, s.x_max);
    if (s.center_x - ext_x <= s.x_min)
      throw_outside(hx_name, hx, "x", s.center_x - ext_x, s.x_min);
    if (s.center_y + ext_y >= s.y_max)
      throw_outside(hy_name, hy, "y", s.center_y + ext_y, s.y_max);
    if (s.center_y - ext_y <= s.y_min)
      throw_outside(hy_name, hy, "y", s.center_y - ext_y, s.y_min);
  } else {
    require_positive("grid.outer_radius", s.outer_radius);
    const double reach = circle ? hx : ellipse ? std::max(ext_x, ext_y) : std::hypot(hx, hy);
    if (reach >= s.outer_radius) {
      throw_outside(hx_name, hx, "r", reach, s.outer_radius);
    }
  }

  const int n = s.n_around;
  int nx = 0, ny = 0;
  if (!circle && !ellipse) {
    const double lx = 2.0 * hx, ly = 2.0 * hy;
    nx = std::clamp(static_cast<int>(std::lround(n * lx / (2.0 * (lx + ly)))), 1, n / 2 - 1);
    ny = n / 2 - nx;
  }
  std::vector<Point> inner(n), outer(n);
  for (int k = 0; k < n; ++k) {
    if (circle || ellipse) {
      const double phi = 2.0 * std::numbers::pi * k / n;
      const double sh = ellipse ? s.hole_shear : 0.0;
      inner[k] = {s.center_x + hx * std::cos(phi) + sh * std::sin(phi),
                  s.center_y + sh * std::cos(phi) + hy * std::sin(phi)};
    } else {
      inner[k] = rectangle_point(k, nx, ny, s.center_x, s.center_y, hx, hy);
    }
    const double dx = inner[k].x - s.center_x, dy = inner[k].y - s.center_y;
    const double len = std::hypot(dx, dy);
    const double ux = dx / len, uy = dy / len;
    if (s.outer_shape == OuterShape::circle) {
      outer[k] = {s.center_x + s.outer_radius * ux, s.center_y + s.outer_radius * uy};
    } else if (circle || ellipse) {
      const double t = ray_to_box(s.center_x, s.center_y, ux, uy, s);
      outer[k] = {s.center_x + t * ux, s.center_y + t * uy};
    } else {
      // Rectangle in a box: the same perimeter parametrisation, corner to corner.
      outer[k] = rectangle_point(k, nx, ny, 0.5 * (s.x_min + s.x_max), 0.5 * (s.y_min + s.y_max),
                                 0.5 * (s.x_max - s.x_min), 0.5 * (s.y_max - s.y_min));
    }
  }
  Grid g;
  g.n_i = n;
  g.n_j = s.n_radial;
  for (int j = 0; j <= s.n_radial; ++j) {
    const double f = radial_fraction(static_cast<double>(j) / s.n_radial, s.grading);
    for (int k = 0; k < n; ++k) {
      g.x.push_back(inner[k].x + f * (outer[k].x - inner[k].x));
      g.y.push_back(inner[k].y + f * (outer[k].y - inner[k].y));
    }
  }
  auto id = [n](int i, int j) { return j * n + (i % n); };
  for (int j = 0; j < s.n_radial; ++j) {
    for (int i = 0; i < n; ++i) {
      g.zones.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
    }
  }
  for (int i = 0; i < n; ++i) {
    g.inner_nodes.push_back(id(i, 0));
    g.inner_edges.push_back({id(i + 1, 0), id(i, 0)}); // hole traversed clockwise: grid on the left
    g.outer_nodes.push_back(id(i, s.n_radial));
    g.outer_edges.push_back({id(i, s.n_radial), id(i + 1, s.n_radial)});
  }
  if (s.outer_shape == OuterShape::box) {
    fill_box_sides(g, s.x_min, s.x_max, s.y_min, s.y_max);
  }
  check_grid_geometry(g);
  return g;
}

void check_grid_geometry(const Grid& g) {
  static constexpr int tri[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}};
  for (int z = 0; z < g.n_zones(); ++z) {
    const auto& c = g.zones[z];
    for (int a = 0; a < 4; ++a) {
      if (c[a] < 0 || c[a] >= g.n_nodes()) {
        throw InvalidParameter("zone[" + std::to_string(z) + "].corner", c[a],
                               "node index out of range");
      }
    }
    double longest2 = 0.0;
    for (int a = 0; a < 4; ++a) {
      const int p = c[a], q = c[(a + 1) % 4];
      longest2 = std::max(longest2, std::pow(g.x[q] - g.x[p], 2) + std::pow(g.y[q] - g.y[p], 2));
    }
    for (const auto& t : tri) {
      const int p = c[t[0]], q = c[t[1]], r = c[t[2]];
      const double area2 =
          (g.x[q] - g.x[p]) * (g.y[r] - g.y[p]) - (g.x[r] - g.x[p]) * (g.y[q] - g.y[p]);
      std::ostringstream name;
      name << "zone[" << z << "] (corners " << c[0] << "," << c[1] << "," << c[2] << "," << c[3]
           << " at (" << g.x[c[0]] << ", " << g.y[c[0]] << ") m) triangle area [m^2]";
      if (area2 < 0.0) {
        throw InvalidParameter(name.str(), 0.5 * area2,
                               "negative: the zone is inverted or non-convex (corners must be "
                               "counter-clockwise, spec §1.2)");
      }
      if (0.5 * area2 <= 1e-10 * longest2) {
        throw InvalidParameter(name.str(), 0.5 * area2,
                               "degenerate: below 1e-10 of the squared longest edge (spec §7 #2)");
      }
    }
  }
}

std::vector<std::vector<int>> colour_zones(const Grid& g) {
  std::vector<std::uint64_t> used(g.n_nodes(), 0);
  std::vector<std::vector<int>> colours;
  for (int z = 0; z < g.n_zones(); ++z) {
    std::uint64_t mask = 0;
    for (int n : g.zones[z])
      mask |= used[n];
    int c = 0;
    while (c < 64 && ((mask >> c) & 1u))
      ++c;
    if (c == 64) {
      throw InvalidParameter("zone[" + std::to_string(z) + "] colour", c,
                             "more than 64 colours needed (a node shared by > 64 zones)");
    }
    if (c >= static_cast<int>(colours.size()))
      colours.resize(c + 1);
    colours[c].push_back(z);
    for (int n : g.zones[z])
      used[n] |= (std::uint64_t{1} << c);
  }
  return colours;
}

} // namespace stratum::continuum
