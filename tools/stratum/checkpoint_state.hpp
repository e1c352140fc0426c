#pragma once
// Checkpoints and restart of specimen runs (issue 7 "Checkpoints", "SIGINT/SIGTERM"): the HDF5
// mapping of the DEM state archive (stratum/dem/simulation_state.hpp) and the run-level index.
//
// Files (docs/output.md "Checkpoints and restart"):
//   DIR/checkpoint.h5              run index: kind, resolved case, the specimen directories. It is
//                                  what `stratum run CASE --out DIR --restart DIR/checkpoint.h5`
//                                  takes; written when the run starts.
//   DIR/<specimen>/checkpoint.h5   one specimen (e.g. beta_30/seed_1): its DEM state, crack log and
//                                  loading-loop state, written every output.checkpoint_interval
//                                  wall seconds and on SIGINT/SIGTERM, removed once the specimen's
//                                  results are written.
//   DIR/tunnel/checkpoint.h5       the tunnel run (kind = "tunnel", tunnel_checkpoint.hpp): DEM,
//                                  grid, coupling, servo and phase state, same schedule.
// On restart each specimen continues from its checkpoint when one exists and otherwise runs from
// the start (the scenario skips specimens whose results exist). A checkpoint of another case is
// refused unless --allow-changed-case; the comparison is on the resolved case text (every default
// filled in), so a changed default is a changed case too. A checkpoint written by another code
// version (the root attribute code_version, code_version.hpp) is refused unless
// --allow-other-version: a bitwise continuation needs the same code, and the state layout or the
// physics may have changed between versions.
#include "case_file.hpp"
#include "hdf5_output.hpp"
#include "scenario.hpp"

#include "stratum/dem/simulation_state.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace stratum::driver {

/// Copies every archive entry into the checkpoint under `prefix` (texts become attributes).
void put_archive(Checkpoint& checkpoint, const dem::StateArchive& archive,
                 const std::string& prefix);
/// The entries of the checkpoint under `prefix`, prefix removed.
dem::StateArchive get_archive(const Checkpoint& checkpoint, const std::string& prefix);

/// Checkpoint options of one specimen run (run_platen_test).
struct SpecimenCheckpoint {
  bool enabled = false;       ///< false: no checkpoints; an interrupt just stops the loading
  std::filesystem::path file; ///< DIR/<specimen>/checkpoint.h5
  std::string specimen;       ///< the specimen directory name, stored and checked on restart
  double interval_s = 0.0;    ///< wall seconds between checkpoints; 0 = only on an interrupt
  std::string resolved_case;  ///< stored; compared on restart
  bool restart = false;       ///< continue from `file` when it exists
  bool allow_changed_case = false;
  bool allow_other_version = false;
  /// Tests: behave as if interrupted at the start of this loading step (< 0: never).
  std::int64_t stop_at_step = -1;
};

/// Checkpoint settings of a whole run (one per scenario run), from the case and the options.
struct RunCheckpoint {
  bool enabled = false;
  std::filesystem::path out_dir;
  double interval_s = 0.0;
  std::string resolved_case;
  bool restart = false; ///< --restart given: specimens continue from their checkpoints
  bool allow_changed_case = false;
  bool allow_other_version = false;
  /// The options of one specimen; its checkpoint is out_dir/<specimen>/checkpoint.h5.
  SpecimenCheckpoint for_specimen(const std::string& specimen) const;
};

/// output.checkpoint_interval [s] of wall time (default 1800 s: at most half an hour of work is
/// lost to a crash; 0 = checkpoints only on SIGINT/SIGTERM).
double read_checkpoint_interval(Case& c);

/// For a scenario's run(): with --restart, reads and checks the run index (a clear error for a
/// missing, corrupt or foreign file, a specimen checkpoint given instead of the index, another
/// scenario kind, a changed case without --allow-changed-case, or another code version without
/// --allow-other-version); then writes the run index
/// out_dir/checkpoint.h5 listing `specimens`. Call before prepare_output_dir, so that a refused
/// restart leaves the output directory (and its resolved_case.toml) as it was.
RunCheckpoint prepare_run_checkpoint(const Case& c, const RunOptions& options,
                                     const std::string& kind, double interval_s,
                                     const std::vector<std::string>& specimens);

/// Throws Hdf5Error naming the file when `checkpoint` is not the specimen checkpoint expected by
/// `options` (another specimen, another code version unless allow_other_version, or another case
/// unless allow_changed_case).
void check_specimen_checkpoint(const Checkpoint& checkpoint, const SpecimenCheckpoint& options);

/// Throws Hdf5Error naming `file` when `checkpoint` was written by another code version than this
/// build's, unless `allow`.
void check_code_version(const Checkpoint& checkpoint, const std::filesystem::path& file,
                        bool allow);

/// The `stratum run` command line that resumes an interrupted run (for the interrupt message).
std::string resume_command(const RunOptions& options);

} // namespace stratum::driver
