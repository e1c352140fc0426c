// ctest-labels: integration
// `stratum calibrate` (issue 8) on tiny specimens: self-consistency of the E0, E90 and σ_t(90°)
// stages (phyllite evaluated, its parameters perturbed ×0.6 / ×1.5, calibrated back), a target out
// of reach at run time, and the bad-input checks (nothing written, exit 2). The four-stage version
// with the NFS curve on larger specimens is test_calibrate_slow.cpp.
//
// Specimens: 8 × 16 mm uniaxial (~470 grains) and a 10 mm disc (~290 grains) with the paper's
// grains. Such small specimens are noisy, but the self-consistency test compares the calibration
// with the same specimens (same seeds, same packings: genesis_modulus is fixed), so it tests the
// search and the stage coupling, not the specimen size.
#include "test_calibrate_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace scenario_test;
using namespace calibration_test;

namespace {

const char* kSpecimens = "[specimen]\nporosity_tolerance = 0.03\ngenesis_modulus = \"46 GPa\"\n"
                         "[uniaxial]\nwidth = \"8 mm\"\nheight = \"16 mm\"\n"
                         "[brazilian]\ndiameter = \"10 mm\"\n";

std::string run_args(const std::filesystem::path& toml, const std::filesystem::path& out,
                     const std::string& extra = "") {
  return "calibrate " + toml.string() + " --out " + out.string() + " --quiet --threads 2 " + extra;
}

} // namespace

TEST_CASE("calibrate: self-consistency of E0, E90 and sigma_t(90) from a perturbed phyllite") {
  const auto dir = scratch_dir("calibrate_self");
  // 1. What phyllite itself gives (--evaluate: one run of each measurement, no search). The target
  //    values here only say what to measure.
  write_text(
      dir / "evaluate.toml",
      std::string("[rock]\nname = \"phyllite\"\n[targets]\nE0 = \"20 GPa\"\nE90 = \"15 GPa\"\n"
                  "sigma_t_90 = \"5 MPa\"\n") +
          kSpecimens);
  const RunResult ev = run_stratum(run_args(dir / "evaluate.toml", dir / "ev", "--evaluate"));
  INFO(ev.output);
  REQUIRE(ev.exit_code == 0);
  const auto measured = read_targets(read_text(dir / "ev" / "summary.json"));
  REQUIRE(measured.size() == 3);

  // 2. Start from phyllite with Ē_c = E_c ×0.6, k̄_n = k̄_s ×1.5, σ̄_c = τ̄_c (and sd) ×1.5, and
  //    calibrate back to what it gave.
  const std::string perturbed =
      "[rock]\nname = \"phyllite\"\n"
      "[rock.particle]\neffective_modulus = \"27.6 GPa\"\n"
      "[rock.flat_joint]\neffective_modulus = \"27.6 GPa\"\ntensile_strength = \"67.5 MPa\"\n"
      "tensile_strength_sd = \"12 MPa\"\ncohesion = \"67.5 MPa\"\ncohesion_sd = \"12 MPa\"\n"
      "[rock.smooth_joint]\nnormal_stiffness = \"9000 GPa/m\"\nshear_stiffness = \"9000 GPa/m\"\n";
  write_text(dir / "self.toml",
             perturbed + "[targets]\nE0 = " + si(measured.at("E0").achieved, "Pa") +
                 "\nE90 = " + si(measured.at("E90").achieved, "Pa") + "\nsigma_t_90 = " +
                 si(measured.at("sigma_t_90").achieved, "Pa") + "\n" + kSpecimens);
  const RunResult r = run_stratum(run_args(dir / "self.toml", dir / "cal"));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  const std::string s = read_text(dir / "cal" / "summary.json");
  const auto got = read_targets(s);
  REQUIRE(got.size() == 3);
  for (const auto& [name, t] : got) {
    INFO(name);
    CHECK(t.met);
    CHECK(std::abs(t.rel_error) <= t.tolerance);
    CHECK(t.tolerance == doctest::Approx(0.02)); // the default on moduli and strength
  }
  // The parameters come back near phyllite's. E0 ∝ Ē_c (exponent 1), so the 2 % tolerance on E0
  // allows ~2 % on Ē_c, plus ~1 % from the SJ stiffness moving under it: 5 %. E90 responds to
  // k̄_n with d ln E90/d ln k̄_n ≈ 1 − E90/E0 ≈ 0.3, so 2 % on E90 is ~7 % on k̄_n, doubled for the
  // coupling to Ē_c: 15 %. σ_t is a peak of a few cracks on a 290-grain disc, a step function of
  // σ̄_c with ~3 % steps: 10 %.
  CHECK(read_number(s, "calibrated", "flat_joint.effective_modulus_Pa") ==
        doctest::Approx(46e9).epsilon(0.05));
  CHECK(read_number(s, "calibrated", "smooth_joint.normal_stiffness_Pa_per_m") ==
        doctest::Approx(6e12).epsilon(0.15));
  CHECK(read_number(s, "calibrated", "flat_joint.tensile_strength_Pa") ==
        doctest::Approx(45e6).epsilon(0.10));
  for (const char* f : {"calibrated_rock.toml", "report.md", "runs.csv", "resolved_targets.toml"})
    CHECK_MESSAGE(std::filesystem::exists(dir / "cal" / f), f);
  CHECK(s.find("\"runs\":") != std::string::npos);
  CHECK(s.find("\"wall_s\":") != std::string::npos);

  // 3. The calibrated rock is a ready rocks.toml entry: a uniaxial case naming it validates.
  write_text(dir / "ucs.toml",
             "kind = \"ucs\"\n[rock]\nname = \"phyllite_calibrated\"\nlibrary = \"" +
                 (dir / "cal" / "calibrated_rock.toml").string() + "\"\n");
  const RunResult chk = run_stratum("check " + (dir / "ucs.toml").string() + " --print-resolved");
  INFO(chk.output);
  CHECK(chk.exit_code == 0);
  CHECK(chk.output.find("effective_modulus") != std::string::npos);
}

TEST_CASE("calibrate: an E90 above what the joints can give says so, with the closest achieved") {
  const auto dir = scratch_dir("calibrate_unreachable");
  // Phyllite gives E90 ≈ 18 GPa on this specimen; with k̄_n bounded to ×2 (search.bound_factor)
  // 30 GPa is out of reach (the joints stiffer than ×2 would be needed, and even infinitely stiff
  // joints leave E90 below E0 ≈ 25 GPa).
  write_text(dir / "t.toml",
             std::string("[rock]\nname = \"phyllite\"\n[targets]\nE90 = \"30 GPa\"\n"
                         "[search]\nbound_factor = 2\nmax_runs = 4\n") +
                 kSpecimens);
  const RunResult r = run_stratum(run_args(dir / "t.toml", dir / "out"));
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("target E90 = 30 GPa cannot be met") != std::string::npos);
  CHECK(r.output.find("the closest achieved is") != std::string::npos);
  CHECK(r.output.find("smooth_joint.normal_stiffness = 1.2e+04 GPa/m") != std::string::npos);
  const auto got = read_targets(read_text(dir / "out" / "summary.json"));
  REQUIRE(got.count("E90"));
  CHECK_FALSE(got.at("E90").met);
  CHECK(got.at("E90").achieved < 30e9);
}

TEST_CASE("calibrate: contradictory targets, NFS > 1 and a zero budget are rejected up front") {
  const auto dir = scratch_dir("calibrate_bad");
  struct Bad {
    const char* name;
    std::string toml;
    const char* key;
    const char* reason;
  };
  const std::string rock = "[rock]\nname = \"phyllite\"\n";
  const Bad cases[] = {
      {"e90_above_e0", rock + "[targets]\nE0 = \"20 GPa\"\nE90 = \"25 GPa\"\n", "targets.E90",
       "cannot be met"},
      {"nfs_above_1",
       rock + "[targets.nfs]\nangles = [\"0 deg\", \"90 deg\"]\nvalues = [1.3, 1.0]\n",
       "targets.nfs.values", "> 1 cannot be met"},
      {"nfs_max_below_1",
       rock + "[targets.nfs]\nangles = [\"0 deg\", \"90 deg\"]\nvalues = [0.5, 0.8]\n",
       "targets.nfs.values", "cannot be met"},
      {"zero_budget", rock + "[targets]\nE0 = \"20 GPa\"\n[search]\nmax_runs = 0\n",
       "search.max_runs", "budget of zero runs cannot meet the targets E0"},
      {"zero_budget_nfs",
       rock + "[targets.nfs]\nangles = [\"0 deg\", \"90 deg\"]\nvalues = [0.5, 1.0]\n"
              "[search]\nmax_runs_nfs = 0\n",
       "search.max_runs_nfs", "budget of zero runs cannot meet the target nfs"},
      {"sigma_contradicts_nfs",
       rock + "[targets]\nsigma_t_90 = \"9 MPa\"\n[targets.nfs]\nangles = [\"0 deg\", \"90 deg\"]\n"
              "strengths = [\"5 MPa\", \"10 MPa\"]\n",
       "targets.sigma_t_90", "contradicts"},
      {"no_target", rock, "targets", "no target"},
      {"negative_modulus", rock + "[targets]\nE0 = \"-20 GPa\"\n", "targets.E0", "> 0"},
  };
  for (const auto& b : cases) {
    INFO(b.name);
    write_text(dir / (std::string(b.name) + ".toml"), b.toml);
    const auto out = dir / (std::string(b.name) + "_out");
    const RunResult r = run_stratum(run_args(dir / (std::string(b.name) + ".toml"), out));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(b.key) != std::string::npos);
    CHECK(r.output.find(b.reason) != std::string::npos);
    CHECK(r.output.find(std::string(b.name) + ".toml") != std::string::npos); // names the file
    CHECK_FALSE(std::filesystem::exists(out));                                // nothing written
  }
}
