#pragma once
// The rock library: one named rock of cases/rocks.toml (the paper's basic specimen of Table 2 /
// Table 3 case 0 and the five calibrated rocks of Table 5, with their lab targets) read into the
// DEM parameter structs, with per-case overrides (issue 4 "Driver and case files").
//
// A case file names its rock and may override any of the rock's keys under [rock]:
//     [rock]
//     name = "basic"                  # a top-level table of the library
//     library = "../rocks.toml"       # optional; default: cases/rocks.toml of the source tree
//     [rock.smooth_joint]
//     cohesion = "20 MPa"             # replaces basic.smooth_joint.cohesion
// Every key is validated (unit, range) where it is written, so an error names the case file or the
// library file, the line, the key path, the value and the reason. Values the paper leaves open come
// from the library (which writes them out, spec dem.md §9); keys absent from both take the spec §9
// defaults of the DEM structs.
#include "case_file.hpp"
#include "genesis_keys.hpp"

#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/genesis.hpp"

#include <optional>
#include <string>
#include <vector>

namespace stratum::driver {

/// Laboratory targets and the paper's own numerical results for a rock ([P] Tables 1, 4; §5).
struct RockLabTargets {
  std::optional<double> e0, e90;             ///< lab Young's moduli E0, E90 [Pa] (Table 4)
  std::optional<double> paper_e0, paper_e90; ///< the paper's PFC2D moduli [Pa] (Table 4)
  std::string trend;                         ///< NFS trend I..V the paper reports ("" = none)
  std::vector<double> table1_angles;         ///< β of the Table 1 Brazilian tests [rad]
  std::vector<double> table1_strengths;      ///< Table 1 failure strengths [Pa]
};

/// One rock: everything build_rock_specimen needs besides the packing and the joint orientation.
struct RockDefinition {
  std::string name;                        ///< library key ("basic", "phyllite", ...)
  std::string description;                 ///< one line from the library
  std::string library;                     ///< the library file it came from
  double density = 2800.0;                 ///< grain density ρ [kg/m³]
  dem::LinearModel particle_contact;       ///< contacts that form later ([P] Table 2 "particle")
  dem::FlatJointParameters flat_joint;     ///< FJ model (spec §3)
  dem::FlatJointInstallation installation; ///< g_ratio, φ_s, strength means and sd (spec §3.2)
  dem::SmoothJointParameters smooth_joint; ///< SJ model (spec §4)
  double joint_spacing = 5e-3;             ///< distance between weak planes s [m] ([P] Table 2)
  RockLabTargets lab;
};

/// Names of the rocks (top-level tables) of a library file, in file order.
std::vector<std::string> rock_names(const std::string& library_file);

/// The default library: cases/rocks.toml of the source tree.
std::string default_rock_library();

/// Reads `rock.name` (required), `rock.library` and the rock's keys (library values overridden by
/// the case's rock.* keys). Throws CaseError for a missing or unknown rock, an unknown key in the
/// library's rock tables, a bad unit or an out-of-range value. Keys under [rock] that are not rock
/// parameters are left unread, so c.finish() reports them as unknown.
RockDefinition read_rock(Case& c);

/// Reads the [specimen] packing keys the Brazilian disc and the uniaxial specimen share
/// (min_radius, radius_ratio, porosity, porosity_tolerance, locked_in_stress; spec dem.md §6) into
/// g, with the particle density [kg/m^3] and the genesis contact modulus E* [Pa] (the rock's, or a
/// calibration's fixed genesis modulus). The shape and its sizes are the caller's. Returns where
/// the case sets the genesis targets, for the genesis's errors (genesis_keys.hpp).
GenesisKeys read_specimen_packing(Case& c, dem::GenesisParameters& g, double density,
                                  double effective_modulus);

/// The most particles a specimen of this 2D code may hold (~1 kB each with its contacts: 10 GB,
/// days of run time). Far above the finest case of the paper (R_min = 0.02 mm in a 50 mm disc:
/// ~7e5) and far below what a size or radius in the wrong unit gives ("diameter = 50" is 50 m:
/// ~5e10).
inline constexpr double max_specimen_particles = 1e7;

/// Rejects a specimen whose `size` [m] (a disc's diameter, the smaller side of a rectangle, the
/// tunnel's DEM region) is below 10 R_max: it would hold only a few grains (and the genesis
/// vessel needs 6 R_max). Fails `key`; `what` names the size in the message.
void check_grains_fit(Case& c, const std::string& key, double size, const dem::GenesisParameters& g,
                      const std::string& what);

/// check_grains_fit for a rectangular specimen (g.width x g.height): the smaller side decides, and
/// the error names its key (`width_key` or `height_key`).
void check_rectangle_fits(Case& c, const std::string& width_key, const std::string& height_key,
                          const dem::GenesisParameters& g);

/// Rejects a packing that would hold more than max_specimen_particles (estimated as genesis sizes
/// it: solid area / mean particle area), naming `size_key` with the estimate; genesis would
/// otherwise exhaust memory after the output directory exists. Call after the keys are read.
void check_particle_count(Case& c, const dem::GenesisParameters& g, const std::string& size_key);

/// Rejects a list of angles of which two would share a per-specimen output directory (beta_XX:
/// the angle rounded to whole degrees), and a list of seeds with a repeated seed: both would run
/// the same specimen twice into one directory.
void check_distinct_specimens(Case& c, const std::vector<double>& angles,
                              const std::vector<std::int64_t>& seeds, const std::string& angles_key,
                              const std::string& seeds_key);

} // namespace stratum::driver
