// ctest-labels: unit
// The DEM threads a specimen job is given (SpecimenTask::dem_threads, specimen_scheduler.hpp): one
// when specimens share the process, run.dem_threads otherwise, all threads of the rank for 0.
#include "specimen_scheduler.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

using stratum::driver::SpecimenTask;

TEST_CASE("a lone specimen gets the requested threads, or the rank's for 0") {
  const SpecimenTask lone{0, false, 4};
  CHECK(lone.dem_threads(1) == 1);
  CHECK(lone.dem_threads(3) == 3);
  CHECK(lone.dem_threads(0) == 4);
  const SpecimenTask shared{0, true, 4};
  CHECK(shared.dem_threads(0) == 1);
  CHECK(shared.dem_threads(3) == 1);
}

TEST_CASE("run_specimens tells each job whether it shares the process and the rank's threads") {
  for (const std::size_t n_jobs : {std::size_t(1), std::size_t(3)}) {
    CAPTURE(n_jobs);
    stratum::driver::SpecimenSchedule s;
    s.n_jobs = n_jobs;
    s.n_threads = 2;
    std::mutex m;
    std::vector<SpecimenTask> seen;
    s.run = [&](const SpecimenTask& t) -> std::optional<std::string> {
      std::lock_guard lock(m);
      seen.push_back(t);
      return "ok";
    };
    const auto o = stratum::driver::run_specimens(s);
    REQUIRE(o.complete());
    REQUIRE(seen.size() == n_jobs);
    for (const SpecimenTask& t : seen) {
      CHECK(t.rank_threads == 2);
      // One job: it runs alone and may use both threads; three jobs fill both slots.
      CHECK(t.shares_process == (n_jobs > 1));
      CHECK(t.dem_threads(0) == (n_jobs > 1 ? 1 : 2));
    }
  }
}

TEST_CASE("the last job of a shared run may take the cores of the slots that have finished") {
  // Two slots, two jobs: job 0 is short, job 1 waits until job 0's slot has no more work and
  // then reads its threads again (dem_threads_now), as a disc's loading does every 1024 steps.
  stratum::driver::SpecimenSchedule s;
  s.n_jobs = 2;
  s.n_threads = 2;
  std::atomic<bool> first_done{false};
  std::mutex m;
  int at_start = -1, at_end = -1, fixed = -1;
  s.run = [&](const SpecimenTask& t) -> std::optional<std::string> {
    if (t.index == 0) {
      first_done = true;
      return "ok";
    }
    const int start = t.dem_threads_now(0);
    while (!first_done)
      std::this_thread::yield();
    // job 0's slot returns once the ledger is empty; wait for the count to drop
    int now = t.dem_threads_now(0);
    for (int i = 0; i < 200000 && now < 2; ++i) {
      std::this_thread::yield();
      now = t.dem_threads_now(0);
    }
    std::lock_guard lock(m);
    at_start = start, at_end = now, fixed = t.dem_threads_now(1);
    return "ok";
  };
  REQUIRE(stratum::driver::run_specimens(s).complete());
  CHECK(at_start >= 1);
  CHECK(at_end == 2); // both cores once the other slot is idle
  CHECK(fixed == 1);  // run.dem_threads = 1 stays one thread
}

TEST_CASE("specimens_per_thread puts that many jobs per thread in flight") {
  // Two threads, two specimens per thread, six jobs: four run at once (each told it shares the
  // process, so one DEM thread), never more; the result does not depend on the slot count.
  for (const int per_thread : {1, 2}) {
    CAPTURE(per_thread);
    stratum::driver::SpecimenSchedule s;
    s.n_jobs = 6;
    s.n_threads = 2;
    s.specimens_per_thread = per_thread;
    std::atomic<int> running{0}, most{0}, arrived{0};
    s.run = [&](const SpecimenTask& t) -> std::optional<std::string> {
      const int now = ++running;
      int seen = most.load();
      while (now > seen && !most.compare_exchange_weak(seen, now)) {
      }
      // The first jobs wait (bounded) until every slot has one, so the count of slots shows.
      ++arrived;
      for (int i = 0; i < 200000 && t.index < 4 && arrived.load() < 2 * per_thread; ++i)
        std::this_thread::yield();
      CHECK(t.shares_process);
      CHECK(t.dem_threads(0) == 1);
      --running;
      return "job " + std::to_string(t.index);
    };
    const auto o = stratum::driver::run_specimens(s);
    REQUIRE(o.complete());
    CHECK(most.load() == 2 * per_thread);
    for (std::size_t k = 0; k < 6; ++k)
      CHECK(o.results[k] == "job " + std::to_string(k));
  }
}

TEST_CASE("specimens_per_thread below 1 is a programming error") {
  stratum::driver::SpecimenSchedule s;
  s.n_jobs = 1;
  s.specimens_per_thread = 0;
  s.run = [](const SpecimenTask&) -> std::optional<std::string> { return "ok"; };
  CHECK_THROWS_AS(stratum::driver::run_specimens(s), std::logic_error);
}
