#pragma once
// Runs the independent specimens of a run (issue 10): jobs 0..n-1, each returning its result as a
// string, spread over the MPI ranks (mpi_context.hpp) with dynamic load balancing and, inside a
// rank, over slots (std::threads, SpecimenSchedule::specimens_per_thread per thread of the rank)
// that each take the next job when they finish one.
//
// Dynamic over ranks: rank 0 hands out job indices on request, in index order, so a rank that
// finishes a cheap specimen asks for the next one at once (specimens differ in cost by 2x and
// more: the stop criterion, the angle, the particle count). Rank 0 also computes: its main thread
// answers requests (polling, so it costs no core) while its worker threads run specimens. A
// request carries the result of the previous job, so results reach rank 0 as they complete and
// the gather needs no extra step; with results_on_every_rank (the genesis packings every rank
// needs) rank 0 broadcasts them all at the end.
//
// Results do not depend on the number of ranks or threads: a job's result depends only on its
// index (seeds are per specimen, not per rank). A job that throws is a failed specimen: it is
// reported with its label and the rank that ran it, and the others still run. A job that returns
// nullopt was stopped by SIGINT/SIGTERM (it has no result); no new jobs are handed out after that.
//
// Resume: a job's result is written atomically to result_file(k) on the rank that ran it, so an
// interrupted run keeps every completed specimen; find_finished_specimens() reads them back on the
// next run and those jobs are skipped.
//
// Test hook (for tests/driver/test_mpi_sweep.cpp only, not a user setting): the environment
// variable STRATUM_TEST_FAIL_SPECIMENS, a comma-separated list of job labels, makes those jobs
// fail with an error before they run, so the failure path can be tested on a valid case.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace stratum::driver {

/// What a job is told when it runs.
struct SpecimenTask {
  std::size_t index = 0;
  /// True when other specimens run at the same time in this process: the job should use one
  /// thread (nested parallel regions cost more than they gain, see scenario_brazilian.cpp).
  bool shares_process = false;
  /// OpenMP threads of this rank (SpecimenSchedule::n_threads resolved).
  int rank_threads = 1;
  /// The DEM threads of this job: 1 when it shares the process; otherwise `requested`, where 0
  /// means every thread of the rank (a specimen that runs alone, e.g. the one genesis of a
  /// one-seed curve or a single disc, then uses all cores; results do not depend on it).
  int dem_threads(int requested) const {
    return shares_process ? 1 : requested > 0 ? requested : rank_threads;
  }
  /// Slots of this process still running specimens, this one included (nullptr: no count).
  const std::atomic<int>* working_slots = nullptr;
  /// The DEM threads the job may use at this moment: dem_threads(requested), and with
  /// requested = 0 in a shared process also one per slot that has run out of specimens, so the
  /// last specimens of a run use the cores the others left (read again during the job; results
  /// do not depend on it).
  int dem_threads_now(int requested) const {
    if (!shares_process || requested != 0 || working_slots == nullptr)
      return dem_threads(requested);
    return std::max(1, rank_threads - working_slots->load(std::memory_order_relaxed) + 1);
  }
};

struct SpecimenFailure {
  std::size_t index = 0;
  std::string label;   ///< the specimen, e.g. "point_01/beta_30/seed_2"
  int rank = 0;        ///< the MPI rank that ran it
  std::string message; ///< the error
};

struct SpecimenSchedule {
  std::size_t n_jobs = 0;
  /// Runs job task.index; returns its result, or nullopt when stopped by a signal. Throws for a
  /// failed specimen. Called concurrently from several threads and on several ranks.
  std::function<std::optional<std::string>(const SpecimenTask&)> run;
  /// A short name of job k for messages (its parameters).
  std::function<std::string(std::size_t)> label;
  /// Where the rank that ran job k writes its result (atomically); empty function: nowhere.
  std::function<std::filesystem::path(std::size_t)> result_file;
  /// Results known before the run (from find_finished_specimens); those jobs are skipped. Empty,
  /// or one entry per job (the same on every rank; the text is needed on rank 0 only).
  std::vector<std::optional<std::string>> known;
  /// Every rank receives every result (otherwise rank 0 only).
  bool results_on_every_rank = false;
  /// Threads of this rank (0: omp_get_max_threads() of the calling thread).
  int n_threads = 0;
  /// Specimens in flight per thread of the rank: min(pending jobs, specimens_per_thread x
  /// n_threads) slots, each job on one thread until only it is left. 2 for a Brazilian curve:
  /// seven equal discs on two cores then end together (3.5 disc times) instead of in four rounds
  /// whose last disc runs alone and gains from a second thread only when the host's cross-core
  /// round trip is short (scenario_brazilian.cpp).
  int specimens_per_thread = 1;
  /// Called on rank 0 for each job completed in this run with its result and the rank that ran
  /// it, one call at a time (log lines).
  std::function<void(std::size_t, const std::string&, int)> on_result;
};

struct ScheduleOutcome {
  /// Per job: the result (on rank 0; on every rank with results_on_every_rank), nullopt for a
  /// failed or unfinished job. Known results are included.
  std::vector<std::optional<std::string>> results;
  std::vector<SpecimenFailure> failures; ///< every rank, ascending index
  bool interrupted = false;              ///< a signal stopped the run (every rank)
  std::size_t n_run = 0;                 ///< jobs run (not known before), every rank
  bool complete() const { return failures.empty() && !interrupted; }
};

/// Runs the jobs (collective: every rank calls it with the same n_jobs and known flags).
ScheduleOutcome run_specimens(const SpecimenSchedule& schedule);

/// Rank 0 reads result_file(k) for every job and keeps those that exist and for which
/// accept(k, text) is true (a result of this very case); the flags go to every rank. Returns, per
/// job, the text (rank 0) or "" (other ranks) for a finished job and nullopt for the others.
/// Collective.
std::vector<std::optional<std::string>>
find_finished_specimens(std::size_t n_jobs,
                        const std::function<std::filesystem::path(std::size_t)>& result_file,
                        const std::function<bool(std::size_t, const std::string&)>& accept);

/// "N specimen(s) failed:" and one line per failure (label, rank, message).
std::string describe_failures(const std::vector<SpecimenFailure>& failures);

/// Exit code of a run in which specimens failed (the others completed).
inline constexpr int kExitSpecimensFailed = 3;

/// For rank 0 at the end of a run with failed specimens: prints describe_failures on stderr and
/// writes it as out_dir/failures.json (label, rank, error of each), the list a user fixes and
/// resumes from. No summary.json is written for such a run.
void report_failures(const std::filesystem::path& out_dir,
                     const std::vector<SpecimenFailure>& failures);

/// Rank 0 after an interrupted run: says that the completed specimens are kept and that
/// `--resume` with the same --out runs only the others.
void report_resumable(const std::filesystem::path& out_dir);

/// Rank 0 after a complete run: removes the failures.json of an earlier attempt.
void clear_failures(const std::filesystem::path& out_dir);

struct RunOptions;
/// The end of a specimen set (every rank calls it): the exit code of an incomplete set after its
/// report (interrupted: report_interrupted + report_resumable; failed specimens: report_failures
/// and kExitSpecimensFailed; reports on rank 0 only), or -1 for a complete set, whose earlier
/// failures.json rank 0 then removes.
int incomplete_set_status(bool interrupted, const std::vector<SpecimenFailure>& failures,
                          const RunOptions& options);

/// 64-bit FNV-1a of `bytes` (also the content hash of a packing-cache file, packing_cache.cpp).
std::uint64_t fnv1a64(std::string_view bytes);

/// fnv1a64 of `text` as 16 hex digits: the fingerprint a result file carries of the case that
/// produced it.
std::string text_fingerprint(const std::string& text);

} // namespace stratum::driver
