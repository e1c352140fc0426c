// ctest-labels: integration
// A sweep whose points differ only in non-genesis parameters packs each seed once
// (scenario_brazilian.cpp, run_brazilian_set), and every point still gets the curve its own run
// gives: the genesis is deterministic, so sharing cannot change a result.
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace scenario_test;

TEST_CASE("sweep over a bond parameter: one genesis per seed, each point as its own run") {
  const auto dir = scratch_dir("sweep_shared_packings");
  write_text(
      dir / "base.toml",
      small_disc_case("[test]\nangles = [\"90 deg\"]\nseeds = [1]\n[output]\nvtk = false\n"));
  write_text(dir / "sweep.toml", "kind = \"sweep\"\nbase = \"base.toml\"\n[sweep]\n"
                                 "parameter = \"rock.flat_joint.slit_fraction\"\n"
                                 "values = [0.0, 0.3]\n");
  const RunResult s = run_stratum("run " + (dir / "sweep.toml").string() + " --out " +
                                  (dir / "sweep").string() + " --threads 2");
  INFO(s.output);
  REQUIRE(s.exit_code == 0);
  CHECK(count_of(s.output, "genesis point_") == 1); // two points, one seed: one packing

  const RunResult one = run_stratum("run " + (dir / "base.toml").string() +
                                    " --set rock.flat_joint.slit_fraction=0.3 --out " +
                                    (dir / "one").string() + " --quiet --threads 2");
  INFO(one.output);
  REQUIRE(one.exit_code == 0);
  const auto curve = std::filesystem::path("beta_90") / "seed_1" / "load_curve.csv";
  const std::string c1 = read_text(dir / "one" / curve);
  CHECK(c1.size() > 100);
  CHECK(read_text(dir / "sweep" / "point_01" / curve) == c1);
  // The other point is another run: its slit fraction changes the curve.
  CHECK(read_text(dir / "sweep" / "point_00" / curve) != c1);
}
