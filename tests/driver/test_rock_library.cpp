// ctest-labels: unit
// The rock library (cases/rocks.toml): every rock of [P] Table 5 reads into the DEM structs with
// the paper's values, per-case overrides replace library values, and the lab targets are read.
#include "rock_library.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace stratum::driver;

namespace {
RockDefinition read(const std::string& text) {
  Case c = Case::from_string(text, "test.toml");
  RockDefinition r = read_rock(c);
  c.finish();
  return r;
}
constexpr double kRad = std::numbers::pi / 180.0;
} // namespace

TEST_CASE("rock library: Table 5 values arrive in SI in the DEM structs") {
  const RockDefinition ph = read("[rock]\nname = \"phyllite\"\n");
  CHECK(ph.flat_joint.effective_modulus == doctest::Approx(46e9));
  CHECK(ph.installation.tensile_strength_mean == doctest::Approx(45e6));
  CHECK(ph.installation.tensile_strength_sd == doctest::Approx(8e6));
  CHECK(ph.smooth_joint.normal_stiffness == doctest::Approx(6000e9)); // 6000 GPa/m
  CHECK(ph.smooth_joint.cohesion == doctest::Approx(30e6));
  CHECK(ph.smooth_joint.tensile_strength == doctest::Approx(5e6));
  CHECK(ph.lab.e0.value() == doctest::Approx(28.6e9));
  CHECK(ph.lab.trend == "III");
  const RockDefinition sl = read("[rock]\nname = \"slate\"\n");
  CHECK(sl.installation.gap_ratio == doctest::Approx(0.1));
  CHECK(sl.installation.slit_fraction == doctest::Approx(0.3));
  CHECK(sl.lab.table1_strengths.size() == 7);
  const RockDefinition sh = read("[rock]\nname = \"boryeong_shale\"\n");
  CHECK(sh.smooth_joint.friction_angle == doctest::Approx(18 * kRad));
  const RockDefinition b = read("[rock]\nname = \"basic\"\n");
  CHECK(b.smooth_joint.normal_stiffness == doctest::Approx(1e14));
  CHECK(b.joint_spacing == doctest::Approx(5e-3));
  CHECK_FALSE(b.lab.e0.has_value());
}

TEST_CASE("rock library: case overrides win, unknown override keys are rejected") {
  const RockDefinition b =
      read("[rock]\nname = \"basic\"\n[rock.smooth_joint]\ncohesion = \"20 MPa\"\n");
  CHECK(b.smooth_joint.cohesion == doctest::Approx(20e6));
  CHECK(b.smooth_joint.tensile_strength == doctest::Approx(50e6)); // untouched
  Case c = Case::from_string(
      "[rock]\nname = \"basic\"\n[rock.smooth_joint]\ncohesoin = \"20 MPa\"\n", "test.toml");
  (void)read_rock(c);
  CHECK_THROWS_AS(c.finish(), CaseError);
  Case m = Case::from_string("[rock]\nname = \"marble\"\n", "test.toml");
  CHECK_THROWS_WITH_AS(read_rock(m), doctest::Contains("no rock \"marble\""), CaseError);
}
