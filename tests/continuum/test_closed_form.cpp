// ctest-labels: unit verification
// Closed forms of spec §3: Kirsch checks of §3.1, the Lekhnitskii roots and the reference table of
// §3.2 (Table 6, plane strain), the orthotropic SCF closed form, the isotropic limit against Kirsch
// and the exact x <-> y mirror identity.
#include <doctest/doctest.h>

#include "stratum/continuum/closed_form.hpp"

#include <cmath>
#include <numbers>

using namespace stratum::continuum;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMPa = 1e6;

struct Extremes {
  double min_stt, min_stt_deg, max_stt, max_stt_deg, min_ur, min_ur_deg, max_ur, max_ur_deg;
};

// Wall extremes over the 5 deg samples the spec's table was built from (a finer scan finds e.g. the
// least compressive lambda = 1, theta = 0 value -36.94 MPa between 45 and 50 deg, not at 45).
Extremes wall_extremes(const LekhnitskiiHole& h, double a) {
  Extremes e{1e300, 0, -1e300, 0, 1e300, 0, -1e300, 0};
  for (int k = 0; k < 72; ++k) {
    const double deg = 5.0 * k;
    const double stt = h.wall_hoop_stress(deg * kDeg) / kMPa;
    const double ur = h.wall_radial_displacement(deg * kDeg) / a * 1e3; // mm per m of radius
    if (stt < e.min_stt)
      e.min_stt = stt, e.min_stt_deg = deg;
    if (stt > e.max_stt)
      e.max_stt = stt, e.max_stt_deg = deg;
    if (ur < e.min_ur)
      e.min_ur = ur, e.min_ur_deg = deg;
    if (ur > e.max_ur)
      e.max_ur = ur, e.max_ur_deg = deg;
  }
  return e;
}

double angle_gap(double a, double b) { // distance of angles mod 180 deg [deg]
  double d = std::fmod(std::fabs(a - b), 180.0);
  return std::fmin(d, 180.0 - d);
}
} // namespace

TEST_CASE("Kirsch: spec §3.1 checks") {
  const double a = 2.0, g = 10e9, nu = 0.25;
  // Hydrostatic compression p0: s_tt(a) = -2 p0, u_r(a) = -p0 a / (2G).
  const KirschHole hyd(a, -20e6, -20e6, g, nu);
  CHECK(hyd.polar_stress(a, 0.3)[1] == doctest::Approx(-40e6).epsilon(1e-14));
  CHECK(hyd.polar_displacement(a, 0.3)[0] == doctest::Approx(-20e6 * a / (2 * g)).epsilon(1e-14));
  // Lambda = 0.5 (sx = -15, sy = -30 MPa): s_tt = 3 py - px at the springline, 3 px - py at the
  // crown.
  const KirschHole k(a, -15e6, -30e6, g, nu);
  CHECK(k.polar_stress(a, 0.0)[1] == doctest::Approx(-75e6).epsilon(1e-14));
  CHECK(k.polar_stress(a, 0.5 * std::numbers::pi)[1] == doctest::Approx(-15e6).epsilon(1e-14));
  // Traction-free wall, and the far field recovers the remote stress.
  CHECK(std::fabs(k.polar_stress(a, 0.7)[0]) < 1e-6);
  CHECK(std::fabs(k.polar_stress(a, 0.7)[2]) < 1e-6);
  const auto far = k.at(1e4 * a, 0.3 * a);
  CHECK(far.sxx == doctest::Approx(-15e6).epsilon(1e-6));
  CHECK(far.syy == doctest::Approx(-30e6).epsilon(1e-6));
}

TEST_CASE("Lekhnitskii: characteristic roots of Table 6 (spec §3.2 step 1)") {
  struct RootCase {
    double theta;
    std::complex<double> m1, m2;
  };
  const RootCase cases[] = {{0, {0, 0.71619}, {0, 1.63377}},
                            {45, {-0.45492, 0.89053}, {0.32193, 0.94676}},
                            {90, {0, 0.61208}, {0, 1.39627}}};
  for (const auto& c : cases) {
    const TransverselyIsotropicElastic law(TransverselyIsotropicConstants::table6(c.theta * kDeg));
    const LekhnitskiiHole h(law, 1.0, -1e6, 0.0);
    // Roots are quoted to 5 decimals; the order of mu1, mu2 is a convention, so match either.
    const bool direct = std::abs(h.mu1() - c.m1) < 1e-5 && std::abs(h.mu2() - c.m2) < 1e-5;
    const bool swapped = std::abs(h.mu1() - c.m2) < 1e-5 && std::abs(h.mu2() - c.m1) < 1e-5;
    INFO("theta = " << c.theta << ": mu1 = " << h.mu1() << ", mu2 = " << h.mu2());
    CHECK((direct || swapped));
  }
}

TEST_CASE("Lekhnitskii: orthotropic SCF closed form (spec §3.2) = 3.34996 at theta = 0") {
  const TransverselyIsotropicElastic law(TransverselyIsotropicConstants::table6(0.0));
  const auto& b = law.compliance();
  const double scf = 1.0 + std::sqrt(2.0 * std::sqrt(b[4] / b[0]) + (2.0 * b[1] + b[8]) / b[0]);
  CHECK(std::fabs(scf - 3.34996) < 5e-6);      // quoted to 6 significant digits
  const LekhnitskiiHole h(law, 1.0, 1e6, 0.0); // uniaxial sx, point (0, a)
  CHECK(h.wall_hoop_stress(0.5 * std::numbers::pi) / 1e6 == doctest::Approx(scf).epsilon(1e-10));
}

TEST_CASE("Lekhnitskii: reference table of spec §3.2 (Table 6, plane strain)") {
  struct Ref {
    double lambda, theta;
    Extremes e;
  };
  // (lambda, theta): most/least compressive s_tt [MPa] at [deg], u_r range [mm/m] at [deg].
  const Ref refs[] = {
      {1, 0, {-43.60, 90, -36.95, 45, -1.444, 90, -1.192, 0}},
      {1, 45, {-43.60, 135, -36.95, 0, -1.444, 135, -1.192, 45}},
      {0.5, 0, {-77.43, 0, -15.15, 90, -2.387, 90, -0.673, 0}},
      {0.5, 45, {-70.85, 350, -12.57, 275, -2.211, 95, -0.754, 185}},
      {0.5, 90, {-82.95, 0, -19.49, 90, -2.008, 90, -0.863, 0}},
      {2, 0, {-82.95, 90, -19.49, 0, -2.008, 0, -0.863, 90}},
      {2, 90, {-77.43, 90, -15.15, 0, -2.387, 0, -0.673, 90}},
  };
  for (const auto& r : refs) {
    const double sx = r.lambda == 0.5 ? -15e6 : (r.lambda == 1 ? -20e6 : -30e6);
    const double sy = r.lambda == 0.5 ? -30e6 : (r.lambda == 1 ? -20e6 : -15e6);
    const TransverselyIsotropicElastic law(TransverselyIsotropicConstants::table6(r.theta * kDeg));
    const LekhnitskiiHole h(law, 1.0, sx, sy);
    const auto e = wall_extremes(h, 1.0);
    INFO("lambda = " << r.lambda << ", theta = " << r.theta);
    // Values are printed to 0.01 MPa and 0.001 mm/m: half a unit of the last digit, plus 1e-3 of
    // that unit for round-off.
    CHECK(std::fabs(e.min_stt - r.e.min_stt) < 0.006);
    CHECK(std::fabs(e.max_stt - r.e.max_stt) < 0.006);
    CHECK(std::fabs(e.min_ur - r.e.min_ur) < 0.0006);
    CHECK(std::fabs(e.max_ur - r.e.max_ur) < 0.0006);
    // Angles on the same 5 deg samples; extremes repeat every 180 deg (centro-symmetry). Ties
    // between symmetric samples (e.g. 45 and 135 deg at lambda = 1) make the first one win, so
    // only the unique extremes are compared.
    CHECK(angle_gap(e.min_stt_deg, r.e.min_stt_deg) < 1e-9);
    CHECK(angle_gap(e.min_ur_deg, r.e.min_ur_deg) < 1e-9);
  }
}

TEST_CASE("Lekhnitskii: isotropic limit E'/E = 1.0001 reproduces Kirsch (spec §3.2, §7 #11)") {
  auto k = TransverselyIsotropicConstants::isotropic(20e9, 0.25, 2600);
  k.young_normal = 1.0001 * k.young_in_plane;
  const TransverselyIsotropicElastic law(k);
  const LekhnitskiiHole h(law, 1.0, -15e6, -30e6);
  CHECK_FALSE(h.isotropic_fallback());
  const KirschHole kir(1.0, -15e6, -30e6, 20e9 / 2.5, 0.25);
  double worst_s = 0, worst_u = 0;
  for (int deg = 0; deg < 360; deg += 5) {
    const double phi = deg * kDeg;
    worst_s = std::fmax(worst_s, std::fabs(h.wall_hoop_stress(phi) - kir.polar_stress(1, phi)[1]));
    worst_u = std::fmax(
        worst_u, std::fabs(h.wall_radial_displacement(phi) - kir.polar_displacement(1, phi)[0]));
  }
  MESSAGE("E'/E = 1.0001 vs Kirsch: max hoop diff " << worst_s / 75e6 << ", max u_r diff "
                                                    << worst_u / 2.3e-3 << " (relative)");
  // A 1e-4 perturbation of E' changes the field by O(1e-4); spec §3.2 reports 4-5 digit agreement.
  CHECK(worst_s / 75e6 < 2e-4);
  CHECK(worst_u / kir.polar_displacement(1, 0.5 * std::numbers::pi)[0] < 2e-4);
  // Exactly isotropic input takes the Kirsch fallback.
  const TransverselyIsotropicElastic iso(TransverselyIsotropicConstants::isotropic(20e9, 0.25, 0));
  const LekhnitskiiHole hi(iso, 1.0, -15e6, -30e6);
  CHECK(hi.isotropic_fallback());
  CHECK(hi.wall_hoop_stress(0.0) == doctest::Approx(-75e6).epsilon(1e-9)); // r = a (1 + 1e-12)
}

TEST_CASE("Lekhnitskii: mirror identity (lambda, theta, phi) = (1/lambda, 90 - theta, 90 - phi)") {
  double worst = 0.0;
  for (double theta : {0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0}) {
    const TransverselyIsotropicElastic l1(TransverselyIsotropicConstants::table6(theta * kDeg));
    const TransverselyIsotropicElastic l2(
        TransverselyIsotropicConstants::table6((90 - theta) * kDeg));
    const LekhnitskiiHole h1(l1, 1.0, -15e6, -30e6), h2(l2, 1.0, -30e6, -15e6);
    for (int deg = 0; deg < 360; deg += 5) {
      const double p1 = deg * kDeg, p2 = (90 - deg) * kDeg;
      worst = std::fmax(worst, std::fabs(h1.wall_hoop_stress(p1) - h2.wall_hoop_stress(p2)) / 1e6);
      worst = std::fmax(
          worst,
          std::fabs(h1.wall_radial_displacement(p1) - h2.wall_radial_displacement(p2)) / 1e-3);
      // Round-off of the complex evaluation: 1e-9 of 80 MPa and of 2 mm.
      CHECK(std::fabs(h1.wall_hoop_stress(p1) - h2.wall_hoop_stress(p2)) < 1e-9 * 80e6);
      CHECK(std::fabs(h1.wall_radial_displacement(p1) - h2.wall_radial_displacement(p2)) <
            1e-9 * 2e-3);
    }
  }
  MESSAGE("closed-form mirror identity: max difference " << worst << " (MPa, mm)");
}

TEST_CASE("Lekhnitskii field is traction free at the wall and uniform far away") {
  const TransverselyIsotropicElastic law(TransverselyIsotropicConstants::table6(30 * kDeg));
  const LekhnitskiiHole h(law, 2.0, -15e6, -30e6, 3e6);
  for (int deg = 0; deg < 360; deg += 15) {
    const double phi = deg * kDeg, c = std::cos(phi), s = std::sin(phi);
    const auto f = h.at(2.0 * (1 + 1e-12) * c, 2.0 * (1 + 1e-12) * s);
    const double tx = f.sxx * c + f.sxy * s, ty = f.sxy * c + f.syy * s;
    CHECK(std::hypot(tx, ty) < 1e-6 * 30e6); // round-off of the complex evaluation
  }
  const auto far = h.at(3e3, -2e3);
  CHECK(far.sxx == doctest::Approx(-15e6).epsilon(1e-5)); // perturbation ~ (a/r)^2 ~ 3e-7
  CHECK(far.syy == doctest::Approx(-30e6).epsilon(1e-5));
  CHECK(far.sxy == doctest::Approx(3e6).epsilon(1e-4));
}
