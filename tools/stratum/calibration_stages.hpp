#pragma once
// `stratum calibrate TARGETS.toml` (issue 8): from lab targets to micro-parameters, following the
// paper's sequence ([P] §5, Fig. 12; spec dem.md §8 "calibration order"):
//   1. FJ and particle modulus (E_c = Ē_c, scaled together)      → E0  (uniaxial, β = 0)
//   2. SJ stiffness (k̄_n = k̄_s, scaled together)                 → E90 (uniaxial, β = 90°)
//   3. FJ strengths (σ̄_c = τ̄_c, means and sd scaled together)    → σ_t at β = 90° (Brazilian)
//   4. SJ strengths (σ_c, c_b)                                     → NFS curve (least squares)
// Stages 1–3 are bracketed 1D searches, stage 4 a 2D least-squares search (calibration_search.hpp).
// The stages are coupled (E90 depends on the matrix stiffness of stage 1; E50 is a secant at half
// the peak, so the moduli move a little with the strengths; σ_t(90°) moves a little with the SJ
// strengths), so after the four stages every target is checked again at the final parameters and,
// when one has drifted out of its tolerance, the sequence runs again (up to search.max_passes);
// a stage whose target still holds costs no run.
//
// Specimens: genesis once per seed and shape (the UCS box and the disc), at a fixed genesis
// modulus, and reused by every run of the calibration: each run only installs the bonds of its
// parameters on a copy of the packing and loads it (build_rock_specimen + run_platen_test, as the
// ucs and brazilian scenarios do, with the same strength/slit seeds and loading defaults, so a run
// gives the same numbers as `stratum run` of those scenarios with the same settings). The specimens
// of a run (angles × seeds, and the two finite-difference runs of stage 4 together) are tested in
// parallel, one single-threaded DEM per OpenMP thread; results do not depend on the thread count.
// Evaluations are memoised by parameter set, so a value already measured is never re-run.
#include "calibration_search.hpp"
#include "case_file.hpp"
#include "packing_cache.hpp"
#include "platen_test.hpp"
#include "rock_library.hpp"

#include "stratum/dem/genesis.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace stratum::driver {

/// The lab targets (case table [targets]).
struct CalibrationTargets {
  std::optional<double> e0, e90;     ///< Young's moduli [Pa] ([P] Table 4)
  std::optional<double> sigma_t_90;  ///< Brazilian failure strength at β = 90° [Pa]
  std::vector<double> nfs_angles;    ///< β of the NFS targets [rad] ([P] Table 1)
  std::vector<double> nfs;           ///< target NFS per angle, max 1 ([P] Eq. 2)
  std::vector<double> nfs_strengths; ///< the strengths the NFS came from [Pa] (empty: given as NFS)
};

struct CalibrationTolerances {
  double modulus = 0.02;  ///< relative, on E0 and E90 (issue 8 default)
  double strength = 0.02; ///< relative, on σ_t(90°)
  double nfs_rms = 0.05;  ///< RMS of NFS_sim − NFS_target over the target angles
};

struct CalibrationSearchSettings {
  int max_runs = 8;           ///< runs per 1D stage and pass
  int max_runs_nfs = 10;      ///< runs of the 2D NFS stage per pass (≥ 3)
  int max_passes = 2;         ///< passes of the 4-stage sequence
  double bound_factor = 20.0; ///< each parameter stays within [x0/f, x0·f] of the starting rock
  /// A stage searches to this fraction of its target's tolerance, leaving the rest for the drift
  /// that later stages cause (E50 moves with the strengths), which saves whole passes.
  double stage_tolerance_factor = 0.5;
};

/// One specimen family: its packing parameters, seeds and loading.
struct SpecimenSetup {
  dem::GenesisParameters genesis;
  GenesisKeys genesis_keys; ///< where the case sets the genesis targets (error messages)
  std::vector<std::int64_t> seeds;
  PlatenLoading loading;
  bool platen_modulus_follows_rock =
      true; ///< platen E* = the trial particle E_c (scenario default)
};

struct CalibrationInputs {
  std::string targets_file;
  RockDefinition start;        ///< the starting rock (a rocks.toml entry with the file's overrides)
  std::string calibrated_name; ///< name of the calibrated rock's table in calibrated_rock.toml
  CalibrationTargets targets;
  CalibrationTolerances tolerance;
  CalibrationSearchSettings search;
  SpecimenSetup uniaxial, disc;
  double joint_offset = 0.0;
  int max_release_steps = 3000;
  double disc_stress_radius = 0.0;
};

/// Reads and validates the targets file (then Case::finish()). Contradictory or out-of-reach
/// targets (E90 > E0, NFS > 1 or no NFS equal to 1, σ_t(90°) differing from the 90° strength of the
/// NFS strengths) and a zero budget are CaseErrors naming the key, the value and what is reachable.
/// Writes nothing.
CalibrationInputs read_calibration_inputs(Case& c);

/// The micro-parameters the calibration moves (everything else stays at the starting rock's).
struct CalibrationParameters {
  double fj_modulus = 0.0;   ///< Ē_c [Pa]; E_c (particle) keeps its ratio to Ē_c (1 in [P])
  double sj_stiffness = 0.0; ///< k̄_n [Pa/m]; k̄_s keeps its ratio to k̄_n (1 in [P])
  double fj_strength = 0.0; ///< σ̄_c mean [Pa]; τ̄_c and both sd keep their ratios (sd ∝ mean)
  double sj_tensile = 0.0;  ///< SJ σ_c [Pa]
  double sj_cohesion = 0.0; ///< SJ c_b [Pa]
  bool operator<(const CalibrationParameters& o) const;
};

/// The parameters of a rock, and a rock with parameters applied.
CalibrationParameters parameters_of(const RockDefinition& rock);
RockDefinition apply_parameters(const RockDefinition& start, const CalibrationParameters& p);

/// One calibration run: one evaluation at one parameter set (a set of specimen tests).
struct CalibrationRun {
  int index = 0;
  int pass = 0;
  std::string stage; ///< "E0", "E90", "sigma_t_90", "nfs", "check", "evaluate"
  CalibrationParameters parameters;
  std::optional<double> e0, e90, sigma_t_90, nfs_rms;
  std::vector<double> nfs; ///< at the target angles (stage nfs / check)
  int n_specimens = 0;     ///< specimen tests this run made (0: every value was memoised)
  double wall_s = 0.0;
};

/// One target's outcome (summary.json `targets`).
struct TargetOutcome {
  std::string name; ///< "E0", "E90", "sigma_t_90", "nfs_rms"
  double target = 0.0, achieved = 0.0, rel_error = 0.0, tolerance = 0.0;
  bool met = false;
  std::string unit;    ///< SI unit of target/achieved ("Pa", "1")
  std::string message; ///< empty when met; else which target cannot be met and the closest value
};

/// One stage of one pass (summary.json `stages`): its search and where it ended.
struct CalibrationStageRecord {
  std::string stage;
  int pass = 0;
  std::string status;    ///< "met", "budget", "unreachable", "stalled"
  int n_runs = 0;        ///< runs of its search (the memoised starting point excluded)
  std::string parameter; ///< the case key(s) it moved
  std::vector<std::vector<double>> points; ///< per point: parameter value(s) [SI], then the value
                                           ///< reached (1D: [x, f]; nfs: [σ_c, c_b, RMS])
  std::string message;                     ///< why it stopped short ("" when met)
};

/// SIGINT/SIGTERM during a calibration: no outputs are written.
class CalibrationInterrupted : public std::runtime_error {
public:
  CalibrationInterrupted() : std::runtime_error("calibration interrupted") {}
};

struct CalibrationResult {
  CalibrationParameters parameters; ///< the calibrated ones
  RockDefinition rock;              ///< the calibrated rock
  std::vector<TargetOutcome> targets;
  std::vector<CalibrationRun> runs; ///< runs that made specimen tests (memo hits are not runs)
  std::vector<CalibrationStageRecord> stages;
  std::vector<double> final_nfs, final_sigma_t; ///< at the target angles
  int n_specimen_tests = 0, n_passes = 0;
  double wall_s = 0.0, genesis_wall_s = 0.0;
  bool all_met = false;
  std::string load_average_start, load_average_end; ///< /proc/loadavg
};

/// Runs the calibration (or, with evaluate_only, one evaluation of the starting rock for every
/// target, which gives the targets the rock itself reaches), taking packings from `packing_cache`
/// when it holds them (packing_cache.hpp). Throws on a failed specimen test.
CalibrationResult run_calibration(const CalibrationInputs& in, bool evaluate_only, bool quiet,
                                  const PackingCache& packing_cache);

/// Writes DIR/summary.json, DIR/calibrated_rock.toml, DIR/runs.csv and DIR/report.md (atomically).
void write_calibration_outputs(const std::filesystem::path& dir, const CalibrationInputs& in,
                               const CalibrationResult& r);

/// The calibrated rock as a rocks.toml table named `name` (every key with its unit).
std::string rock_toml_entry(const RockDefinition& rock, const std::string& name,
                            const std::string& comment, const CalibrationTargets* targets);

} // namespace stratum::driver
