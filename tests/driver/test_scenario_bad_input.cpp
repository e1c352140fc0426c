// ctest-labels: integration
// Bad input of the calibration scenarios (issue 4 "Bad input"): a missing rock, an unknown key, a
// negative strength, beta outside [0, 90] deg, an inconsistent unit, and a bad sweep value each
// give a clear error naming the key and write nothing (no output directory).
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <vector>

using namespace scenario_test;

namespace {

// Runs the case text and checks: non-zero exit, every `expected` fragment in the message, and no
// output directory.
void expect_rejected(const std::string& name, const std::string& text,
                     const std::vector<std::string>& expected) {
  const auto dir = scratch_dir("bad_" + name);
  write_text(dir / "case.toml", text);
  const auto out = dir / "out";
  const RunResult r = run_stratum("run " + (dir / "case.toml").string() + " --out " + out.string());
  INFO(name << ": " << r.output);
  CHECK(r.exit_code != 0);
  for (const auto& e : expected)
    CHECK_MESSAGE(r.output.find(e) != std::string::npos, e);
  CHECK_FALSE(std::filesystem::exists(out));
}

} // namespace

TEST_CASE("brazilian: bad input is rejected before anything is written") {
  expect_rejected("missing_rock",
                  small_disc_case("").replace(small_disc_case("").find("basic"), 5, "granite"),
                  {"rock.name", "granite", "no rock"});
  expect_rejected("unknown_key", small_disc_case("[test]\nangels = [\"0 deg\"]\n"),
                  {"test.angels", "unknown"});
  expect_rejected("negative_strength",
                  small_disc_case("[rock.flat_joint]\ntensile_strength = \"-5 MPa\"\n"),
                  {"rock.flat_joint.tensile_strength", "-5 MPa", "> 0"});
  expect_rejected("beta_outside", small_disc_case("[test]\nangles = [\"0 deg\", \"95 deg\"]\n"),
                  {"test.angles", "95"});
  expect_rejected(
      "inconsistent_unit",
      "kind = \"brazilian\"\n[rock]\nname = \"basic\"\n[specimen]\ndiameter = \"50 MPa\"\n",
      {"specimen.diameter", "MPa"});
  expect_rejected("negative_sj_cohesion",
                  small_disc_case("[rock.smooth_joint]\ncohesion = \"-1 MPa\"\n"),
                  {"rock.smooth_joint.cohesion"});
}

TEST_CASE("ucs and sweep: bad input is rejected before anything is written") {
  expect_rejected("ucs_beta",
                  "kind = \"ucs\"\n[rock]\nname = \"slate\"\n[test]\nangles = [\"-5 deg\"]\n",
                  {"test.angles"});
  // A sweep point with a bad value: the error names the key it sets.
  const auto dir = scratch_dir("bad_sweep_base");
  write_text(dir / "base.toml", small_disc_case(""));
  expect_rejected(
      "sweep_value",
      "kind = \"sweep\"\nbase = \"" + (dir / "base.toml").string() +
          "\"\n[sweep]\nparameter = \"rock.flat_joint.slit_fraction\"\nvalues = [0.1, 1.5]\n",
      {"rock.flat_joint.slit_fraction", "1.5"});
  expect_rejected("sweep_no_base",
                  "kind = \"sweep\"\nbase = \"/nonexistent/base.toml\"\n[sweep]\n"
                  "parameter = \"a\"\nvalues = [1]\n",
                  {"base", "does not exist"});
}

TEST_CASE("platen speed control: bad input is rejected before anything is written") {
  // Every message names the case file, the key, the value and the reason.
  expect_rejected("speed_control_unknown",
                  small_disc_case("[loading]\nplaten_speed_control = \"fast\"\n"),
                  {"case.toml", "loading.platen_speed_control", "fast", "constant", "adaptive"});
  expect_rejected("speed_max_below_v",
                  small_disc_case("[loading]\nplaten_speed_control = \"adaptive\"\n"
                                  "platen_velocity = \"0.05 m/s\"\n"
                                  "platen_velocity_max = \"0.02 m/s\"\n"),
                  {"case.toml", "loading.platen_velocity_max", "0.02 m/s", "0.05"});
  expect_rejected("speed_max_unit",
                  small_disc_case("[loading]\nplaten_speed_control = \"adaptive\"\n"
                                  "platen_velocity_max = \"0.5 MPa\"\n"),
                  {"case.toml", "loading.platen_velocity_max", "MPa"});
  expect_rejected("speed_max_without_adaptive",
                  small_disc_case("[loading]\nplaten_velocity_max = \"0.5 m/s\"\n"),
                  {"case.toml", "loading.platen_velocity_max", "adaptive"});
  expect_rejected("ucs_speed_control",
                  "kind = \"ucs\"\n[rock]\nname = \"slate\"\n[loading]\n"
                  "platen_speed_control = \"Adaptive\"\n",
                  {"case.toml", "loading.platen_speed_control", "Adaptive"});
}

TEST_CASE("a genesis target the packing cannot reach is reported with the case's key and file") {
  // The dem library names its own parameter (genesis.porosity); the user's case sets
  // specimen.porosity (a disc) or dem.porosity (the tunnel's DEM region), so the message names
  // that key, where it is set, its value and the reason. Runs the case text and checks: non-zero
  // exit, `expected` in the message, no library name.
  auto expect_error = [](const std::string& name, const std::string& text,
                         const std::string& expected) {
    const auto dir = scratch_dir("genesis_target_" + name);
    write_text(dir / "case.toml", text);
    const RunResult r = run_stratum("run " + (dir / "case.toml").string() + " --out " +
                                    (dir / "out").string() + " --quiet");
    INFO(name << ": " << r.output);
    CHECK(r.exit_code != 0);
    CHECK_MESSAGE(r.output.find(expected) != std::string::npos, expected);
    CHECK(r.output.find("genesis.porosity") == std::string::npos);
  };
  // 0.11 lies below what a frictionless random packing reaches (it jams near 0.165-0.17).
  expect_error("disc",
               "kind = \"brazilian\"\n[rock]\nname = \"basic\"\n"
               "[specimen]\ndiameter = \"12 mm\"\nporosity = 0.11\nporosity_tolerance = 0.01\n"
               "[test]\nangles = [\"90 deg\"]\nseeds = [1]\n[output]\nvtk = false\n",
               "case.toml:6: specimen.porosity = 0.11: cannot be reached");
  // Millimetre grains in a 40 mm disc (~200 grains): the default 0.16 is out of reach too, and the
  // message says that it is the default.
  expect_error("disc_default",
               "kind = \"brazilian\"\n[rock]\nname = \"basic\"\n"
               "[specimen]\ndiameter = \"40 mm\"\nmin_radius = \"1 mm\"\n"
               "[test]\nangles = [\"90 deg\"]\nseeds = [1]\n[output]\nvtk = false\n",
               "case.toml: specimen.porosity = 0.16 (the default): cannot be reached");
  // Half-metre grains in a 12 m region: ~80 grains, whose wall porosity keeps the packing above
  // the target.
  expect_error("tunnel",
               "kind = \"tunnel\"\n[rock]\nname = \"phyllite\"\n"
               "[dem]\nregion_size = \"12 m\"\nmin_radius = \"0.5 m\"\nporosity = 0.16\n"
               "[grid]\nsize = \"16 m\"\nradial_zones = 8\ngrading = 4\nsegment_length = \"1 m\"\n"
               "[tunnel]\ndiameter = \"1.2 m\"\n[output]\nvtk = false\n",
               "case.toml:7: dem.porosity = 0.16: cannot be reached");
  // Grains too large for the region: refused before the genesis, naming the grain size.
  expect_error("tunnel_few",
               "kind = \"tunnel\"\n[rock]\nname = \"phyllite\"\n"
               "[dem]\nregion_size = \"4 m\"\nmin_radius = \"0.5 m\"\n"
               "[grid]\nsize = \"16 m\"\n[tunnel]\ndiameter = \"1.2 m\"\n",
               "dem.min_radius = 0.5 m: the DEM region");
}
