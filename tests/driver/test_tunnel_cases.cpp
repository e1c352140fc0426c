// ctest-labels: slow verification
// The full default-resolution tunnel cases (issue 6 verification item 5 and the performance
// target; paper §6.2-6.3): the default case (theta = 45 deg, lambda = 1) from genesis to final
// equilibrium within 10 min; at lambda = 1 the damaged zone's principal axis within 15 deg of the
// layer normal for theta = 0, 45, 90; homogeneous rock at lambda = 0.5 and 2 damaged along the
// minor principal stress direction; layered rock (theta = 45) at lambda != 1 between the two.
// Seven cases of 3-7 min of CPU each (docs/tunnel_validation.md §9: a 5 m tunnel in a 12 m
// region, Table 5's joint stiffness, vessel genesis, bonds calmed; layered rock bonds its matrix at
// the mean stress and its joints at the in-situ stress, §17). With the former 3 m tunnel in 10 m
// (§6.3, §7) homogeneous rock broke 4-22 times and missed; before the installation study (scaled
// joints, box packing, §2) theta = 0 and 90 deg missed the 15 deg with a few tens of cracks at
// lambda = 1.
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <iostream>
#include <string>

using namespace scenario_test;

namespace {
// Smallest angle between two axes (directions modulo 180 deg) [deg].
double axis_difference(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 180.0);
  return std::min(d, 180.0 - d);
}
// How far axis x lies outside the shorter arc between axes a and b (0 inside) [deg]: inside,
// d(x, a) + d(x, b) = d(a, b); a distance e beyond an end adds 2 e.
double outside_arc(double x, double a, double b) {
  return 0.5 * (axis_difference(x, a) + axis_difference(x, b) - axis_difference(a, b));
}
struct CaseResult {
  double orientation = 0.0, wall_s = 0.0;
};
CaseResult run_case(const std::string& name) {
  const auto dir = scratch_dir("tunnel_" + name);
  const RunResult r = run_stratum("run " + std::string(STRATUM_SOURCE_DIR) + "/cases/tunnel/" +
                                  name + ".toml --out " + (dir / "out").string() + " --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string s = read_text(dir / "out" / "summary.json");
  // Issue 6 step 3: installation cracks ~0. Layered rock (stress.bonding = "matrix_first",
  // docs/tunnel_validation.md §17): 0 at lambda = 1, 14 and 13 of 5,350 smooth joints (0.26 %) at
  // lambda = 0.5 and 2, against 11-18 and 181-184 (3.4 %) with every bond installed at the in-situ
  // stress (§9); so under 1 % of the joints, which the former procedure missed at lambda != 1.
  // Homogeneous rock ("in_situ"): 0 of 60,000 bonds (§9); under 0.1 % of them. Also printed by
  // stage: bond_step tells the servo loading from the hold after the bonding.
  const double bonds = json_number(s, "n_flat_joints") + json_number(s, "n_smooth_joints");
  const double joints = json_number(s, "n_smooth_joints");
  std::cout << name << ": damage axis " << json_number(s, "damage_orientation_deg")
            << " deg, installation cracks " << json_number(s, "install_cracks") << " of " << bonds
            << " bonds, " << joints << " of them smooth joints ("
            << json_number(s, "install_cracks_before_bonding")
            << " before bonding), cracks after excavation "
            << json_number(s, "n_cracks_after_excavation") << ", wall " << json_number(s, "wall_s")
            << " s\n";
  if (joints > 0.0)
    CHECK(json_number(s, "install_cracks") < 0.01 * joints);
  else
    CHECK(json_number(s, "install_cracks") < 0.001 * bonds);
  // An axis needs a damaged zone: §5 measured bootstrap spreads of 18-42 deg for the 24-25
  // scattered cracks of theta = 0, 90 and 4-9 deg for zones of 100+, so fewer than 30 do not show
  // an axis (measured §6.3: homogeneous rock at lambda = 0.5 broke 4 times around the former 3 m
  // tunnel; §9: 35 and 31 times at lambda = 0.5 and 2 around the 5 m tunnel).
  CHECK(json_number(s, "n_cracks_after_excavation") >= 30);
  return {json_number(s, "damage_orientation_deg"), json_number(s, "wall_s")};
}
} // namespace

TEST_CASE("tunnel cases at lambda = 1: damage normal to the layers; default case under 10 min") {
  for (int theta : {45, 0, 90}) {
    const CaseResult r = run_case("theta" + std::to_string(theta) + "_lambda1");
    const double normal = theta + 90.0;
    const double diff = axis_difference(r.orientation, normal);
    std::cout << "  layer normal " << normal << " deg, difference " << diff << " deg\n";
    // Issue 6 item 5: within 15 deg of the layer normal.
    CHECK(diff < 15.0);
    if (theta == 45) // issue 6 performance target: < 10 min
      CHECK(r.wall_s < 600.0);
  }
}

// Paper §6.3: sigma_x = 15, sigma_y = 30 MPa at lambda = 0.5 (minor principal stress along x,
// 0 deg); sigma_x = 30, sigma_y = 15 MPa at lambda = 2 (along y, 90 deg).
TEST_CASE("tunnel cases at lambda != 1: homogeneous along sigma_min, layered in between") {
  for (const char* lambda : {"0.5", "2"}) {
    const double minor = std::string(lambda) == "0.5" ? 0.0 : 90.0;
    const CaseResult h = run_case(std::string("homogeneous_lambda") + lambda);
    const double dh = axis_difference(h.orientation, minor);
    std::cout << "  minor principal stress " << minor << " deg, difference " << dh << " deg\n";
    // Issue 6 item 5, the same 15 deg as at lambda = 1 (the estimator's scatter over seeds).
    CHECK(dh < 15.0);
    const CaseResult l = run_case(std::string("theta45_lambda") + lambda);
    const double out = outside_arc(l.orientation, 135.0, minor);
    std::cout << "  between the layer normal 135 deg and " << minor << " deg: outside by " << out
              << " deg\n";
    // "Between the two": on the arc from the layer normal to sigma_min, same 15 deg allowance.
    CHECK(out < 15.0);
  }
}
