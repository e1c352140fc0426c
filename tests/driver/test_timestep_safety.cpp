// ctest-labels: integration
// run.timestep_safety (docs/cases.md): the DEM timestep safety factor S of a platen test's loading
// (spec dem.md §1.4: dt = S min_i sqrt(m_i / K_i); default 1.13, YADE's √2·0.8; PFC's 0.8 on
// request). It must scale the loading's timestep by the ratio of the factors, be recorded in
// summary.json and be rejected outside (0, √2] with the key, the value and the reason, writing
// nothing.
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace scenario_test;

namespace {

// Mean timestep of the loading's second half from load_curve.csv (its rows: step, time_s, ...).
// The first half is skipped: the automatic dt grows by at most 1.05 per update (every 100 steps,
// spec §1.4), so it takes ~700 steps to climb from the genesis's dt at S = 0.8 to S = 1.13.
double late_loading_timestep(const std::filesystem::path& csv) {
  std::istringstream in(read_text(csv));
  std::string line;
  std::getline(in, line);                      // header
  std::vector<std::pair<double, double>> rows; // (step, time)
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string step, time;
    std::getline(row, step, ',');
    std::getline(row, time, ',');
    rows.emplace_back(std::stod(step), std::stod(time));
  }
  REQUIRE(rows.size() > 10);
  const auto& a = rows[rows.size() / 2];
  const auto& b = rows.back();
  return (b.second - a.second) / (b.first - a.first);
}

struct Run {
  double dt = 0.0, safety = 0.0;
};

Run run_disc(const std::string& name, const std::string& extra) {
  const auto dir = scratch_dir("timestep_safety_" + name);
  // One angle, one seed, 3000 loading steps (a safety stop, not a failure): enough samples for
  // the mean dt, a few seconds per run.
  write_text(dir / "case.toml",
             small_disc_case("[test]\nangles = [\"90 deg\"]\nseeds = [1]\n[loading]\n"
                             "max_steps = 3000\n[output]\nvtk = false\n" +
                             extra));
  const RunResult r = run_stratum("run " + (dir / "case.toml").string() + " --out " +
                                  (dir / "out").string() + " --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  Run out;
  out.dt = late_loading_timestep(dir / "out" / "beta_90" / "seed_1" / "load_curve.csv");
  out.safety = json_number(read_text(dir / "out" / "summary.json"), "timestep_safety");
  return out;
}

void expect_rejected(const std::string& name, const std::string& value) {
  const auto dir = scratch_dir("timestep_safety_bad_" + name);
  write_text(dir / "case.toml", small_disc_case("[run]\ntimestep_safety = " + value + "\n"));
  const auto out = dir / "out";
  const RunResult r = run_stratum("run " + (dir / "case.toml").string() + " --out " + out.string());
  INFO(r.output);
  CHECK(r.exit_code != 0);
  for (const std::string& e :
       std::vector<std::string>{"case.toml", "run.timestep_safety", value, "must be in (0, 1.414"})
    CHECK_MESSAGE(r.output.find(e) != std::string::npos, e);
  CHECK_FALSE(std::filesystem::exists(out));
}

} // namespace

TEST_CASE("run.timestep_safety scales the loading's timestep and is recorded") {
  const Run yade = run_disc("default", "");
  const Run pfc = run_disc("pfc", "[run]\ntimestep_safety = 0.8\n");
  CHECK(pfc.safety == doctest::Approx(0.8));
  CHECK(yade.safety == doctest::Approx(1.13));
  // Same packing (the genesis keeps its own factor), so the two loadings start from the same
  // contacts; dt is S times the same stiffness estimate, which moves only as the contacts do over
  // 3000 steps (a small part of the elastic branch's closure): 1 % covers that drift.
  MESSAGE("late loading dt: " << pfc.dt << " s at S = 0.8, " << yade.dt << " s at S = 1.13");
  CHECK(yade.dt / pfc.dt == doctest::Approx(1.13 / 0.8).epsilon(0.01));
}

TEST_CASE("run.timestep_safety outside (0, sqrt 2] is rejected before anything is written") {
  expect_rejected("zero", "0");
  expect_rejected("above_sqrt2", "1.5");
  expect_rejected("negative", "-0.8");
}
