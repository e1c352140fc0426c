#pragma once
// Specimen genesis by radius expansion (spec dem.md §6.1, Potyondy & Cundall 2004 style; paper [P]
// §3.3), in a circular vessel (Brazilian discs) or a rectangular box (UCS specimens, tunnel
// region).
//
// Procedure (pack_specimen), frictionless throughout (grains and walls, spec §6.1(4)):
//  1. radii uniform in [R_min, R_max]; the particle count N and one common radius factor make
//     Σ π R_i² = (1 − n_target)·A_vessel exactly (spec §6.1(2));
//  2. random non-overlapping placement at R_i/m0 (random sequential addition, cell grid);
//  3. expansion to R_i in n_expansion_stages geometric stages, each spread over steps_per_stage
//     steps and followed by relaxation to expansion_ratio_tolerance. The packing is then
//     over-compressed (a frictionless random packing jams near porosity 0.165–0.17);
//  4. σ0 by uniform radius scaling R ← R(1 + a), a = 0.8 (σ0 − σ̄)/S, with the affine
//     S_σ = (1/2A) Σ_c K_n |l_c|² or, when smaller, the secant stiffness of the last step (spec
//     §6.1(5)), relaxing to equilibrium_ratio_tolerance before each measurement;
//  5. floater reduction (spec §6.1(6)), geometric: each particle with < 3 contacts grows until its
//     third-nearest neighbour (or wall) touches it, then σ0 is re-installed;
//  6. a final σ0 check at final_ratio_tolerance; the specimen is handed over at rest (v = 0).
// Every relaxation is density-scaled (spec §1.5, PFC "scaled" mode: one large dt, each body's
// inertial mass at its own stability limit) with local damping and FIRE velocity control (Bitzek
// et al. 2006), checked every check_interval steps. Contacts count as touching when gap < 0.
// Bond installation, wall removal and the release are in bond_installation.hpp
// (build_rock_specimen). Same parameters and seed → bitwise identical packing (the core is
// deterministic for any thread count, and the random streams are seeded mt19937_64).
//
// The target porosity fixes N; the final porosity is the frictionless packing's jammed porosity at
// σ0 (≈ 0.16 for this 2D radius ratio). A target that the packing cannot reach (|n − n_target| >
// the porosity tolerance) is an error naming genesis.porosity, its value and what was reached.
#include "stratum/dem/models/linear.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace stratum::dem {

enum class VesselShape { circle, rectangle };

struct GenesisParameters {
  VesselShape shape = VesselShape::circle;
  double diameter = 50e-3;            ///< circle vessel diameter D [m] (spec §0.4: 50 mm)
  double width = 50e-3;               ///< rectangle width W [m] (spec §8)
  double height = 100e-3;             ///< rectangle height H [m] (spec §8)
  double center_x = 0.0;              ///< vessel centre [m]
  double center_y = 0.0;              ///< vessel centre [m]
  double min_radius = 0.2e-3;         ///< R_min [m] ([P] Table 2, spec §0.4)
  double radius_ratio = 1.66;         ///< R_max/R_min [-] ([P] Table 2)
  double porosity = 0.16;             ///< target porosity n [-] (spec §6.1: typical 2D BPM)
  double porosity_tolerance = 0.01;   ///< allowed |n − n_target| at the end [-] (issue test 4)
  double locked_in_stress = 0.1e6;    ///< σ0 [Pa] (spec §9, PC2004)
  double stress_tolerance = 0.1;      ///< relative tolerance on σ0 [-] (spec §6.1(5))
  double density = 2800.0;            ///< grain density ρ [kg/m³] ([P] Table 2)
  double effective_modulus = 30e9;    ///< grain and wall E* during packing [Pa] ([P] Table 2 E_c)
  double stiffness_ratio = 2.5;       ///< κ* during packing [-] ([P] Table 2)
  double local_damping = 0.7;         ///< local damping α during packing [-] (spec §1.3)
  double initial_radius_factor = 1.6; ///< m0: particles are placed at R_i/m0 (spec §6.1(3))
  int n_expansion_stages = 5; ///< geometric growth stages R/m0 → R (spec §6.1(4): 5–10)
  int steps_per_stage = 200;  ///< steps over which one stage's growth is spread
  /// Unbalanced-force ratio each expansion stage relaxes to [-] (spec §6.1(4) asks 1e-4 between
  /// increments; the last stage is over-compressed and re-equilibrated by the σ0 installation).
  double expansion_ratio_tolerance = 1e-3;
  double equilibrium_ratio_tolerance = 1e-3; ///< ratio before each σ0 measurement [-]
  double final_ratio_tolerance = 1e-3;       ///< ratio of the final σ0 check (spec §6.1(4)) [-]
  int check_interval = 50;          ///< steps between convergence checks (and timestep updates)
  int max_relax_steps = 2000;       ///< cap on one relaxation (to one ratio tolerance)
  double max_growth_step = 1e-2;    ///< largest relative radius change of one σ0 iteration [-]
  int max_stress_iterations = 40;   ///< cap on σ0 radius-scaling iterations (per installation)
  double floater_fraction = 0.01;   ///< target fraction of particles with < 3 contacts [-]
  int max_floater_iterations = 1;   ///< cap on floater growth rounds (spec §6.1(6))
  double max_floater_growth = 0.05; ///< largest relative radius growth of a floater per round [-]
  std::uint64_t seed = 1;           ///< packing seed
  int n_threads = 1;                ///< OpenMP threads (results do not depend on it)
  /// With n_threads > 1: the steps are timed and run on one thread while that is faster
  /// (ThreadGovernor, thread_governor.hpp: a busy second core made two threads 6x slower).
  bool adaptive_threads = true;
  bool verbose = false; ///< progress lines on stderr

  /// Throws InvalidParameter naming the field for a bad value (non-positive size, R_max/R_min < 1,
  /// porosity outside (0.0931, 1): below the hexagonal limit no disc packing exists, ...).
  void validate() const;
  double max_radius() const { return min_radius * radius_ratio; }
  double vessel_area() const;
};

/// What genesis reports (issue 3 "Report"), filled in stages by pack_specimen and
/// build_rock_specimen.
struct GenesisReport {
  std::size_t n_particles = 0;
  double porosity = 0.0;          ///< 1 − Σ π R²/A_vessel
  double mean_coordination = 0.0; ///< 2 N_touching(ball-ball)/N_particles
  double fabric_ratio = 0.0;      ///< λ_min/λ_max of Σ n⊗n over touching ball-ball contacts
  double mean_stress = 0.0;       ///< locked-in mean stress σ̄ reached in the vessel [Pa]
  double floater_fraction = 0.0;  ///< particles with < 3 contacts (ball-ball + wall)
  std::size_t n_steps = 0;        ///< DEM steps used
  int n_stress_iterations = 0;
  // Filled by the bond installation (bond_installation.hpp):
  std::size_t n_flat_joints = 0, n_bonded = 0, n_gapped = 0, n_slit = 0;
  std::size_t n_smooth_joints = 0, n_smooth_joints_gapped = 0;
  double mean_stress_after_release = 0.0; ///< σ̄ after wall removal and relaxation [Pa]
  double wall_seconds = 0.0;              ///< wall-clock time of the genesis [s]
  double cpu_seconds = 0.0;               ///< CPU time of the genesis, all threads [s]
  std::string summary() const;
};

/// A packed specimen: particles in the vessel with the locked-in stress (walls still there).
struct Packing {
  GenesisParameters parameters;
  std::vector<double> x, y, radius; ///< centres and radii, in stable-id order [m]
  GenesisReport report;
};

/// Thrown when genesis cannot reach a target (porosity, locked-in stress). parameter() names the
/// GenesisParameters member of the target ("porosity", "locked_in_stress"; empty for a failure that
/// no single target explains), so that a driver can name its own case key for it.
class GenesisError : public std::runtime_error {
public:
  explicit GenesisError(const std::string& what) : std::runtime_error(what) {}
  /// what(): "genesis.<parameter> [<unit>] = <value>: <reason>".
  GenesisError(std::string parameter, const std::string& unit, double value, std::string reason);
  const std::string& parameter() const { return parameter_; }
  const std::string& unit() const { return unit_; } ///< SI unit of value(), "-" if none
  double value() const { return value_; }
  const std::string& reason() const { return reason_; }

private:
  std::string parameter_, unit_, reason_;
  double value_ = 0.0;
};

/// Runs steps 1–5 of spec §6.1. Throws InvalidParameter for bad parameters and GenesisError for an
/// unreachable porosity or locked-in stress.
Packing pack_specimen(const GenesisParameters& parameters);

/// Fabric ratio λ_min/λ_max of Σ n⊗n for the given unit normals (1 = isotropic).
double fabric_eigenvalue_ratio(const std::vector<double>& nx, const std::vector<double>& ny);

} // namespace stratum::dem
