// ctest-labels: integration
// kind = "convergence_study" (issue 4 "speed vs error"): the base disc at each platen speed factor,
// each size factor and each timestep safety factor (study.timestep_safeties, docs/cases.md), one
// row per point with sigma_t, its change against the row's reference, steps and wall time. A small
// base disc stopped at 3000 loading steps keeps it to a few seconds; the figures are not judged
// here, only that every asked-for point ran with its setting and is compared with the right row.
#include "json_reader.hpp"
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace scenario_test;
using stratum::driver::JsonValue;

TEST_CASE("convergence study: speed, size and timestep rows with their references") {
  const auto dir = scratch_dir("convergence_study");
  write_text(dir / "base.toml",
             small_disc_case("[test]\nangles = [\"90 deg\"]\nseeds = [1]\n[loading]\n"
                             "max_steps = 3000\n[output]\nvtk = false\n"));
  write_text(dir / "study.toml", "kind = \"convergence_study\"\nbase = \"base.toml\"\n[study]\n"
                                 "angle = \"90 deg\"\nseed = 1\nvelocity_factors = [1.0, 0.5]\n"
                                 "min_radius_factors = [1.0]\ntimestep_safeties = [0.8]\n");
  const RunResult r = run_stratum("run " + (dir / "study.toml").string() + " --out " +
                                  (dir / "out").string() + " --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const JsonValue s = JsonValue::parse(read_text(dir / "out" / "summary.json"), "summary.json");
  const auto& rows = s.at("rows").items();
  REQUIRE(rows.size() == 3);
  // Rows 0-1: the speeds at the base size and the loading's default S (1.13), against the slowest.
  CHECK(rows[0].at("velocity_factor").number() == 1.0);
  CHECK(rows[1].at("velocity_factor").number() == 0.5);
  for (int i : {0, 1}) {
    CHECK(rows[i].at("timestep_safety").number() == doctest::Approx(1.13));
    CHECK(rows[i].at("reference").text() == rows[1].at("setting").text());
  }
  // Row 2: the timestep row at the base speed and size, against the base point (row 0).
  CHECK(rows[2].at("velocity_factor").number() == 1.0);
  CHECK(rows[2].at("timestep_safety").number() == doctest::Approx(0.8));
  CHECK(rows[2].at("reference").text() == rows[0].at("setting").text());
  CHECK(rows[2].at("setting").text().find("S = 0.8") != std::string::npos);
  // The point really ran at its factor: its own summary records it.
  CHECK(json_number(read_text(dir / "out" / "point_02" / "summary.json"), "timestep_safety") ==
        doctest::Approx(0.8));
  // Halving the speed is still judged on the speed rows only.
  CHECK(s.has("halving_speed_change"));
  CHECK(s.at("table_markdown").text().find("S = 0.8") != std::string::npos);
}
