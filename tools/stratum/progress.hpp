#pragma once
// Everyday-workflow helpers of long runs (issue 7 "Workflow"): a status line every few seconds, the
// history.csv writer, a phase timing table printed at the end, and SIGINT/SIGTERM handling so a
// scenario can write a checkpoint and exit cleanly.
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iosfwd>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stratum::driver {

/// What the status line shows. Fields left NaN / negative are omitted.
struct ProgressSample {
  std::int64_t step = 0;
  double time = 0.0;                                                  ///< simulated time [s]
  double dt = std::numeric_limits<double>::quiet_NaN();               ///< time step [s]
  double unbalanced_ratio = std::numeric_limits<double>::quiet_NaN(); ///< [1]
  double kinetic_energy = std::numeric_limits<double>::quiet_NaN();   ///< [J/m] (2D)
  std::int64_t n_cracks = -1;
  double fraction_done = -1.0; ///< progress in [0, 1] for the ETA; < 0: unknown
};

class ProgressReporter {
public:
  struct Options {
    bool quiet = false;      ///< --quiet: print nothing
    double interval_s = 3.0; ///< seconds between status lines
    bool in_place = false;   ///< rewrite one line with '\r' (a terminal) instead of new lines
  };
  ProgressReporter(std::ostream& out, Options options);
  /// Status to stderr, in place when stderr is a terminal (isatty), plain lines otherwise.
  static ProgressReporter for_stderr(bool quiet, double interval_s = 3.0);

  /// Prints a line when interval_s has passed since the last one; otherwise costs one clock read.
  /// Returns whether it printed.
  bool update(const ProgressSample& s);
  /// Prints the final line (ends the in-place line with a newline), unless quiet.
  void finish(const ProgressSample& s);

  /// The status text for a sample, steps per second and an ETA in seconds (< 0: unknown).
  static std::string format(const ProgressSample& s, double steps_per_s, double eta_s);

private:
  using Clock = std::chrono::steady_clock;
  void print(const ProgressSample& s, bool final_line);
  std::ostream* out_;
  Options options_;
  Clock::time_point start_;
  Clock::time_point last_;
  std::int64_t last_step_ = 0;
  std::int64_t first_step_ = -1;
  bool printed_any_ = false;
};

/// history.csv: a header line of column names, then one line of numbers (%.17g) per row, flushed
/// at once so the file is current when a run dies.
class HistoryCsv {
public:
  HistoryCsv& operator=(HistoryCsv&&) = delete;
  /// A new file (replacing any old one) with the header line.
  HistoryCsv(std::filesystem::path file, std::vector<std::string> columns);
  /// Continues a file after a restart: checks that its header is `columns`, keeps the rows whose
  /// first column (the step) is <= max_first_column (rows written after the checkpoint are
  /// dropped; they will be written again), rewrites it atomically and appends from there. A missing
  /// file starts a new one. Throws std::runtime_error for another header or an unreadable row.
  static HistoryCsv resume(std::filesystem::path file, std::vector<std::string> columns,
                           double max_first_column);
  HistoryCsv(HistoryCsv&& other) noexcept;
  ~HistoryCsv();
  HistoryCsv(const HistoryCsv&) = delete;
  HistoryCsv& operator=(const HistoryCsv&) = delete;
  void append(std::span<const double> row);
  std::size_t n_columns() const { return columns_.size(); }

private:
  HistoryCsv() = default;
  void open_for_append();
  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
};

/// Phases of a time step, for the timing table.
enum class Phase { contact_search, forces, integration, grid, coupling, output, other };
inline constexpr std::size_t n_phases = 7;
std::string_view phase_name(Phase p);

/// Wall time per phase. Scopes must not overlap (measure outside parallel regions).
class PhaseTimer {
public:
  class Scope {
  public:
    Scope(PhaseTimer& timer, Phase phase);
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

  private:
    PhaseTimer& timer_;
    Phase phase_;
    std::chrono::steady_clock::time_point start_;
  };
  Scope measure(Phase p) { return Scope(*this, p); }
  void add(Phase p, double seconds) { seconds_[static_cast<std::size_t>(p)] += seconds; }
  double seconds(Phase p) const { return seconds_[static_cast<std::size_t>(p)]; }
  double total() const;
  /// A table of seconds and percent of `wall_s` per phase (phases with 0 s omitted), plus the
  /// unaccounted rest.
  std::string table(double wall_s) const;

private:
  std::array<double, n_phases> seconds_{};
};

/// Installs SIGINT and SIGTERM handlers that only set a flag (async-signal-safe). The first signal
/// asks the run to stop; the handlers are reset so a second Ctrl-C kills at once.
void install_interrupt_handlers();
/// True after SIGINT/SIGTERM: the scenario writes a checkpoint and returns.
bool interrupt_requested();
/// The signal received (SIGINT, SIGTERM) or 0.
int interrupt_signal();
/// Clears the flag (tests; a scenario that handled the request).
void clear_interrupt();

} // namespace stratum::driver
