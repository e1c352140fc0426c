// ctest-labels: integration
// `stratum bench cores` (bench_cores.cpp): the cross-core round trip that tools/validate.sh logs
// beside each timing. It prints one line per repeat and a JSON object last; bad --cpus,
// --round-trips and --repeats are errors (exit 2) that name the option.
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <string>
#include <thread>

using scenario_test::json_number;
using scenario_test::run_stratum;

TEST_CASE("bench cores prints one line per repeat and the fastest round trip as JSON") {
  if (std::thread::hardware_concurrency() < 2) {
    MESSAGE("one CPU: nothing to bounce a line between");
    return;
  }
  const auto r = run_stratum("bench cores --round-trips 1000 --repeats 2");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  const std::string last = r.output.substr(r.output.rfind('{'));
  CHECK(last.find("\"benchmark\": \"cores\"") != std::string::npos);
  // Two repeats, each a line; the minimum is the smaller of them and positive (a round trip
  // cannot take no time). No upper bound: a loaded host may deschedule a spinning thread.
  std::size_t lines = 0;
  for (std::size_t p = 0; (p = r.output.find("bench cores: CPU", p)) != std::string::npos; ++p)
    ++lines;
  CHECK(lines == 2);
  const double rt = json_number(last, "round_trip_ns_min");
  CHECK(rt > 0.0);
  CHECK(json_number(last, "round_trips") == 1000);
}

TEST_CASE("bench cores rejects a bad option, naming it") {
  for (const char* args : {"--cpus 0,0", "--cpus 0,-1", "--round-trips 10", "--repeats 0"}) {
    CAPTURE(args);
    const auto r = run_stratum(std::string("bench cores ") + args);
    CHECK(r.exit_code == 2);
    const std::string opt = std::string(args).substr(0, std::string(args).find(' '));
    CHECK(r.output.find(opt) != std::string::npos);
  }
}
