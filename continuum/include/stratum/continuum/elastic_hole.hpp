#pragma once
// The grid-only "elastic_hole" problem (issue 5): a circular hole of radius a in a square grid,
// in-situ stress (sigma_x, sigma_y, sigma_z) installed in every zone, TI material at angle theta.
// The hole wall is free, so the in-situ zone forces there are the excavation load. Outer boundary
// options (spec §1.10, §3.2 test design):
//  - exact_traction: the infinite-plate traction sigma_exact n (Lekhnitskii, Kirsch in the
//  isotropic
//    limit) with 2-point Gauss, plus three DOFs pinned to the exact displacement against rigid
//    modes;
//  - exact_displacement: the exact excavation displacement prescribed on every outer node;
//  - rollers: normal displacement fixed on the box sides (spec §1.10 default (a), finite domain).
// With an exact option the discrete solution converges to the closed form under refinement.
#include "stratum/continuum/closed_form.hpp"
#include "stratum/continuum/continuum_model.hpp"
#include "stratum/continuum/hole_wall.hpp"

#include <string>
#include <vector>

namespace stratum::continuum {

enum class HoleOuterBoundary { exact_traction, exact_displacement, rollers };

/// "exact_traction" / "exact_displacement" / "rollers"; throws InvalidParameter otherwise.
HoleOuterBoundary parse_hole_outer_boundary(const std::string& name);
std::string to_string(HoleOuterBoundary b);

struct ElasticHoleSpec {
  double radius = 1.0;     ///< hole radius a [m]
  double half_width = 5.0; ///< the grid is the square [-w, w]^2 about the hole centre [m]
  double sigma_x = -15e6;  ///< in-situ stress [Pa], tension positive
  double sigma_y = -30e6;  ///< [Pa]
  double sigma_z = -20e6;  ///< [Pa] (does not affect the in-plane result)
  TransverselyIsotropicConstants material = TransverselyIsotropicConstants::table6(0.0);
  int n_around = 144;   ///< zones around the hole (multiple of 8 keeps the x <-> y mirror)
  int n_radial = 48;    ///< zones from the wall to the box
  double grading = 8.0; ///< outer/inner radial zone size ratio
  HoleOuterBoundary outer = HoleOuterBoundary::exact_traction;
};

/// Validates spec and builds the model (grid, material, in-situ stress, boundary conditions).
ContinuumModel make_elastic_hole_model(const ElasticHoleSpec& spec);

/// The closed form the spec's problem converges to (infinite plate).
LekhnitskiiHole elastic_hole_exact(const ElasticHoleSpec& spec);

/// Wall errors against the closed form at every wall node: maximum absolute error divided by the
/// maximum absolute exact value over the wall (hoop stress and radial displacement).
struct ElasticHoleErrors {
  double hoop = 0.0;       ///< wall-strain recovery (HoleWallResponse::hoop_stress)
  double hoop_zones = 0.0; ///< zone extrapolation (HoleWallResponse::hoop_stress_zones)
  double radial_displacement = 0.0;
};
ElasticHoleErrors elastic_hole_errors(const ElasticHoleSpec& spec, const HoleWallResponse& wall);

} // namespace stratum::continuum
