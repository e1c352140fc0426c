// Specimen scheduler (see specimen_scheduler.hpp).
//
// Protocol (tags below): a worker slot (one thread of a rank other than 0) sends a request to rank
// 0 — "N" (first request), "R index" + result, "F index" + message (failed), "I index" (stopped by
// a signal) — and waits for the reply on its own tag (kReplyTag + slot): the next job index, or -1
// when there is no more work. When all its slots are finished a rank sends "D". Rank 0's main
// thread serves requests until every other rank said "D" and its own worker threads are finished.
#include "specimen_scheduler.hpp"

#include "atomic_file.hpp"
#include "json_writer.hpp"
#include "mpi_context.hpp"
#include "progress.hpp"
#include "scenario.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace stratum::driver {

namespace {

constexpr int kRequestTag = 11;
constexpr int kReplyTag = 1000; // + slot

// The labels of STRATUM_TEST_FAIL_SPECIMENS (see the header: a test hook).
std::vector<std::string> labels_to_fail() {
  std::vector<std::string> out;
  const char* v = std::getenv("STRATUM_TEST_FAIL_SPECIMENS");
  if (v == nullptr)
    return out;
  std::stringstream s(v);
  std::string item;
  while (std::getline(s, item, ','))
    if (!item.empty())
      out.push_back(item);
  return out;
}

enum class Kind { result, failure, incomplete };

struct JobOutcome {
  Kind kind = Kind::incomplete;
  std::string text; // result or error message
};

// Runs one job where it was handed out: the test hook, the job, the result file.
JobOutcome execute(const SpecimenSchedule& s, std::size_t k, bool shares, int rank_threads,
                   const std::vector<std::string>& fail_labels,
                   const std::atomic<int>* working_slots) {
  JobOutcome o;
  try {
    const std::string label = s.label ? s.label(k) : std::to_string(k);
    // A hook entry names a specimen by the start of its label ("point_01/beta_90/seed_2").
    const bool fail = std::any_of(fail_labels.begin(), fail_labels.end(), [&](const auto& f) {
      return label == f || label.rfind(f + " ", 0) == 0;
    });
    if (fail)
      throw std::runtime_error("failed on purpose (test hook STRATUM_TEST_FAIL_SPECIMENS)");
    SpecimenTask task{k, shares, rank_threads};
    task.working_slots = working_slots;
    std::optional<std::string> r = s.run(task);
    if (!r)
      return o;
    if (s.result_file) {
      const auto file = s.result_file(k);
      std::filesystem::create_directories(file.parent_path());
      write_file_atomically(file, *r);
    }
    o.kind = Kind::result;
    o.text = std::move(*r);
  } catch (const std::exception& e) {
    o.kind = Kind::failure;
    o.text = e.what();
  } catch (...) {
    o.kind = Kind::failure;
    o.text = "unknown error";
  }
  return o;
}

// Byte-string encoding of the outcome that rank 0 broadcasts: fields separated by lengths.
void put(std::string& out, const std::string& field) {
  out += std::to_string(field.size());
  out += ':';
  out += field;
}

std::string get(const std::string& in, std::size_t& pos) {
  const std::size_t colon = in.find(':', pos);
  if (colon == std::string::npos)
    throw std::runtime_error("specimen scheduler: corrupt broadcast");
  const std::size_t n = std::stoull(in.substr(pos, colon - pos));
  std::string field = in.substr(colon + 1, n);
  pos = colon + 1 + n;
  return field;
}

std::string encode(const ScheduleOutcome& o, bool with_results) {
  std::string out;
  put(out, o.interrupted ? "1" : "0");
  put(out, std::to_string(o.n_run));
  put(out, std::to_string(o.failures.size()));
  for (const auto& f : o.failures) {
    put(out, std::to_string(f.index));
    put(out, f.label);
    put(out, std::to_string(f.rank));
    put(out, f.message);
  }
  put(out, with_results ? std::to_string(o.results.size()) : "0");
  if (with_results)
    for (const auto& r : o.results) {
      put(out, r ? "1" : "0");
      put(out, r ? *r : std::string());
    }
  return out;
}

void decode(const std::string& in, ScheduleOutcome& o) {
  std::size_t pos = 0;
  o.interrupted = get(in, pos) == "1";
  o.n_run = std::stoull(get(in, pos));
  const std::size_t nf = std::stoull(get(in, pos));
  o.failures.clear();
  for (std::size_t i = 0; i < nf; ++i) {
    SpecimenFailure f;
    f.index = std::stoull(get(in, pos));
    f.label = get(in, pos);
    f.rank = std::stoi(get(in, pos));
    f.message = get(in, pos);
    o.failures.push_back(std::move(f));
  }
  const std::size_t nr = std::stoull(get(in, pos));
  if (nr > 0) {
    o.results.assign(nr, std::nullopt);
    for (std::size_t i = 0; i < nr; ++i) {
      const bool has = get(in, pos) == "1";
      std::string text = get(in, pos);
      if (has)
        o.results[i] = std::move(text);
    }
  }
}

// Rank 0's bookkeeping, shared by its server loop and its worker threads.
class Ledger {
public:
  Ledger(const SpecimenSchedule& s, std::vector<std::size_t> pending)
      : schedule_(s), pending_(std::move(pending)) {
    outcome_.results.assign(s.n_jobs, std::nullopt);
    for (std::size_t k = 0; k < s.known.size() && k < s.n_jobs; ++k)
      outcome_.results[k] = s.known[k];
  }
  // The next job, or -1: none left, or a signal arrived (here or on another rank).
  std::int64_t take() {
    std::lock_guard lock(mutex_);
    if (interrupt_requested())
      outcome_.interrupted = true;
    if (outcome_.interrupted || next_ >= pending_.size())
      return -1;
    return static_cast<std::int64_t>(pending_[next_++]);
  }
  void record(std::size_t k, int rank, JobOutcome o) {
    std::lock_guard lock(mutex_);
    switch (o.kind) {
    case Kind::result:
      ++outcome_.n_run;
      if (schedule_.on_result)
        schedule_.on_result(k, o.text, rank);
      outcome_.results[k] = std::move(o.text);
      break;
    case Kind::failure:
      ++outcome_.n_run;
      outcome_.failures.push_back(
          {k, schedule_.label ? schedule_.label(k) : std::to_string(k), rank, std::move(o.text)});
      break;
    case Kind::incomplete:
      outcome_.interrupted = true;
      break;
    }
  }
  ScheduleOutcome finish() {
    std::lock_guard lock(mutex_);
    std::sort(outcome_.failures.begin(), outcome_.failures.end(),
              [](const SpecimenFailure& a, const SpecimenFailure& b) { return a.index < b.index; });
    if (interrupt_requested())
      outcome_.interrupted = true;
    return std::move(outcome_);
  }

private:
  const SpecimenSchedule& schedule_;
  std::vector<std::size_t> pending_;
  std::size_t next_ = 0;
  std::mutex mutex_;
  ScheduleOutcome outcome_;
};

// Runs `slot(i, working)` on n_slots threads (directly when 1), `working` counting the slots that
// have not returned yet. The slots are std::threads, not an OpenMP team: a job's own parallel
// regions are then top-level regions of its thread, so a job that outlives the others can use
// their cores (SpecimenTask::dem_threads_now). Nested in a team, with the other slot idle at the
// team's barrier, two threads ran a 20,000-element loop 3.4x slower than one; as top-level
// regions of a std::thread, 1.5x faster (2026-12-23). `slot` must not throw.
template <class F> void on_slots(int n_slots, F&& slot) {
  std::atomic<int> working{n_slots};
  auto run = [&](int i) {
    slot(i, static_cast<const std::atomic<int>*>(&working));
    working.fetch_sub(1, std::memory_order_relaxed);
  };
  if (n_slots <= 1) {
    run(0);
    return;
  }
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(n_slots));
  for (int i = 0; i < n_slots; ++i)
    threads.emplace_back(run, i);
  for (std::thread& t : threads)
    t.join();
}

// Rank 0's worker threads.
void root_workers(const SpecimenSchedule& s, Ledger& ledger, int n_slots, int n_threads,
                  const std::vector<std::string>& fail_labels) {
  std::mutex error_mutex;
  std::exception_ptr error; // from on_result: it must not leave the slot's thread
  on_slots(n_slots, [&](int, const std::atomic<int>* working) {
    try {
      for (;;) {
        const std::int64_t k = ledger.take();
        if (k < 0)
          return;
        ledger.record(
            static_cast<std::size_t>(k), 0,
            execute(s, static_cast<std::size_t>(k), n_slots > 1, n_threads, fail_labels, working));
      }
    } catch (...) {
      std::lock_guard lock(error_mutex);
      if (!error)
        error = std::current_exception();
    }
  });
  if (error)
    std::rethrow_exception(error);
}

// The worker threads of a rank other than 0: each asks rank 0 for jobs on its own reply tag.
void remote_workers(const SpecimenSchedule& s, int n_slots, int n_threads,
                    const std::vector<std::string>& fail_labels) {
  std::mutex mpi_mutex; // MPI_THREAD_SERIALIZED: one MPI call at a time in this process
  std::exception_ptr error;
  on_slots(n_slots, [&](int slot, const std::atomic<int>* working) {
    try {
      std::string request = "N " + std::to_string(slot) + "\n";
      for (;;) {
        {
          std::lock_guard lock(mpi_mutex);
          mpi::send(0, kRequestTag, request);
        }
        std::optional<mpi::Message> reply;
        while (!reply) {
          {
            std::lock_guard lock(mpi_mutex);
            reply = mpi::try_receive(0, kReplyTag + slot);
          }
          if (!reply)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        const std::int64_t k = std::stoll(reply->data);
        if (k < 0)
          return;
        JobOutcome o =
            execute(s, static_cast<std::size_t>(k), n_slots > 1, n_threads, fail_labels, working);
        const char kind = o.kind == Kind::result ? 'R' : o.kind == Kind::failure ? 'F' : 'I';
        request = std::string(1, kind) + " " + std::to_string(slot) + " " + std::to_string(k) +
                  "\n" + o.text;
      }
    } catch (...) {
      std::lock_guard lock(mpi_mutex);
      if (!error)
        error = std::current_exception();
    }
  });
  if (error)
    std::rethrow_exception(error);
  mpi::send(0, kRequestTag, "D\n");
}

// Rank 0's main thread: answers requests until every other rank is done and the local workers
// have finished.
void serve(Ledger& ledger, const std::atomic<bool>& local_done) {
  int remote_done = 0;
  const int n_remote = mpi::size() - 1;
  while (remote_done < n_remote || !local_done.load()) {
    std::optional<mpi::Message> m = mpi::try_receive(mpi::any_source, kRequestTag);
    if (!m) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    const std::size_t eol = m->data.find('\n');
    std::istringstream head(m->data.substr(0, eol));
    char kind = 0;
    int slot = 0;
    std::size_t k = 0;
    head >> kind;
    if (kind == 'D') {
      ++remote_done;
      continue;
    }
    head >> slot;
    if (kind != 'N') {
      head >> k;
      JobOutcome o;
      o.kind = kind == 'R' ? Kind::result : kind == 'F' ? Kind::failure : Kind::incomplete;
      o.text = eol == std::string::npos ? std::string() : m->data.substr(eol + 1);
      ledger.record(k, m->source, std::move(o));
    }
    mpi::send(m->source, kReplyTag + slot, std::to_string(ledger.take()));
  }
}

} // namespace

ScheduleOutcome run_specimens(const SpecimenSchedule& s) {
  if (!s.run)
    throw std::logic_error("run_specimens: no job function");
  if (!s.known.empty() && s.known.size() != s.n_jobs)
    throw std::logic_error("run_specimens: `known` needs one entry per job");
  std::vector<std::size_t> pending;
  for (std::size_t k = 0; k < s.n_jobs; ++k)
    if (s.known.empty() || !s.known[k])
      pending.push_back(k);
  const int n_threads = s.n_threads > 0 ? s.n_threads : std::max(1, omp_get_max_threads());
  if (s.specimens_per_thread < 1)
    throw std::logic_error("run_specimens: specimens_per_thread must be >= 1");
  const int n_slots = static_cast<int>(std::max<std::size_t>(
      1, std::min<std::size_t>(static_cast<std::size_t>(n_threads) *
                                   static_cast<std::size_t>(s.specimens_per_thread),
                               pending.size())));
  const std::vector<std::string> fail_labels = labels_to_fail();

  if (mpi::size() == 1) {
    Ledger ledger(s, pending);
    root_workers(s, ledger, n_slots, n_threads, fail_labels);
    return ledger.finish();
  }

  ScheduleOutcome outcome;
  if (mpi::is_root()) {
    Ledger ledger(s, pending);
    std::atomic<bool> local_done{false};
    std::exception_ptr local_error;
    std::thread workers([&] {
      try {
        root_workers(s, ledger, n_slots, n_threads, fail_labels);
      } catch (...) {
        local_error = std::current_exception();
      }
      local_done = true;
    });
    try {
      serve(ledger, local_done);
    } catch (...) {
      workers.join();
      throw;
    }
    workers.join();
    if (local_error)
      std::rethrow_exception(local_error);
    outcome = ledger.finish();
  } else {
    remote_workers(s, n_slots, n_threads, fail_labels);
  }
  // Every rank learns the failures and whether the run was interrupted (the exit code is the same
  // on every rank), and, when asked, every result.
  std::string summary = mpi::is_root() ? encode(outcome, s.results_on_every_rank) : std::string();
  mpi::broadcast(summary, 0);
  if (!mpi::is_root()) {
    decode(summary, outcome);
    if (outcome.results.empty())
      outcome.results.assign(s.n_jobs, std::nullopt);
  }
  return outcome;
}

std::vector<std::optional<std::string>>
find_finished_specimens(std::size_t n_jobs,
                        const std::function<std::filesystem::path(std::size_t)>& result_file,
                        const std::function<bool(std::size_t, const std::string&)>& accept) {
  std::vector<std::optional<std::string>> known(n_jobs);
  std::string flags(n_jobs, '0');
  if (mpi::is_root()) {
    for (std::size_t k = 0; k < n_jobs; ++k) {
      const auto file = result_file(k);
      std::error_code ec;
      if (!std::filesystem::is_regular_file(file, ec))
        continue;
      std::ifstream in(file, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      if (in.bad() || !accept(k, text.str()))
        continue;
      known[k] = text.str();
      flags[k] = '1';
    }
  }
  mpi::broadcast(flags, 0);
  if (!mpi::is_root())
    for (std::size_t k = 0; k < n_jobs; ++k)
      if (flags[k] == '1')
        known[k] = std::string();
  return known;
}

std::string describe_failures(const std::vector<SpecimenFailure>& failures) {
  std::string out = std::to_string(failures.size()) + " specimen(s) failed:";
  for (const auto& f : failures)
    out += "\n  " + f.label + " (rank " + std::to_string(f.rank) + "): " + f.message;
  return out;
}

void report_failures(const std::filesystem::path& out_dir,
                     const std::vector<SpecimenFailure>& failures) {
  std::fprintf(stderr,
               "stratum: %s\nThe other specimens completed; their results are kept, so "
               "after a fix `stratum run ... --resume` (same --out) runs only these.\n",
               describe_failures(failures).c_str());
  JsonWriter j;
  j.begin_object().field("n_failed", failures.size()).key("failed").begin_array();
  for (const auto& f : failures)
    j.begin_object()
        .field("specimen", f.label)
        .field("rank", f.rank)
        .field("error", f.message)
        .end_object();
  j.end_array().end_object();
  std::filesystem::create_directories(out_dir);
  j.save(out_dir / "failures.json");
}

void report_resumable(const std::filesystem::path& out_dir) {
  std::fprintf(stderr,
               "stratum: the specimens completed so far are kept in %s (their result files): "
               "run the same command with --resume to run only the others\n",
               out_dir.string().c_str());
}

void clear_failures(const std::filesystem::path& out_dir) {
  std::error_code ec;
  std::filesystem::remove(out_dir / "failures.json", ec);
}

int incomplete_set_status(bool interrupted, const std::vector<SpecimenFailure>& failures,
                          const RunOptions& options) {
  if (interrupted) {
    if (!mpi::is_root())
      return 130;
    const int code = report_interrupted(options);
    report_resumable(options.out_dir);
    return code;
  }
  if (!failures.empty()) {
    if (mpi::is_root())
      report_failures(options.out_dir, failures);
    return kExitSpecimensFailed;
  }
  if (mpi::is_root())
    clear_failures(options.out_dir);
  return -1;
}

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ULL; // FNV-1a 64-bit offset basis and prime
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::string text_fingerprint(const std::string& text) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(text)));
  return buf;
}

} // namespace stratum::driver
