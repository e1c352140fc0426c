#pragma once
// Hole-wall response of a ring grid with a circular hole (make_ring_grid, HoleShape::circle):
// hoop stress and radial displacement at every wall node (polar angle 2 pi i / n_around from +x).
//
// Two hoop-stress recoveries are reported:
//  - hoop_stress (primary): from the wall's own hoop strain. The wall is traction free
//    (s_rr = s_rt = 0), so the polar plane-strain compliance B of the wall material gives
//    s_tt = s0_tt + (de_tt + B_tr s0_rr + B_t6 s0_rt) / B_tt, with de_tt the excavation hoop strain
//    of the wall chord (mean of the two edges at a node) and s0 the in-situ stress. Nodal
//    displacements converge as h^2, so this recovery does too.
//  - hoop_stress_zones: the zone stresses of the first two zone rings averaged at the node's angle
//    and extrapolated linearly in r to the wall (the FLAC-style gridpoint stress).
#include "stratum/continuum/continuum_model.hpp"

#include <vector>

namespace stratum::continuum {

struct HoleWallResponse {
  std::vector<double> polar_angle;         ///< [rad], from +x
  std::vector<double> hoop_stress;         ///< wall-strain recovery [Pa], tension positive
  std::vector<double> hoop_stress_zones;   ///< zone extrapolation [Pa]
  std::vector<double> radial_displacement; ///< excavation-induced u_r [m], outward positive
};

/// Throws InvalidParameter when the model's grid is not a circular-hole ring grid centred at
/// (center_x, center_y) (wall nodes must lie on one circle).
HoleWallResponse circular_hole_wall_response(const ContinuumModel& model, double center_x,
                                             double center_y);

} // namespace stratum::continuum
