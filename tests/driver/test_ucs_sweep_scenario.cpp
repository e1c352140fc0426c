// ctest-labels: integration slow
// kind = "ucs" on a small specimen and kind = "sweep" over two values of a small base disc (issue
// 4): summary fields present and plausible.
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace scenario_test;

TEST_CASE("ucs: a small specimen gives E50, tangent modulus, Poisson's ratio and the peak") {
  const auto dir = scratch_dir("ucs_small");
  write_text(dir / "case.toml",
             "kind = \"ucs\"\n[rock]\nname = \"basic\"\n[specimen]\nwidth = \"8 mm\"\n"
             "height = \"16 mm\"\nporosity_tolerance = 0.03\n[test]\nangles = [\"90 deg\"]\n"
             "[output]\nvtk = false\n");
  const RunResult r = run_stratum("run " + (dir / "case.toml").string() + " --out " +
                                  (dir / "out").string() + " --quiet --threads 2");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string s = read_text(dir / "out" / "summary.json");
  for (const char* key : {"\"beta_deg\"", "\"E50_Pa\"", "\"E_tangent_Pa\"", "\"nu\"",
                          "\"peak_stress_Pa\"", "\"wall_s\""})
    CHECK_MESSAGE(s.find(key) != std::string::npos, key);
  CHECK(std::filesystem::exists(dir / "out" / "beta_90" / "seed_1" / "load_curve.csv"));
}

TEST_CASE("sweep: two slit fractions of a small disc give two points with their own summaries") {
  const auto dir = scratch_dir("sweep_small");
  write_text(dir / "base.toml",
             small_disc_case("[test]\nangles = [\"90 deg\"]\n[output]\nvtk = false\n"));
  write_text(dir / "sweep.toml",
             "kind = \"sweep\"\nbase = \"base.toml\"\n[sweep]\n"
             "parameter = \"rock.flat_joint.slit_fraction\"\nvalues = [0.1, 0.4]\n");
  const RunResult r = run_stratum("run " + (dir / "sweep.toml").string() + " --out " +
                                  (dir / "out").string() + " --quiet --threads 2");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string s = read_text(dir / "out" / "summary.json");
  CHECK(s.find("rock.flat_joint.slit_fraction = 0.4") != std::string::npos);
  CHECK(std::filesystem::exists(dir / "out" / "point_00" / "summary.json"));
  CHECK(std::filesystem::exists(dir / "out" / "point_01" / "summary.json"));
  CHECK(read_text(dir / "out" / "point_01" / "resolved_case.toml").empty() == false);
}
