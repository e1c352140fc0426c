#pragma once
// Mean stress of the DEM region from the coupling interface (spec continuum_coupling.md §5.3).
#include "stratum/coupling/coupled_system.hpp"

#include <array>

namespace stratum::coupling {

/// Mean compressive stress {xx, yy, xy} of the DEM region from the interface contacts the coupler
/// transferred at the last cycle (Love's formula over the boundary, sigma_ij A = sum_c F_c,i x_c,j
/// with F_c the force on the segment, A the polygon's area now) [Pa]. At the coupled equilibrium
/// before the excavation it must be the in-situ stress (spec §5.3 "check that the mean interface
/// traction is within 1 % of sigma0"). The walls' own force sums are the DEM's and are not
/// refreshed by the coupled cycle, hence the contact records.
std::array<double, 3> interface_mean_stress(CoupledSystem& system);

} // namespace stratum::coupling
