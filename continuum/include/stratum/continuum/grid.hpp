#pragma once
// Structured quadrilateral grids for the FLAC-style finite-difference scheme (spec §1.2).
//
// A zone has four corners stored counter-clockwise: c0 (i,j), c1, c2, c3. Each zone is two overlays
// of two triangles (spec §1.2): overlay I uses the diagonal c0-c2, triangles (c0,c1,c2),
// (c0,c2,c3); overlay II the diagonal c1-c3, triangles (c0,c1,c3), (c1,c2,c3). This is geoflac's
// "1-3 / 2-4" layout with the corners renumbered counter-clockwise, so that every triangle has
// positive area.
//
// Two builders:
//  - make_block_grid: an nx x ny block of rectangular zones (patch tests, hard cases);
//  - make_ring_grid: an O-grid around an inner hole (circle = grid-only tunnel, rectangle = the DEM
//    region), to an outer box or circle, graded radially (fine at the hole, coarse outside).
// Edge lists are oriented so that the outward normal of edge (a -> b) is (dy, -dx)/L, i.e. the grid
// lies to the left of a -> b.
#include <array>
#include <string>
#include <vector>

namespace stratum::continuum {

/// Node coordinates and zone connectivity of a quadrilateral grid (SoA: x and y separate) [m].
struct Grid {
  std::vector<double> x;                 ///< node x [m]
  std::vector<double> y;                 ///< node y [m]
  std::vector<std::array<int, 4>> zones; ///< corner nodes, counter-clockwise
  int n_i = 0;                           ///< structured size along the first index (zones)
  int n_j = 0;                           ///< structured size along the second index (zones)

  // Boundary node and edge lists (empty when they do not apply to the builder).
  std::vector<int> inner_nodes;                ///< hole wall, counter-clockwise around the hole
  std::vector<std::array<int, 2>> inner_edges; ///< hole wall edges (grid on the left)
  std::vector<int> outer_nodes;                ///< outer boundary, counter-clockwise
  std::vector<std::array<int, 2>> outer_edges; ///< outer boundary edges (grid on the left)
  std::vector<int> left_nodes, right_nodes, bottom_nodes, top_nodes; ///< box sides (may overlap)

  int n_nodes() const { return static_cast<int>(x.size()); }
  int n_zones() const { return static_cast<int>(zones.size()); }
};

/// Block grid: nx x ny rectangular zones of size dx x dy, lower-left corner at (x0, y0).
struct BlockGridSpec {
  double x0 = 0.0;        ///< lower-left x [m]
  double y0 = 0.0;        ///< lower-left y [m]
  double zone_size_x = 1; ///< dx [m], > 0
  double zone_size_y = 1; ///< dy [m], > 0
  int n_x = 1;            ///< zones along x, >= 1
  int n_y = 1;            ///< zones along y, >= 1
};
Grid make_block_grid(const BlockGridSpec& spec);

/// ellipse: the image of the circle hole under the stretch diag(half_width, half_height), for
/// building the grid on a circular DEM region after the in-situ stress strained it (issue 6 ring
/// region: the interface nodes end on an ellipse).
enum class HoleShape { circle, rectangle, ellipse };
enum class OuterShape { box, circle };

/// O-grid around a hole: n_around zones around the hole, n_radial zones from the hole to the outer
/// boundary. Node (i, j) lies on the line from the hole point i to the outer point i at the
/// fraction f(j/n_radial), f(t) = (exp(beta t) - 1)/(exp(beta) - 1), beta = ln(grading), so the
/// outermost zone is about `grading` times longer than the innermost one. f does not depend on
/// n_radial, so refining a grid keeps the same mapping (clean convergence studies).
struct RingGridSpec {
  HoleShape hole_shape = HoleShape::circle;
  double center_x = 0.0;         ///< hole centre x [m]
  double center_y = 0.0;         ///< hole centre y [m]
  double hole_radius = 1.0;      ///< circle radius [m]
  double hole_half_width = 1.0;  ///< rectangle or ellipse half-width along x [m]
  double hole_half_height = 1.0; ///< rectangle or ellipse half-height along y [m]
  double hole_shear = 0.0;       ///< ellipse: off-diagonal of the symmetric stretch [m]
  OuterShape outer_shape = OuterShape::box;
  double x_min = -5, x_max = 5, y_min = -5, y_max = 5; ///< outer box [m]
  double outer_radius = 5.0; ///< outer circle radius (about the hole centre) [m]
  int n_around = 72;    ///< zones around the hole (circle, ellipse: multiple of 4; rectangle: even)
  int n_radial = 20;    ///< zones from the hole to the outer boundary
  double grading = 1.0; ///< outer/inner radial zone size ratio, >= 1
};
/// Circle: the hole nodes sit at polar angles 2 pi i / n_around from +x; ellipse: at
/// S (cos phi_i, sin phi_i) about the centre, S = [[half_width, shear], [shear, half_height]],
/// the same phi_i (S must keep the nodes counter-clockwise: det S > 0). Rectangle: n_around is
/// split over the four sides in proportion to their lengths (corners are nodes), and the outer box
/// is parametrised the same way, so every zone line runs corner to corner.
Grid make_ring_grid(const RingGridSpec& spec);

/// Throws InvalidParameter naming the zone when a triangle of either overlay has non-positive area
/// (inverted, corners clockwise) or an area below 1e-10 of its squared longest edge (degenerate).
void check_grid_geometry(const Grid& grid);

/// Zone colouring such that zones of one colour share no node: forces of one colour can be
/// accumulated into nodes in parallel without races, and the per-node summation order (colour by
/// colour) does not depend on the thread count. Greedy in zone order (deterministic).
std::vector<std::vector<int>> colour_zones(const Grid& grid);

} // namespace stratum::continuum
