#include "stratum/continuum/elastic_hole.hpp"

#include "stratum/continuum/parameter_check.hpp"

#include <cmath>

namespace stratum::continuum {

HoleOuterBoundary parse_hole_outer_boundary(const std::string& name) {
  if (name == "exact_traction")
    return HoleOuterBoundary::exact_traction;
  if (name == "exact_displacement")
    return HoleOuterBoundary::exact_displacement;
  if (name == "rollers")
    return HoleOuterBoundary::rollers;
  throw std::invalid_argument("outer_boundary = \"" + name +
                              "\": must be one of exact_traction, exact_displacement, rollers");
}

std::string to_string(HoleOuterBoundary b) {
  switch (b) {
  case HoleOuterBoundary::exact_traction:
    return "exact_traction";
  case HoleOuterBoundary::exact_displacement:
    return "exact_displacement";
  case HoleOuterBoundary::rollers:
    return "rollers";
  }
  return "?";
}

LekhnitskiiHole elastic_hole_exact(const ElasticHoleSpec& s) {
  const TransverselyIsotropicElastic law(s.material);
  return LekhnitskiiHole(law, s.radius, s.sigma_x, s.sigma_y, 0.0);
}

ContinuumModel make_elastic_hole_model(const ElasticHoleSpec& s) {
  require_positive("radius", s.radius);
  require_positive("grid.half_width", s.half_width);
  RingGridSpec g;
  g.hole_shape = HoleShape::circle;
  g.hole_radius = s.radius;
  g.outer_shape = OuterShape::box;
  g.x_min = g.y_min = -s.half_width;
  g.x_max = g.y_max = s.half_width;
  g.n_around = s.n_around;
  g.n_radial = s.n_radial;
  g.grading = s.grading;
  if (s.n_around % 4 != 0) {
    throw InvalidParameter("grid.n_around", s.n_around,
                           "must be a multiple of 4 (wall nodes at 0, 90, 180, 270 deg)");
  }
  ContinuumModel model(make_ring_grid(g), {s.material});
  model.set_in_situ_stress(s.sigma_x, s.sigma_y, s.sigma_z, 0.0);
  const auto exact = elastic_hole_exact(s);
  const Grid& grid = model.grid();
  switch (s.outer) {
  case HoleOuterBoundary::exact_traction: {
    model.add_traction(grid.outer_edges, [&exact](double x, double y) {
      const auto f = exact.at(x, y);
      return std::array<double, 3>{f.sxx, f.syy, f.sxy};
    });
    // Pin the rigid modes at the exact displacement: both DOFs at the +x outer node, y at the -x
    // one.
    const int n0 = grid.outer_nodes[0], n2 = grid.outer_nodes[s.n_around / 2];
    const auto f0 = exact.at(grid.x[n0], grid.y[n0]);
    const auto f2 = exact.at(grid.x[n2], grid.y[n2]);
    model.prescribe_displacement(n0, 0, f0.ux);
    model.prescribe_displacement(n0, 1, f0.uy);
    model.prescribe_displacement(n2, 1, f2.uy);
    break;
  }
  case HoleOuterBoundary::exact_displacement:
    for (int n : grid.outer_nodes) {
      const auto f = exact.at(grid.x[n], grid.y[n]);
      model.prescribe_displacement(n, 0, f.ux);
      model.prescribe_displacement(n, 1, f.uy);
    }
    break;
  case HoleOuterBoundary::rollers:
    for (int n : grid.left_nodes)
      model.fix(n, true, false);
    for (int n : grid.right_nodes)
      model.fix(n, true, false);
    for (int n : grid.bottom_nodes)
      model.fix(n, false, true);
    for (int n : grid.top_nodes)
      model.fix(n, false, true);
    break;
  }
  return model;
}

ElasticHoleErrors elastic_hole_errors(const ElasticHoleSpec& s, const HoleWallResponse& wall) {
  const auto exact = elastic_hole_exact(s);
  double max_s = 0, max_u = 0, es = 0, esz = 0, eu = 0;
  for (std::size_t k = 0; k < wall.polar_angle.size(); ++k) {
    const double phi = wall.polar_angle[k];
    const double st = exact.wall_hoop_stress(phi), ur = exact.wall_radial_displacement(phi);
    max_s = std::fmax(max_s, std::fabs(st));
    max_u = std::fmax(max_u, std::fabs(ur));
    es = std::fmax(es, std::fabs(wall.hoop_stress[k] - st));
    esz = std::fmax(esz, std::fabs(wall.hoop_stress_zones[k] - st));
    eu = std::fmax(eu, std::fabs(wall.radial_displacement[k] - ur));
  }
  return {es / max_s, esz / max_s, eu / max_u};
}

} // namespace stratum::continuum
