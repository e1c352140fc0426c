// ctest-labels: unit
// The DEM thread count of a timed run (ThreadGovernor, stratum/dem/thread_governor.hpp): it keeps
// the count measured to be faster and tries the other one again later.
#include "stratum/dem/thread_governor.hpp"

#include <doctest/doctest.h>

#include <cstdint>

using stratum::dem::ThreadGovernor;

namespace {
// Runs `steps` steps whose wall time is t1 on one thread and t2 on more; returns the steps run on
// more than one thread.
std::int64_t drive(ThreadGovernor& g, std::int64_t steps, double t1, double t2) {
  const std::int64_t before = g.steps_parallel();
  for (std::int64_t s = 0; s < steps; ++s)
    g.record(g.threads() > 1 ? t2 : t1);
  return g.steps_parallel() - before;
}
} // namespace

TEST_CASE("one thread: no trials") {
  ThreadGovernor g(1);
  CHECK(g.threads() == 1);
  CHECK(drive(g, 10000, 1e-3, 5e-4) == 0);
  CHECK(g.threads() == 1);
}

TEST_CASE("two threads that pay are kept") {
  ThreadGovernor g(2);
  CHECK(g.threads() == 2);
  const std::int64_t steps = 100000;
  const std::int64_t parallel = drive(g, steps, 1e-3, 6e-4);
  CHECK(g.threads() == 2);
  // Only the trials of one thread (a window and its untimed first step each) run serially.
  CHECK(parallel > steps * 95 / 100);
}

TEST_CASE("two threads that lose (a busy second core) are dropped, and tried again rarely") {
  ThreadGovernor g(2);
  const std::int64_t steps = 100000;
  const std::int64_t parallel = drive(g, steps, 1e-3, 6e-3);
  CHECK(g.threads() == 1);
  // The first window and one trial per doubling interval (4000, 8000, ... steps): a few windows.
  CHECK(parallel < 8 * (ThreadGovernor::window + 1));
  CHECK(parallel >= ThreadGovernor::window);
}

TEST_CASE("a count that starts to pay is taken at the next trial") {
  ThreadGovernor g(2);
  drive(g, 20000, 1e-3, 6e-3); // busy: one thread
  CHECK(g.threads() == 1);
  // The second core becomes free: within one (doubled) interval the governor moves to two.
  drive(g, 2 * ThreadGovernor::max_interval, 1e-3, 6e-4);
  CHECK(g.threads() == 2);
}

TEST_CASE("a raised bound (the other specimens finished) is taken at once and kept if it pays") {
  ThreadGovernor g(1); // shares the process: one thread
  drive(g, 5000, 1e-3, 6e-4);
  CHECK(g.threads() == 1);
  g.set_max_threads(2); // the other slot ran out of specimens
  CHECK(g.threads() == 2);
  const std::int64_t steps = 50000;
  CHECK(drive(g, steps, 1e-3, 6e-4) > steps * 95 / 100);
  CHECK(g.threads() == 2);
  g.set_max_threads(2); // unchanged: no restart
  CHECK(g.threads() == 2);
}

TEST_CASE("a raised bound that does not pay is dropped") {
  ThreadGovernor g(1);
  g.set_max_threads(2);
  drive(g, 1000, 1e-3, 6e-3);
  CHECK(g.threads() == 1);
  g.set_max_threads(1); // lowered: one thread, no trials
  CHECK(g.threads() == 1);
  CHECK(drive(g, 10000, 1e-3, 6e-4) == 0);
}

TEST_CASE("timed_step runs the step once on the governor's count") {
  ThreadGovernor g(2);
  int n_threads = 0, calls = 0;
  g.timed_step(n_threads, [&] { ++calls; });
  CHECK(calls == 1);
  CHECK(n_threads == 2);
  ThreadGovernor one(1);
  one.timed_step(n_threads, [&] { ++calls; });
  CHECK(calls == 2);
  CHECK(n_threads == 1);
}
