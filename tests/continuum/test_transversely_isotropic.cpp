// ctest-labels: model
// TI plane-strain elasticity (spec §2): the rotated stiffness table of spec §2.4, its rotation
// invariants for all theta, eq. (Z), the acoustic-tensor maximum of spec §1.8, and rejection of
// inadmissible constants (spec §2.5) with the failed condition named.
#include <doctest/doctest.h>

#include "stratum/continuum/parameter_check.hpp"
#include "stratum/continuum/transversely_isotropic.hpp"

#include <cmath>
#include <numbers>
#include <string>

using namespace stratum::continuum;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kGPa = 1e9;
} // namespace

TEST_CASE("plane-strain local compliance of Table 6 matches spec §2.3") {
  const TransverselyIsotropicElastic law(TransverselyIsotropicConstants::table6(0.0));
  const auto& b = law.local_compliance();
  // Spec §2.3 quotes 5 significant digits (1/GPa): allow half a unit of the last digit (5e-7).
  CHECK(std::fabs(b[0] * kGPa - 0.031605) < 5e-7);
  CHECK(std::fabs(b[1] * kGPa + 0.022284) < 5e-7);
  CHECK(std::fabs(b[4] * kGPa - 0.043271) < 5e-7);
  CHECK(std::fabs(b[8] * kGPa - 0.145138) < 5e-7);
}

TEST_CASE("rotated stiffness reproduces the table of spec §2.4") {
  struct Row {
    double theta, c11, c12, c22, c16, c26, c66;
  };
  const Row rows[] = {{0, 49.679, 25.583, 36.285, 0, 0, 6.890},
                      {15, 48.329, 26.036, 36.730, 2.458, 0.891, 7.342},
                      {30, 44.973, 26.940, 38.276, 3.683, 2.116, 8.247},
                      {45, 41.172, 27.392, 41.172, 3.348, 3.348, 8.699},
                      {90, 36.285, 25.583, 49.679, 0, 0, 6.890}};
  double worst = 0.0;
  for (const auto& r : rows) {
    const TransverselyIsotropicElastic law(TransverselyIsotropicConstants::table6(r.theta * kDeg));
    const auto& c = law.stiffness();
    const double got[6] = {c[0], c[1], c[4], c[2], c[5], c[8]};
    const double want[6] = {r.c11, r.c12, r.c22, r.c16, r.c26, r.c66};
    for (int k = 0; k < 6; ++k) {
      const double err = std::fabs(got[k] / kGPa - want[k]);
      worst = std::fmax(worst, err);
      // The tolerance: the table is printed to 1e-3 GPa.
      CHECK(err < 1e-3);
    }
    // C is symmetric (the operator of spec §1.4 must be).
    CHECK(c[1] == c[3]);
    CHECK(c[2] == c[6]);
    CHECK(c[5] == c[7]);
  }
  MESSAGE("max |C_ij - table| over spec §2.4 = " << worst << " GPa");
}

TEST_CASE("rotation invariants hold for every bedding angle") {
  const TransverselyIsotropicElastic ref(TransverselyIsotropicConstants::table6(0.0));
  const auto& c0 = ref.stiffness();
  const auto& a0 = ref.compliance();
  const double i1 = c0[0] + c0[4] + 2 * c0[1], i2 = c0[8] - c0[1];
  const double j1 = a0[0] + a0[4] + 2 * a0[1], j2 = a0[8] - 4 * a0[1];
  double worst = 0.0;
  for (int deg = -180; deg <= 180; deg += 5) {
    const TransverselyIsotropicElastic law(TransverselyIsotropicConstants::table6(deg * kDeg));
    const auto& c = law.stiffness();
    const auto& a = law.compliance();
    const double e[4] = {(c[0] + c[4] + 2 * c[1] - i1) / i1, (c[8] - c[1] - i2) / std::fabs(i2),
                         (a[0] + a[4] + 2 * a[1] - j1) / j1, (a[8] - 4 * a[1] - j2) / j2};
    for (double v : e) {
      worst = std::fmax(worst, std::fabs(v));
      // Round-off of a few 3x3 products and one inversion: 1e-12 relative is ~1e4 ulps.
      CHECK(std::fabs(v) < 1e-12);
    }
    // C and S are inverse at every angle.
    const auto id = multiply3(c, a);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        CHECK(std::fabs(id[3 * i + j] - (i == j ? 1.0 : 0.0)) < 1e-12);
      }
    }
    // theta and theta + 180 deg are the same material.
    const TransverselyIsotropicElastic flip(
        TransverselyIsotropicConstants::table6((deg + 180) * kDeg));
    for (int k = 0; k < 9; ++k) {
      CHECK(std::fabs(flip.stiffness()[k] - c[k]) < 1e-6 * i1);
    }
  }
  MESSAGE("max relative drift of the four rotation invariants = " << worst);
}

TEST_CASE("eq. (Z) gives s_zz = nu s_ss + (E nu'/E') s_nn in any frame") {
  const auto k = TransverselyIsotropicConstants::table6(30 * kDeg);
  const TransverselyIsotropicElastic law(k);
  // A stress purely along the layers and one purely normal to them.
  const double c = std::cos(30 * kDeg), s = std::sin(30 * kDeg);
  const auto& z = law.szz_coefficients();
  const double along = z[0] * c * c + z[1] * s * s + z[2] * c * s;  // s_ss = 1
  const double normal = z[0] * s * s + z[1] * c * c - z[2] * c * s; // s_nn = 1
  CHECK(along == doctest::Approx(0.31).epsilon(1e-12));
  CHECK(normal == doctest::Approx(28.6 * 0.33 / 19.4).epsilon(1e-12));
}

TEST_CASE("acoustic-tensor maximum is the rotation-invariant 49.68 GPa of spec §1.8") {
  for (int deg : {0, 15, 30, 45, 60, 75, 90}) {
    const TransverselyIsotropicElastic law(TransverselyIsotropicConstants::table6(deg * kDeg));
    // Spec §1.8 quotes 49.68 GPa; the 0.05 deg direction scan resolves it to < 1e-6 relative.
    CHECK(std::fabs(law.max_p_wave_modulus() / kGPa - 49.679) < 2e-3);
    CHECK(std::fabs(law.min_s_wave_modulus() / kGPa - 6.89) < 2e-3);
  }
}

TEST_CASE("inadmissible TI constants are rejected naming the failed condition") {
  auto expect_error = [](TransverselyIsotropicConstants k, const std::string& needle) {
    try {
      TransverselyIsotropicElastic law(k);
      FAIL("accepted inadmissible constants; expected: " << needle);
    } catch (const InvalidParameter& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK(what.find(needle) != std::string::npos);
    }
  };
  auto k = TransverselyIsotropicConstants::table6(0.0);
  auto bad = k;
  bad.young_in_plane = -1e9;
  expect_error(bad, "young_in_plane (E0) = -1000000000: must be > 0");
  bad = k;
  bad.young_normal = 0.0;
  expect_error(bad, "young_normal (E90) = 0: must be > 0");
  bad = k;
  bad.shear_normal = -6.89e9;
  expect_error(bad, "shear_normal (G90)");
  bad = k;
  bad.poisson_in_plane = 1.0;
  expect_error(bad, "-1 < nu0 < 1");
  bad = k;
  bad.poisson_normal = 0.49; // bound is 0.484 for Table 6 (spec §2.5)
  expect_error(bad, "1 - nu0 - 2 nu90^2 E0/E90 > 0 fails");
  bad = k;
  bad.young_normal = std::nan("");
  expect_error(bad, "must be a finite number");
  // Table 6 itself is admissible (spec §2.5: condition (5) = 0.369).
  CHECK_NOTHROW(TransverselyIsotropicElastic{k});
  CHECK(admissibility_warnings(k).empty());
  bad = k;
  bad.young_normal = 2.0e9;
  bad.poisson_normal = 0.05;
  CHECK(admissibility_warnings(bad).size() >= 1); // E/E' = 14.3 > 10
}
