#pragma once
// A dense, relaxed packing of disks in a square box of four frictionless segment walls (spec
// dem.md §6.1, simplified): disks start on a jittered square grid at reduced radii, grow to their
// drawn radii (solid fraction `area_fraction`, below 2D jamming), then a uniform radius scaling
// installs the mean stress `pressure` with frictionless grains (§6.1 step 4: mu = 0 gives the
// densest, most isotropic state) and the whole packing is scaled back to the drawn radii; the
// grain friction is restored, the packing relaxes under local damping and is brought to rest. Used
// by the DEM benchmark (`stratum bench dem`) and the core tests; specimen genesis for rock cases is
// a separate procedure.
#include "stratum/dem/simulation.hpp"

#include <cstddef>
#include <cstdint>

namespace stratum::dem {

struct BoxPackingOptions {
  std::size_t n_particles = 1000;
  double radius_min = 0.2e-3;   ///< [m]
  double radius_max = 0.332e-3; ///< [m]
  double density = 2800.0;      ///< [kg/m^3]
  double area_fraction = 0.82;  ///< solid fraction after expansion, before stress installation
  double pressure = 7e6;        ///< mean stress installed by radius scaling (§6.1 step 5) [Pa]
  std::uint64_t seed = 1;
  std::size_t expansion_steps = 1000;
  std::size_t max_contraction_steps = 20000; ///< stop the stress installation after this many
  std::size_t relaxation_steps = 10000;      ///< at most this many relaxation steps
  double relaxation_ratio = 1e-4;            ///< stop relaxing below this unbalanced-force ratio
  double wall_modulus = 30e9;                ///< E* of the (frictionless) box walls [Pa]
};

struct BoxPacking {
  double side = 0.0;          ///< box side [m]
  double area_fraction = 0.0; ///< achieved solid fraction (box at the end) [-]
  std::size_t contraction_steps = 0;
  std::size_t n_touching = 0; ///< touching ball-ball contacts at the end
  double mean_pressure = 0.0; ///< (sigma_xx + sigma_yy)/2 over the box [Pa]
  double unbalanced_force_ratio = 0.0;
};

/// Fills an empty simulation (particles + 4 walls) and runs expansion and relaxation with the
/// simulation's settings (its local damping must be > 0 for the relaxation to converge). The
/// particles end at rest (v = 0, omega = 0) with their contact forces and history in place.
/// Throws InvalidParameter for invalid options and std::invalid_argument if sim is not empty.
BoxPacking make_box_packing(LinearSimulation& sim, const BoxPackingOptions& options);

} // namespace stratum::dem
