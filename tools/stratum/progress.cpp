// Status line, history.csv, phase timer, interrupt flag (see progress.hpp).
#include "progress.hpp"

#include "atomic_file.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <unistd.h>

namespace stratum::driver {

// ------------------------------------------------------------------------------------ progress

ProgressReporter::ProgressReporter(std::ostream& out, Options options)
    : out_(&out), options_(options), start_(Clock::now()), last_(start_) {}

ProgressReporter ProgressReporter::for_stderr(bool quiet, double interval_s) {
  Options o;
  o.quiet = quiet;
  o.interval_s = interval_s;
  o.in_place = ::isatty(STDERR_FILENO) == 1;
  return ProgressReporter(std::cerr, o);
}

namespace {
std::string hms(double s) {
  const auto total = static_cast<long long>(std::llround(s));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", total / 3600, (total / 60) % 60, total % 60);
  return buf;
}
} // namespace

std::string ProgressReporter::format(const ProgressSample& s, double steps_per_s, double eta_s) {
  char buf[64];
  std::string line = "step " + std::to_string(s.step);
  std::snprintf(buf, sizeof buf, "  t %.4e s", s.time);
  line += buf;
  if (std::isfinite(s.dt)) {
    std::snprintf(buf, sizeof buf, "  dt %.3e s", s.dt);
    line += buf;
  }
  if (std::isfinite(s.unbalanced_ratio)) {
    std::snprintf(buf, sizeof buf, "  ratio %.2e", s.unbalanced_ratio);
    line += buf;
  }
  if (std::isfinite(s.kinetic_energy)) {
    std::snprintf(buf, sizeof buf, "  Ek %.3e J/m", s.kinetic_energy);
    line += buf;
  }
  if (s.n_cracks >= 0)
    line += "  cracks " + std::to_string(s.n_cracks);
  if (std::isfinite(steps_per_s) && steps_per_s > 0.0) {
    std::snprintf(buf, sizeof buf, "  %.3g steps/s", steps_per_s);
    line += buf;
  }
  if (eta_s >= 0.0 && std::isfinite(eta_s))
    line += "  ETA " + hms(eta_s);
  return line;
}

void ProgressReporter::print(const ProgressSample& s, bool final_line) {
  const auto now = Clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  const double since_start = std::chrono::duration<double>(now - start_).count();
  if (first_step_ < 0)
    first_step_ = s.step;
  // The rate over the last interval reacts to slow-downs (cracking); the final line reports the
  // mean over the whole run.
  double rate = std::numeric_limits<double>::quiet_NaN();
  if (!final_line && since_last > 0.0 && printed_any_)
    rate = static_cast<double>(s.step - last_step_) / since_last;
  else if (since_start > 0.0) // the final line, or nothing printed yet
    rate = static_cast<double>(s.step - first_step_) / since_start;
  double eta = -1.0;
  if (!final_line && s.fraction_done > 0.0 && s.fraction_done <= 1.0)
    eta = since_start * (1.0 - s.fraction_done) / s.fraction_done;
  const std::string text = format(s, rate, eta);
  if (options_.in_place) {
    // \r returns to the line start; ESC[K clears what a longer previous line left behind.
    *out_ << '\r' << text << "\033[K";
    if (final_line)
      *out_ << '\n';
  } else {
    *out_ << text << '\n';
  }
  out_->flush();
  last_ = now;
  last_step_ = s.step;
  printed_any_ = true;
}

bool ProgressReporter::update(const ProgressSample& s) {
  if (options_.quiet)
    return false;
  if (first_step_ < 0)
    first_step_ = s.step;
  const auto now = Clock::now();
  if (std::chrono::duration<double>(now - last_).count() < options_.interval_s)
    return false;
  print(s, false);
  return true;
}

void ProgressReporter::finish(const ProgressSample& s) {
  if (options_.quiet)
    return;
  print(s, true);
}

// ------------------------------------------------------------------------------------ history.csv

HistoryCsv::HistoryCsv(std::filesystem::path file, std::vector<std::string> columns)
    : path_(std::move(file)), columns_(std::move(columns)) {
  if (columns_.empty())
    throw std::invalid_argument("history.csv: no columns");
  file_ = std::fopen(path_.c_str(), "w");
  if (!file_)
    throw std::runtime_error("cannot write " + path_.string() + ": " + std::strerror(errno));
  for (std::size_t i = 0; i < columns_.size(); ++i)
    std::fprintf(file_, "%s%s", i ? "," : "", columns_[i].c_str());
  std::fputc('\n', file_);
  std::fflush(file_);
}

HistoryCsv::HistoryCsv(HistoryCsv&& other) noexcept
    : path_(std::move(other.path_)), columns_(std::move(other.columns_)), file_(other.file_) {
  other.file_ = nullptr;
}

void HistoryCsv::open_for_append() {
  file_ = std::fopen(path_.c_str(), "a");
  if (!file_)
    throw std::runtime_error("cannot write " + path_.string() + ": " + std::strerror(errno));
}

HistoryCsv HistoryCsv::resume(std::filesystem::path file, std::vector<std::string> columns,
                              double max_first_column) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    return HistoryCsv(std::move(file), std::move(columns));
  std::ifstream in(file);
  std::string header, expected;
  for (std::size_t i = 0; i < columns.size(); ++i)
    expected += (i ? "," : "") + columns[i];
  if (!std::getline(in, header) || header != expected)
    throw std::runtime_error(file.string() + ": header '" + header + "' is not '" + expected +
                             "' (another scenario or version wrote it)");
  std::string kept = header + "\n", line;
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty())
      continue;
    char* end = nullptr;
    const double first = std::strtod(line.c_str(), &end);
    if (end == line.c_str())
      throw std::runtime_error(file.string() + ":" + std::to_string(line_no) +
                               ": not a number in the first column");
    // A row cut short by a kill has fewer fields: it is after the checkpoint anyway, or damaged.
    const auto n_fields = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (first <= max_first_column && n_fields == columns.size())
      kept += line + "\n";
  }
  in.close();
  write_file_atomically(file, kept);
  HistoryCsv h;
  h.path_ = std::move(file);
  h.columns_ = std::move(columns);
  h.open_for_append();
  return h;
}

HistoryCsv::~HistoryCsv() {
  if (file_)
    std::fclose(file_);
}

void HistoryCsv::append(std::span<const double> row) {
  if (row.size() != columns_.size())
    throw std::invalid_argument("history.csv: row has " + std::to_string(row.size()) +
                                " values for " + std::to_string(columns_.size()) + " columns");
  for (std::size_t i = 0; i < row.size(); ++i)
    std::fprintf(file_, "%s%.17g", i ? "," : "", row[i]);
  std::fputc('\n', file_);
  if (std::fflush(file_) != 0)
    throw std::runtime_error("cannot write " + path_.string() + ": " + std::strerror(errno));
}

// ------------------------------------------------------------------------------------ phases

std::string_view phase_name(Phase p) {
  switch (p) {
  case Phase::contact_search:
    return "contact search";
  case Phase::forces:
    return "forces";
  case Phase::integration:
    return "integration";
  case Phase::grid:
    return "grid";
  case Phase::coupling:
    return "coupling";
  case Phase::output:
    return "output";
  case Phase::other:
    return "other";
  }
  return "?";
}

PhaseTimer::Scope::Scope(PhaseTimer& timer, Phase phase)
    : timer_(timer), phase_(phase), start_(std::chrono::steady_clock::now()) {}

PhaseTimer::Scope::~Scope() {
  timer_.add(phase_,
             std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
}

double PhaseTimer::total() const {
  double t = 0.0;
  for (double s : seconds_)
    t += s;
  return t;
}

std::string PhaseTimer::table(double wall_s) const {
  std::string out = "phase              seconds      %\n";
  char buf[96];
  auto row = [&](std::string_view name, double s) {
    std::snprintf(buf, sizeof buf, "%-16.*s %9.3f %6.1f\n", static_cast<int>(name.size()),
                  name.data(), s, wall_s > 0.0 ? 100.0 * s / wall_s : 0.0);
    out += buf;
  };
  for (std::size_t i = 0; i < n_phases; ++i) {
    if (seconds_[i] > 0.0)
      row(phase_name(static_cast<Phase>(i)), seconds_[i]);
  }
  const double rest = wall_s - total();
  if (rest > 0.0)
    row("unaccounted", rest);
  row("total (wall)", wall_s);
  return out;
}

// ------------------------------------------------------------------------------------ signals

namespace {
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");

extern "C" void on_interrupt(int sig) {
  g_signal.store(sig, std::memory_order_relaxed);
}
} // namespace

void install_interrupt_handlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  // SA_RESETHAND: the second Ctrl-C gets the default action and ends a run stuck in output.
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool interrupt_requested() {
  return g_signal.load(std::memory_order_relaxed) != 0;
}

int interrupt_signal() {
  return g_signal.load(std::memory_order_relaxed);
}

void clear_interrupt() {
  g_signal.store(0, std::memory_order_relaxed);
}

} // namespace stratum::driver
