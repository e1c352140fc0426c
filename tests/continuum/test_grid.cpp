// ctest-labels: unit robustness
// Grid builders (spec §1.2) and the bad-input rules of issue 5: degenerate or inverted zones, a
// hole outside the grid and a non-positive zone size give errors naming the quantity.
#include <doctest/doctest.h>

#include "stratum/continuum/continuum_model.hpp"
#include "stratum/continuum/grid.hpp"
#include "stratum/continuum/parameter_check.hpp"

#include <cmath>
#include <numbers>
#include <set>
#include <string>

using namespace stratum::continuum;

namespace {
template <class F> std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
} // namespace

TEST_CASE("block grid: counts, counter-clockwise zones, boundary lists") {
  const Grid g = make_block_grid({0.0, 0.0, 0.5, 0.25, 4, 3});
  CHECK(g.n_nodes() == 20);
  CHECK(g.n_zones() == 12);
  CHECK(g.outer_nodes.size() == 14);
  CHECK(g.left_nodes.size() == 4);
  CHECK(g.bottom_nodes.size() == 5);
  CHECK_NOTHROW(check_grid_geometry(g));
  // Outer edges: outward normal (dy, -dx) points away from the block centre.
  for (const auto& e : g.outer_edges) {
    const double mx = 0.5 * (g.x[e[0]] + g.x[e[1]]) - 1.0,
                 my = 0.5 * (g.y[e[0]] + g.y[e[1]]) - 0.375;
    const double nx = g.y[e[1]] - g.y[e[0]], ny = -(g.x[e[1]] - g.x[e[0]]);
    CHECK(mx * nx + my * ny > 0.0);
  }
}

TEST_CASE("ring grid around a circle: wall nodes on the circle, grading, normals") {
  RingGridSpec s;
  s.hole_radius = 1.0;
  s.x_min = s.y_min = -5;
  s.x_max = s.y_max = 5;
  s.n_around = 72;
  s.n_radial = 20;
  s.grading = 8.0;
  const Grid g = make_ring_grid(s);
  CHECK(g.n_zones() == 72 * 20);
  for (int n : g.inner_nodes)
    CHECK(std::hypot(g.x[n], g.y[n]) == doctest::Approx(1.0));
  // Box sides: the corners (45 deg rays) are nodes, so each side holds n_around/4 + 1 nodes.
  CHECK(g.left_nodes.size() == 19);
  // Radial zone sizes grow by ~grading from the wall to the box along the +x ray.
  const double first = g.x[72] - g.x[0], last = g.x[72 * 20] - g.x[72 * 19];
  CHECK(last / first == doctest::Approx(8.0).epsilon(0.15)); // exp map: ratio -> 8 as n grows
  // Hole edges: outward normal (out of the grid) points to the hole centre.
  for (const auto& e : g.inner_edges) {
    const double mx = 0.5 * (g.x[e[0]] + g.x[e[1]]), my = 0.5 * (g.y[e[0]] + g.y[e[1]]);
    const double nx = g.y[e[1]] - g.y[e[0]], ny = -(g.x[e[1]] - g.x[e[0]]);
    CHECK(mx * nx + my * ny < 0.0);
  }
}

TEST_CASE("ring grid around an ellipse: wall nodes are the stretched circle's") {
  // The ring DEM region of the tunnel scenario: the grid is built on the interface nodes after
  // the in-situ stress strained the circle into an ellipse (semi-axes differ by ~1e-3).
  RingGridSpec s;
  s.hole_shape = HoleShape::ellipse;
  s.center_x = 0.5;
  s.hole_half_width = 2.0;
  s.hole_half_height = 1.5;
  s.x_min = s.y_min = -10;
  s.x_max = s.y_max = 10;
  s.n_around = 48;
  s.n_radial = 8;
  s.grading = 4.0;
  const Grid g = make_ring_grid(s);
  CHECK(g.n_zones() == 48 * 8);
  for (std::size_t k = 0; k < g.inner_nodes.size(); ++k) {
    const int n = g.inner_nodes[k];
    const double phi = 2.0 * std::numbers::pi * static_cast<double>(k) / 48.0;
    CHECK(g.x[n] == doctest::Approx(0.5 + 2.0 * std::cos(phi)));
    CHECK(g.y[n] == doctest::Approx(1.5 * std::sin(phi)));
  }
  CHECK_NOTHROW(check_grid_geometry(g));
  s.hole_half_height = 12.0; // reaches past the box
  CHECK(error_of([&] { make_ring_grid(s); }).find("hole.half_height") != std::string::npos);
}

TEST_CASE("ring grid around a rectangle: the hole corners are nodes") {
  RingGridSpec s;
  s.hole_shape = HoleShape::rectangle;
  s.hole_half_width = 20;
  s.hole_half_height = 20;
  s.x_min = s.y_min = -40;
  s.x_max = s.y_max = 40;
  s.n_around = 160;
  s.n_radial = 10;
  s.grading = 3;
  const Grid g = make_ring_grid(s);
  std::set<std::pair<double, double>> corners;
  for (int n : g.inner_nodes) {
    if (std::fabs(std::fabs(g.x[n]) - 20) < 1e-9 && std::fabs(std::fabs(g.y[n]) - 20) < 1e-9) {
      corners.insert({g.x[n], g.y[n]});
    }
  }
  CHECK(corners.size() == 4);
  // 0.5 m segments on the 40 m sides (spec §6: 4 x 40 / 0.5 = 320 interface nodes for n = 320).
  CHECK(std::hypot(g.x[g.inner_nodes[1]] - g.x[g.inner_nodes[0]],
                   g.y[g.inner_nodes[1]] - g.y[g.inner_nodes[0]]) == doctest::Approx(1.0));
  CHECK(g.left_nodes.size() == 41);
}

TEST_CASE("colouring: zones of one colour share no node; every zone coloured once") {
  RingGridSpec s;
  s.n_around = 40;
  s.n_radial = 7;
  const Grid g = make_ring_grid(s);
  const auto colours = colour_zones(g);
  CHECK(colours.size() == 4); // structured quads: 2 x 2 colours
  std::size_t total = 0;
  for (const auto& c : colours) {
    std::set<int> nodes;
    for (int z : c) {
      for (int n : g.zones[z])
        CHECK(nodes.insert(n).second);
    }
    total += c.size();
  }
  CHECK(total == static_cast<std::size_t>(g.n_zones()));
}

TEST_CASE("bad input: inverted and degenerate zones are rejected naming the zone") {
  Grid g = make_block_grid({0.0, 0.0, 1.0, 1.0, 3, 3});
  Grid inverted = g;
  std::swap(inverted.zones[4][1], inverted.zones[4][3]); // clockwise corners
  const auto e1 = error_of([&] { check_grid_geometry(inverted); });
  INFO(e1);
  CHECK(e1.find("zone[4]") != std::string::npos);
  CHECK(e1.find("inverted") != std::string::npos);
  Grid folded = g;
  folded.x[5] = 2.6; // node (1,1) pushed past (2,1): non-convex zones
  const auto e2 = error_of([&] { check_grid_geometry(folded); });
  INFO(e2);
  CHECK(e2.find("negative") != std::string::npos);
  Grid degenerate = g;
  degenerate.x[5] = degenerate.x[6]; // node (1,1) onto node (2,1)
  degenerate.y[5] = degenerate.y[6];
  const auto e3 = error_of([&] { check_grid_geometry(degenerate); });
  INFO(e3);
  CHECK(e3.find("triangle area") != std::string::npos);
  CHECK((e3.find("degenerate") != std::string::npos || e3.find("negative") != std::string::npos));
  // The model runs the same check.
  const auto e4 =
      error_of([&] { ContinuumModel m(inverted, {TransverselyIsotropicConstants::table6(0.0)}); });
  CHECK(e4.find("inverted") != std::string::npos);
}

TEST_CASE("bad input: a hole outside the grid and non-positive sizes name the quantity") {
  RingGridSpec s;
  s.hole_radius = 6.0; // the box is [-5, 5]^2
  auto e = error_of([&] { make_ring_grid(s); });
  INFO(e);
  CHECK(e.find("hole.radius = 6: the hole must lie inside the grid") != std::string::npos);
  s.hole_radius = 1.0;
  s.center_x = 4.5;
  e = error_of([&] { make_ring_grid(s); });
  CHECK(e.find("hole must lie inside the grid: it reaches x = 5.5 m") != std::string::npos);
  s.center_x = 0.0;
  s.hole_radius = -1.0;
  e = error_of([&] { make_ring_grid(s); });
  CHECK(e.find("hole.radius = -1: must be > 0") != std::string::npos);
  RingGridSpec r;
  r.hole_shape = HoleShape::rectangle;
  r.hole_half_width = 3;
  r.hole_half_height = 7;
  e = error_of([&] { make_ring_grid(r); });
  CHECK(e.find("hole.half_height = 7") != std::string::npos);
  e = error_of([&] { make_block_grid({0.0, 0.0, 0.0, 1.0, 3, 3}); });
  CHECK(e.find("grid.zone_size_x = 0: must be > 0") != std::string::npos);
  e = error_of([&] { make_block_grid({0.0, 0.0, 1.0, -0.5, 3, 3}); });
  CHECK(e.find("grid.zone_size_y = -0.5: must be > 0") != std::string::npos);
  e = error_of([&] { make_block_grid({0.0, 0.0, 1.0, 1.0, 0, 3}); });
  CHECK(e.find("grid.n_x = 0: must be >= 1") != std::string::npos);
  RingGridSpec z;
  z.n_radial = 0;
  e = error_of([&] { make_ring_grid(z); });
  CHECK(e.find("grid.n_radial = 0") != std::string::npos);
  z.n_radial = 4;
  z.grading = -2;
  e = error_of([&] { make_ring_grid(z); });
  CHECK(e.find("grid.grading = -2: must be > 0") != std::string::npos);
}

TEST_CASE("bad input: materials and zone-material indices") {
  const Grid g = make_block_grid({0.0, 0.0, 1.0, 1.0, 2, 2});
  auto bad = TransverselyIsotropicConstants::table6(0.0);
  bad.poisson_normal = 0.6;
  auto e = error_of([&] { ContinuumModel m(g, {bad}); });
  CHECK(e.find("material[0].poisson_normal (nu90) = 0.6") != std::string::npos);
  e = error_of([&] {
    ContinuumModel m(g, {TransverselyIsotropicConstants::table6(0.0)}, {0, 0, 3, 0});
  });
  CHECK(e.find("zone_material[2] = 3: no such material") != std::string::npos);
  ContinuumModel m(g, {TransverselyIsotropicConstants::table6(0.0)});
  e = error_of([&] { m.set_local_damping(1.5); });
  CHECK(e.find("local_damping = 1.5") != std::string::npos);
  e = error_of([&] { m.set_timestep_safety(0.0); });
  CHECK(e.find("timestep_safety = 0") != std::string::npos);
}
