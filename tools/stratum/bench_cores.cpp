// `stratum bench cores`: the round trip of one cache line between two pinned CPUs.
//
//   stratum bench cores [--cpus A,B] [--round-trips 200000] [--repeats 3]
//
// Without --cpus: the first two CPUs this process may run on.
//
// Two DEM threads exchange cache lines at every barrier and wherever a contact's particles belong
// to the other thread's range, so how much a second thread gains depends on this latency. On the
// project's 2-core VM it moved between ~170 ns (two threads 1.5x faster than one on a 50 mm disc)
// and ~380 ns (no gain), minutes apart, with the same binary (docs/benchmarks.md, sessions 7-9).
// tools/validate.sh logs it before each run so that a timing can be read with the host's state.
// Prints one line per repeat and one JSON object on its last line.
#include "bench_command.hpp"
#include "json_writer.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <memory>
#include <pthread.h>
#include <sched.h>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace stratum::driver {

namespace {

struct CoresBenchOptions {
  std::vector<int> cpus; ///< empty: the first two CPUs of the process's affinity set
  long round_trips = 200000;
  int repeats = 3;
};

// Pins the calling thread to one CPU; false when the CPU is not available to this process.
bool pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

// The line both threads write: its own cache line, so nothing else shares it.
struct alignas(64) Flag {
  std::atomic<std::int64_t> value{0};
};

// One measurement: the caller (on cpus[0]) writes 2i+1, the partner (on cpus[1]) answers 2i+2.
double round_trip_ns(const CoresBenchOptions& o) {
  auto flag = std::make_unique<Flag>();
  std::atomic<bool> partner_pinned{true};
  const long n = o.round_trips;
  std::thread partner([&] {
    if (!pin_to(o.cpus[1]))
      partner_pinned = false;
    for (long i = 0; i < n; ++i) {
      while (flag->value.load(std::memory_order_acquire) != 2 * i + 1) {
      }
      flag->value.store(2 * i + 2, std::memory_order_release);
    }
  });
  const bool pinned = pin_to(o.cpus[0]);
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < n; ++i) {
    flag->value.store(2 * i + 1, std::memory_order_release);
    while (flag->value.load(std::memory_order_acquire) != 2 * i + 2) {
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  partner.join();
  if (!pinned || !partner_pinned)
    throw std::runtime_error("bench cores: cannot pin a thread to CPU " +
                             std::to_string(pinned ? o.cpus[1] : o.cpus[0]) +
                             " (not in this process's CPU set)");
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / double(n);
}

// The first two CPUs of this process's affinity set (fewer when it has fewer).
std::vector<int> first_two_cpus() {
  std::vector<int> cpus;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0)
    return {0, 1};
  for (int c = 0; c < CPU_SETSIZE && cpus.size() < 2; ++c)
    if (CPU_ISSET(c, &set))
      cpus.push_back(c);
  return cpus;
}

int run_cores_bench(CoresBenchOptions o) {
  if (o.cpus.empty()) {
    o.cpus = first_two_cpus();
    if (o.cpus.size() < 2)
      throw std::invalid_argument("bench cores: this process may run on one CPU only");
  }
  if (o.cpus.size() != 2 || o.cpus[0] == o.cpus[1] || o.cpus[0] < 0 || o.cpus[1] < 0 ||
      o.cpus[0] >= CPU_SETSIZE || o.cpus[1] >= CPU_SETSIZE)
    throw std::invalid_argument("bench cores --cpus must name two different CPUs, e.g. 0,1");
  if (o.round_trips < 1000)
    throw std::invalid_argument("bench cores --round-trips must be >= 1000");
  if (o.repeats < 1)
    throw std::invalid_argument("bench cores --repeats must be >= 1");
  std::vector<double> ns;
  for (int r = 0; r < o.repeats; ++r) {
    ns.push_back(round_trip_ns(o));
    std::cout << "bench cores: CPU " << o.cpus[0] << " <-> CPU " << o.cpus[1] << ", "
              << o.round_trips << " round trips: " << ns.back() << " ns each\n";
  }
  JsonWriter j;
  j.begin_object()
      .field("benchmark", "cores")
      .field("cpu_a", static_cast<std::int64_t>(o.cpus[0]))
      .field("cpu_b", static_cast<std::int64_t>(o.cpus[1]))
      .field("round_trips", static_cast<std::int64_t>(o.round_trips))
      .field("round_trip_ns", ns)
      .field("round_trip_ns_min", *std::min_element(ns.begin(), ns.end()))
      .end_object();
  std::cout << one_line(j.str()) << "\n";
  return 0;
}

} // namespace

void register_bench_cores_command(CLI::App& app) {
  CLI::App* bench = bench_command(app);
  auto o = std::make_shared<CoresBenchOptions>();
  CLI::App* sub = bench->add_subcommand(
      "cores", "cross-core round trip of one cache line (what a second DEM thread costs)");
  sub->add_option("--cpus", o->cpus, "the two CPUs, e.g. 0,1 (default: the first two available)")
      ->delimiter(',')
      ->expected(2);
  sub->add_option("--round-trips", o->round_trips, "round trips per repeat")->capture_default_str();
  sub->add_option("--repeats", o->repeats, "repeats")->capture_default_str();
  add_benchmark(sub, [o] { return run_cores_bench(*o); });
}

} // namespace stratum::driver
