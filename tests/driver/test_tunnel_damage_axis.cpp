// ctest-labels: unit
// The damaged-zone axis and its bootstrap spread (tools/stratum/tunnel_damage_axis.hpp): two lobes
// of cracks along a known direction give that axis and a small spread; a handful of scattered
// cracks gives a large spread, so a single-seed axis from them is flagged as no measurement.
#include "tunnel_damage_axis.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

using stratum::driver::axis_spread_deg;
using stratum::driver::principal_axis_deg;

namespace {
// n cracks in two lobes along the direction `deg` (radius 1.5-3 m from the tunnel centre, angular
// scatter +-`scatter_deg` about the lobe axis), or uniform in angle when scatter_deg >= 180.
std::vector<std::array<double, 2>> lobes(int n, double deg, double scatter_deg, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> r(1.5, 3.0), u(-1.0, 1.0);
  std::vector<std::array<double, 2>> p;
  for (int k = 0; k < n; ++k) {
    const double phi = (deg + scatter_deg * u(rng) + (k % 2) * 180.0) * std::numbers::pi / 180.0;
    const double rr = r(rng);
    p.push_back({rr * std::cos(phi), rr * std::sin(phi)});
  }
  return p;
}
} // namespace

TEST_CASE("tunnel damage axis: lobes along a direction") {
  for (double deg : {0.0, 45.0, 100.0, 170.0}) {
    const auto p = lobes(200, deg, 20.0, 7);
    const double a = principal_axis_deg(p);
    // 200 cracks scattered +-20 deg: the sample axis within 5 deg of the lobes' (the mean of a
    // +-20 deg uniform scatter over 200 cracks has a standard error of ~1 deg).
    CHECK(std::abs(std::fmod(a - deg + 270.0, 180.0) - 90.0) < 5.0);
    CHECK(a >= 0.0);
    CHECK(a < 180.0);
    // The spread of a well-defined zone: a few degrees (measured 1.4 deg here, 4 deg for the
    // 100-216-crack zones of the tunnel cases).
    MESSAGE("lobes at " << deg << " deg: spread " << axis_spread_deg(p));
    CHECK(axis_spread_deg(p) < 5.0);
  }
}

TEST_CASE("tunnel damage axis: few scattered cracks have a large spread") {
  // 25 cracks uniform in angle (the θ = 0°, λ = 1 case has 24-26 cracks): no zone. The spread
  // must say so: > 15 deg, the item-5 tolerance (measured 48 deg for this set).
  const auto p = lobes(25, 0.0, 180.0, 3);
  MESSAGE("spread of 25 scattered cracks: " << axis_spread_deg(p) << " deg");
  CHECK(axis_spread_deg(p) > 15.0);
  // Deterministic (fixed seed).
  CHECK(axis_spread_deg(p) == axis_spread_deg(p));
  // Fewer than 3 cracks: no axis, no spread.
  const std::vector<std::array<double, 2>> two = {{{1.0, 0.0}}, {{0.0, 1.0}}};
  CHECK(std::isnan(principal_axis_deg(two)));
  CHECK(std::isnan(axis_spread_deg(two)));
}
