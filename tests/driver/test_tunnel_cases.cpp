// ctest-labels: slow verification
// The full default-resolution tunnel cases (issue 6 verification item 5 and the performance
// target): the default case (theta = 45 deg, lambda = 1) from genesis to final equilibrium within
// 10 min; at lambda = 1 the damaged zone's principal axis within 15 deg of the layer normal for
// theta = 0, 45, 90 (paper §6.2). Each case takes ~1-2 min on 2 loaded cores.
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <iostream>
#include <string>

using namespace scenario_test;

namespace {
double json_number(const std::string& s, const std::string& key) {
  const auto p = s.find("\"" + key + "\"");
  REQUIRE_MESSAGE(p != std::string::npos, key);
  return std::stod(s.substr(s.find(':', p) + 1));
}
// Smallest angle between two axes (directions modulo 180 deg) [deg].
double axis_difference(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 180.0);
  return std::min(d, 180.0 - d);
}
} // namespace

TEST_CASE("tunnel cases at lambda = 1: damage normal to the layers; default case under 10 min") {
  for (int theta : {45, 0, 90}) {
    const auto dir = scratch_dir("tunnel_theta" + std::to_string(theta));
    const std::string name = "theta" + std::to_string(theta) + "_lambda1.toml";
    const RunResult r = run_stratum("run " + std::string(STRATUM_SOURCE_DIR) + "/cases/tunnel/" +
                                    name + " --out " + (dir / "out").string() + " --quiet");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const std::string s = read_text(dir / "out" / "summary.json");
    const double orientation = json_number(s, "damage_orientation_deg");
    const double normal = theta + 90.0;
    const double diff = axis_difference(orientation, normal);
    std::cout << "tunnel theta = " << theta << " deg: damage axis " << orientation
              << " deg, layer normal " << normal << " deg, difference " << diff << " deg, wall "
              << json_number(s, "wall_s") << " s\n";
    // Issue 6 step 3: installation cracks ~0 (bonds at the in-situ stress; measured 0.1-0.3 % of
    // the bonds, against 3.3 % with bonds at the seating stress).
    const double bonds = json_number(s, "n_flat_joints") + json_number(s, "n_smooth_joints");
    std::cout << "  installation cracks " << json_number(s, "install_cracks") << " of " << bonds
              << " bonds, cracks after excavation " << json_number(s, "n_cracks_after_excavation")
              << "\n";
    CHECK(json_number(s, "install_cracks") < 0.01 * bonds);
    // Issue 6 item 5: within 15 deg of the layer normal.
    CHECK(diff < 15.0);
    if (theta == 45) // issue 6 performance target: < 10 min
      CHECK(json_number(s, "wall_s") < 600.0);
  }
}
