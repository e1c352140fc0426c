// ctest-labels: integration slow
// Issue 8 acceptance 1, the full version: phyllite's E0, E90, σ_t(90°) and NFS curve measured on
// the specimens of cases/calibration/phyllite_reference.toml (--evaluate), then
// cases/calibration/phyllite_self.toml (phyllite perturbed ×0.6 / ×1.5) calibrated back to those
// values through all four stages: every target met within the default tolerances (2 % on the
// moduli and σ_t, RMS NFS 0.05). The targets are measured here rather than read from the case
// file, so a change of the DEM core cannot leave them stale. ~20-40 min on 2 busy cores.
#include "test_calibrate_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace scenario_test;
using namespace calibration_test;

TEST_CASE("calibrate: phyllite self-consistency through all four stages") {
  const auto dir = scratch_dir("calibrate_self_full");
  const std::string cases = std::string(STRATUM_SOURCE_DIR) + "/cases/calibration/";
  const RunResult ev =
      run_stratum("calibrate " + cases + "phyllite_reference.toml --evaluate --quiet --threads 2 " +
                  "--out " + (dir / "ref").string());
  INFO(ev.output);
  REQUIRE(ev.exit_code == 0);
  const std::string ref = read_text(dir / "ref" / "summary.json");
  const auto m = read_targets(ref);
  REQUIRE(m.size() == 4);
  const std::string nfs = read_array_text(ref, "nfs", "achieved");
  const std::string sets = " --set 'targets.E0=" + si(m.at("E0").achieved, "Pa") + "'" +
                           " --set 'targets.E90=" + si(m.at("E90").achieved, "Pa") + "'" +
                           " --set 'targets.sigma_t_90=" + si(m.at("sigma_t_90").achieved, "Pa") +
                           "'" + " --set 'targets.nfs.values=" + nfs + "'";
  const RunResult r = run_stratum("calibrate " + cases + "phyllite_self.toml --quiet --threads 2 " +
                                  "--out " + (dir / "cal").string() + sets);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  const std::string s = read_text(dir / "cal" / "summary.json");
  const auto got = read_targets(s);
  REQUIRE(got.size() == 4);
  for (const auto& [name, t] : got) {
    INFO(name << ": achieved " << t.achieved << ", error " << t.rel_error);
    CHECK(t.met);
    CHECK(std::abs(t.rel_error) <= t.tolerance);
  }
  // Ē_c comes back within 5 % (E0 ∝ Ē_c: 2 % tolerance plus ~1 % coupling to k̄_n and the strengths,
  // with margin); the other parameters are only weakly identified by their targets (the NFS RMS
  // tolerance of 0.05 leaves a range of SJ strengths), so they are reported, not asserted.
  CHECK(read_number(s, "calibrated", "flat_joint.effective_modulus_Pa") ==
        doctest::Approx(46e9).epsilon(0.05));
  MESSAGE(read_text(dir / "cal" / "report.md"));
}
