#pragma once
// kind = "brazilian" (issue 4; spec dem.md §7; paper [P] §2, §4): discs of one rock at weak-plane
// angles β, several seeds. Shared with the sweep and convergence-study scenarios, which run
// Brazilian cases derived from a base case.
#include "case_file.hpp"
#include "platen_result_json.hpp"
#include "platen_test.hpp"
#include "rock_library.hpp"
#include "scenario.hpp"
#include "specimen_scheduler.hpp"

#include "stratum/dem/genesis.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace stratum::driver {

/// Everything a Brazilian run reads from its case file (all validated by read_brazilian_inputs).
struct BrazilianInputs {
  RockDefinition rock;
  dem::GenesisParameters genesis; ///< [specimen]: disc diameter, R_min, radius ratio, porosity, σ0
  GenesisKeys genesis_keys;       ///< where the case sets the genesis targets (error messages)
  bool weak_planes = true;        ///< false: an unjointed isotropic disc (spec §10.7)
  double joint_offset = 0.0;      ///< offset of the plane family from the centre [m] (spec §9)
  std::vector<double> angles;     ///< β [rad], in [0, π/2]
  std::vector<std::int64_t> seeds;
  PlatenLoading loading;
  double stress_radius = 0.0; ///< centre measurement circle radius [m] (spec §7.4)
  int max_release_steps = 3000;
  bool vtk = true;
  /// DEM threads of a specimen when specimens do not fill the threads (0: all of the rank's)
  int dem_threads = 1;
  /// Discs in flight per thread of the rank (SpecimenSchedule::specimens_per_thread)
  int specimens_per_thread = 2;
  double checkpoint_interval = 1800.0; ///< output.checkpoint_interval: wall seconds (0 = on signal)
  /// Checkpoints and restart (checkpoint_state.hpp): set by the scenario's run() from the options;
  /// disabled for runs built in code (sweeps, tests), which then just stop on a signal.
  RunCheckpoint checkpoint;
};

/// One disc (one seed, one angle); its speed and quasi-static measures are the base.
struct DiscResult : PlatenRunMeasures {
  double beta = 0.0;
  std::int64_t seed = 0;
  double peak_force = 0.0, sigma_t = 0.0;
  std::size_t n_particles = 0;
  std::size_t counts[dem::n_crack_modes] = {}; ///< per element, per mode
  double fj_fraction = 0.0;
  std::string pattern;
  double f_path_sj = 0.0;
  std::int64_t steps = 0;
  double wall_s = 0.0, genesis_wall_s = 0.0;
  std::string stop_reason;
  double centre_sxx_over_sigma_t = 0.0; ///< −σ_xx/(2F/πD) at 0.5 F_peak (tension is −)
  double centre_syy_over_sxx = 0.0;     ///< σ_yy/σ_xx at 0.5 F_peak (Hondros: −3)
  std::size_t n_crack_events = 0;       ///< crack events of the crack log (for the log line)
};

/// Per-angle statistics over seeds and the curve analysis.
struct BrazilianResults {
  std::vector<DiscResult> discs; ///< angle-major, then seed, in input order
  std::vector<double> sigma_t_mean, sigma_t_sd, nfs, fj_fraction;
  std::vector<std::string> pattern;
  std::string trend;
  std::int64_t steps = 0;
  double wall_s = 0.0;
  double nfs_rms_vs_table1 = -1.0; ///< RMS NFS difference to Table 1 (< 0: no Table 1 data)
};

/// Reads and validates every key (then Case::finish()). Throws CaseError; writes nothing.
BrazilianInputs read_brazilian_inputs(Case& c);

/// Runs all discs (OpenMP over specimens, DEM single-threaded per disc when there are enough of
/// them; over the MPI ranks under mpirun) and writes per-disc outputs under out_dir/beta_XX/seed_N/
/// (with disc_result.json); the caller writes the summary. Results on rank 0 (empty on the other
/// ranks and after an interrupt); throws std::runtime_error listing the failed discs.
BrazilianResults run_brazilian(const BrazilianInputs& in, const std::filesystem::path& out_dir,
                               bool quiet);

/// One Brazilian case of a run; a sweep runs all its points as one set, so their discs are
/// spread over the ranks and threads together (specimen_scheduler.hpp).
struct BrazilianRun {
  const BrazilianInputs* inputs = nullptr;
  std::filesystem::path out_dir; ///< per-disc outputs go to out_dir/beta_XX/seed_N/
  /// The case's resolved TOML: its fingerprint in each disc_result.json tells a resume whether a
  /// result belongs to this very case.
  std::string resolved_case;
  std::string label;       ///< prefix of the disc names in messages, e.g. "point_01/"
  std::string description; ///< the point's parameters for messages, e.g. "slit_fraction = 0.4"
};

struct BrazilianRunOptions {
  bool quiet = false;
  bool resume = false;        ///< skip discs whose disc_result.json holds this case's result
  PackingCache packing_cache; ///< packings of earlier runs (packing_cache.hpp; default: off)
};

struct BrazilianSetOutcome {
  std::vector<BrazilianResults> results; ///< one per run, on rank 0, when complete()
  std::vector<SpecimenFailure> failures; ///< failed discs (every rank)
  bool interrupted = false;              ///< stopped by SIGINT/SIGTERM (every rank)
  bool complete() const;
};

/// Runs every disc of every run (collective over the MPI ranks): genesis once per seed and set of
/// genesis parameters (runs that differ only in other keys share it), then the discs; each
/// completed disc's result is written atomically to out_dir/beta_XX/seed_N/disc_result.json.
/// Statistics are computed when every disc succeeded.
BrazilianSetOutcome run_brazilian_set(const std::vector<BrazilianRun>& runs,
                                      const BrazilianRunOptions& options);

/// The summary.json of a Brazilian run.
void write_brazilian_summary(const std::filesystem::path& file, const BrazilianInputs& in,
                             const BrazilianResults& r);

} // namespace stratum::driver
