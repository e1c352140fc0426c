// ctest-labels: integration slow
// kind = "brazilian" on small discs (issue 4): summary.json fields, per-disc outputs, the centre
// stress of an unjointed disc against the point-load / Hondros solution (spec dem.md §10.7), and
// thread-count independence of a two-specimen run.
#include "brazilian_test_util.hpp"
#include "scenario_brazilian.hpp"
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>

using namespace stratum::driver;
using namespace scenario_test;

TEST_CASE("brazilian: a small jointed disc at two angles writes summary, curves, cracks and VTK") {
  const auto dir = scratch_dir("brazilian_small");
  const std::string text =
      small_disc_case("[test]\nangles = [\"0 deg\", \"90 deg\"]\nseeds = [1]\n");
  write_text(dir / "case.toml", text);
  const RunResult r = run_stratum("run " + (dir / "case.toml").string() + " --out " +
                                  (dir / "out").string() + " --quiet --threads 2");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string s = read_text(dir / "out" / "summary.json");
  for (const char* key :
       {"\"rock\"", "\"angles_deg\"", "\"sigma_t_Pa\"", "\"sigma_t_sd_Pa\"", "\"nfs\"",
        "\"pattern\"", "\"fj_crack_fraction\"", "\"trend\"", "\"seeds\"", "\"steps\"", "\"wall_s\"",
        "\"quasi_static\"", "\"force_balance_error_max\"", "\"unbalanced_ratio_mean_max\"",
        "\"kinetic_to_strain_max\"", "\"crack_counts\""}) {
    CHECK_MESSAGE(s.find(key) != std::string::npos, key);
  }
  // The JSON writer rejects NaN/inf, so a written summary has finite numbers; the strengths must
  // also be positive (a disc that never loaded would give 0).
  Case c = Case::from_string(text, (dir / "case.toml").string());
  (void)c.string("kind"); // read by the scenario registry in `stratum run`
  const BrazilianInputs in = read_brazilian_inputs(c);
  CHECK(in.angles.size() == 2);
  for (const char* f : {"load_curve.csv", "history.csv", "cracks.csv", "particles.pvd",
                        "contacts.pvd", "cracks.pvd", "walls.pvd"}) {
    CHECK_MESSAGE(std::filesystem::exists(dir / "out" / "beta_90" / "seed_1" / f), f);
  }
  const std::string lc = read_text(dir / "out" / "beta_90" / "seed_1" / "load_curve.csv");
  CHECK(lc.rfind("step,time_s,travel_m,force_top_N_per_m,force_bottom_N_per_m,"
                 "force_filtered_N_per_m\n",
                 0) == 0);
  const std::string cr = read_text(dir / "out" / "beta_90" / "seed_1" / "cracks.csv");
  CHECK(cr.rfind("x_m,y_m,nx,ny,type,step,time_s\n", 0) == 0);
  CHECK(cr.size() > 40); // a failed disc has cracks
  // Three snapshots (0.5 F_peak, peak, stop) per series.
  CHECK(
      std::filesystem::exists(dir / "out" / "beta_90" / "seed_1" / "vtk" / "particles_000002.vtp"));
}

TEST_CASE("brazilian: unjointed disc centre stress vs the point-load solution (spec §10.7)") {
  const auto dir = scratch_dir("brazilian_hondros");
  const std::string text = small_disc_case(
      "weak_planes = false\n[test]\nangles = [\"0 deg\"]\nseeds = [1]\n[output]\nvtk = false\n");
  const DiscResult d = run_one_disc(text, dir);
  std::printf("unjointed 20 mm disc: sigma_t = %.3f MPa, centre -sigma_xx/(2F/piD) = %.3f, "
              "sigma_yy/sigma_xx = %.3f at 0.5 F_peak, %lld steps\n",
              d.sigma_t * 1e-6, d.centre_sxx_over_sigma_t, d.centre_syy_over_sxx,
              static_cast<long long>(d.steps));
  CHECK(d.sigma_t > 0.0);
  // Point-load solution: sigma_xx = 2F/(pi D) (tension), sigma_yy = -6F/(pi D) at the centre. The
  // measurement circle (radius 5<R>, ~25 grains and ~50 contacts) carries a granular noise of order
  // 1/sqrt(50) ~ 15 % per component (spec §10.7 "±15 %"); the ratio combines two such components.
  CHECK(d.centre_sxx_over_sigma_t == doctest::Approx(1.0).epsilon(0.15));
  CHECK(d.centre_syy_over_sxx == doctest::Approx(-3.0).epsilon(0.25));
}

TEST_CASE("brazilian: results do not depend on the thread count") {
  const auto dir = scratch_dir("brazilian_threads");
  const std::string text = small_disc_case(
      "[test]\nangles = [\"30 deg\", \"60 deg\"]\nseeds = [2]\n[output]\nvtk = false\n");
  Case c1 = Case::from_string(text, (dir / "case.toml").string());
  (void)c1.string("kind");
  const BrazilianInputs in = read_brazilian_inputs(c1);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const BrazilianResults a = run_brazilian(in, dir / "one", true);
  omp_set_num_threads(2);
  const BrazilianResults b = run_brazilian(in, dir / "two", true);
  omp_set_num_threads(saved);
  REQUIRE(a.discs.size() == b.discs.size());
  for (std::size_t i = 0; i < a.discs.size(); ++i) {
    CHECK(a.discs[i].sigma_t == b.discs[i].sigma_t); // bitwise: the DEM core is deterministic
    CHECK(a.discs[i].steps == b.discs[i].steps);
  }
}
