#pragma once
// Scenarios: what `stratum run CASE.toml` does for each `kind` of case file.
//
// A scenario reads every key it uses through Case (so unknown keys and bad values are caught), and
// it reads and validates all of them before it writes anything. `validate` does exactly that
// reading and nothing else, so `stratum check` and `stratum run` accept the same files. To add a
// scenario: write tools/stratum/scenario_<kind>.cpp with a `Scenario make_<kind>_scenario()` and
// add one line to all_scenarios() in scenario.cpp.
#include "case_file.hpp"
#include "packing_cache.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace stratum::driver {

/// Options of `stratum run` that are not part of the case file.
struct RunOptions {
  std::filesystem::path case_file;              ///< the case file as given
  std::filesystem::path out_dir;                ///< output directory (created after validation)
  std::vector<std::string> overrides;           ///< --set key=value, already applied to the Case
  std::optional<std::filesystem::path> restart; ///< --restart FILE
  bool allow_changed_case = false;              ///< --allow-changed-case with --restart
  bool allow_other_version = false;             ///< --allow-other-version with --restart
  bool quiet = false;                           ///< --quiet: no progress lines
  bool resume = false;                          ///< --resume: skip finished specimens
  int threads = 0;                              ///< --threads (0: OpenMP default)
  PackingCache packing_cache;                   ///< --packing-cache DIR (default: off)
  /// Tests (kind = tunnel): behave as if SIGINT arrived at the first checkpoint point at or after
  /// this DEM step (< 0: never).
  std::int64_t stop_at_step = -1;
};

struct Scenario {
  std::string kind;        ///< value of the case file's `kind` key
  std::string description; ///< one line for --help and error messages
  /// Reads and validates every key of the scenario; throws CaseError. Writes nothing.
  std::function<void(Case&)> validate;
  /// Validates, then runs and writes its outputs into options.out_dir; returns the exit code.
  std::function<int(Case&, const RunOptions&)> run;
  /// True when run() writes checkpoints and accepts --restart (checkpoint_state.hpp).
  bool restartable = false;
};

/// Every scenario, in a fixed order.
const std::vector<Scenario>& all_scenarios();
/// The scenario of a kind, or nullptr.
const Scenario* find_scenario(const std::string& kind);
/// Reads `kind` from the case and returns its scenario; throws CaseError for an unknown kind.
const Scenario& scenario_for(Case& c);

/// After SIGINT/SIGTERM: says on stderr that the run stopped early and that no summary.json was
/// written (an incomplete run must not look like a result) and, when the run wrote checkpoints
/// (out_dir/checkpoint.h5, checkpoint_state.hpp), the command that resumes it; returns 130.
int report_interrupted(const RunOptions& options);

/// The DEM timestep safety factors a case may give (spec dem.md §1.4): (0, dem::max_safety_factor].
Range timestep_safety_range();

/// run.timestep_safety: the DEM timestep safety factor S of a scenario's loading or coupled
/// cycles, in timestep_safety_range().
double read_timestep_safety(Case& c, double default_value);

/// Creates options.out_dir (and parents) and writes the resolved case into it as
/// resolved_case.toml. Call only after Case::finish() succeeded.
void prepare_output_dir(const Case& c, const RunOptions& options);

} // namespace stratum::driver
