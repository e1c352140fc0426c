// ctest-labels: verification
// Circular hole in the TI grid against the closed forms (issue 5 verification items 3-5):
//  3. Kirsch (isotropic): wall hoop stress and wall displacement within 1 % on the default fine
//  mesh,
//     observed convergence orders under refinement asserted;
//  4. Lekhnitskii (Table 6) at theta = 0, 45, 90 and lambda = 0.5, 1, 2: hoop stress within 2 %,
//     displacement within 3 %, pointwise against the closed form and against the reference table of
//     spec §3.2;
//  5. the mirror identity (lambda, theta, phi) = (1/lambda, 90 - theta, 90 - phi) of the discrete
//     solution.
// The grid is solved with CHOLMOD (the explicit scheme converges to the same operator's solution,
// test_continuum_model.cpp). Outer boundary: the exact infinite-plate traction (spec §3.2 test
// design (ii)), so the discrete solution converges to the closed form.
#include <doctest/doctest.h>

#include "stratum/continuum/elastic_hole.hpp"
#include "stratum/continuum/static_solve.hpp"

#include <cmath>
#include <numbers>

using namespace stratum::continuum;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

struct Solved {
  HoleWallResponse wall;
  ElasticHoleErrors err;
};

Solved solve_hole(const ElasticHoleSpec& spec) {
  auto m = make_elastic_hole_model(spec);
  solve_static(m);
  Solved s;
  s.wall = circular_hole_wall_response(m, 0.0, 0.0);
  s.err = elastic_hole_errors(spec, s.wall);
  return s;
}

void set_lambda(ElasticHoleSpec& s, double lambda) {
  // Paper cases (spec header), compression negative.
  s.sigma_x = lambda == 0.5 ? -15e6 : (lambda == 1.0 ? -20e6 : -30e6);
  s.sigma_y = lambda == 0.5 ? -30e6 : (lambda == 1.0 ? -20e6 : -15e6);
}
} // namespace

TEST_CASE("Kirsch: 1 % on the default fine mesh and the observed convergence orders") {
  ElasticHoleSpec spec; // defaults: 144 x 48 zones, grading 8, box 10a, exact traction
  spec.material = TransverselyIsotropicConstants::isotropic(20e9, 0.25, 2600);
  set_lambda(spec, 0.5);
  const auto fine = solve_hole(spec);
  MESSAGE("Kirsch, default mesh 144 x 48: hoop error "
          << 100 * fine.err.hoop << " %, zone-extrapolated hoop error " << 100 * fine.err.hoop_zones
          << " %, u_r error " << 100 * fine.err.radial_displacement << " %");
  CHECK(fine.err.hoop < 0.01); // the tolerance
  CHECK(fine.err.radial_displacement < 0.01);
  CHECK(fine.err.hoop_zones < 0.01);
  // Refinement by 2 in both directions, same graded mapping (RingGridSpec keeps f(t) fixed).
  ElasticHoleErrors e[3];
  const int n_around[3] = {72, 144, 288};
  for (int k = 0; k < 3; ++k) {
    auto s = spec;
    s.n_around = n_around[k];
    s.n_radial = n_around[k] / 3;
    e[k] = solve_hole(s).err;
  }
  const double p_u1 = std::log2(e[0].radial_displacement / e[1].radial_displacement);
  const double p_u2 = std::log2(e[1].radial_displacement / e[2].radial_displacement);
  const double p_s1 = std::log2(e[0].hoop / e[1].hoop), p_s2 = std::log2(e[1].hoop / e[2].hoop);
  const double p_z2 = std::log2(e[1].hoop_zones / e[2].hoop_zones);
  MESSAGE("errors (72, 144, 288 around): u_r "
          << e[0].radial_displacement << ", " << e[1].radial_displacement << ", "
          << e[2].radial_displacement << " -> orders " << p_u1 << ", " << p_u2 << "; hoop "
          << e[0].hoop << ", " << e[1].hoop << ", " << e[2].hoop << " -> orders " << p_s1 << ", "
          << p_s2 << "; zone-extrapolated hoop order " << p_z2);
  // Nodal displacements of constant-strain triangles converge as h^2 (spec §3.2): allow 0.2 for the
  // pre-asymptotic range (measured 1.98 and 2.00).
  CHECK(p_u1 > 1.8);
  CHECK(p_u2 > 1.8);
  // Stresses of CST are O(h) pointwise; both wall recoveries are better than first order (measured
  // ~1.6): asserting > 1.3 catches a fall back to first order without tuning to the last digit.
  CHECK(p_s1 > 1.3);
  CHECK(p_s2 > 1.3);
  CHECK(p_z2 > 1.3);
}

TEST_CASE("Lekhnitskii (Table 6): theta = 0, 45, 90 x lambda = 0.5, 1, 2") {
  double worst_s = 0.0, worst_u = 0.0;
  for (double theta : {0.0, 45.0, 90.0}) {
    for (double lambda : {0.5, 1.0, 2.0}) {
      ElasticHoleSpec spec;
      spec.material = TransverselyIsotropicConstants::table6(theta * kDeg);
      set_lambda(spec, lambda);
      const auto r = solve_hole(spec);
      MESSAGE("theta " << theta << ", lambda " << lambda << ": hoop error " << 100 * r.err.hoop
                       << " %, u_r error " << 100 * r.err.radial_displacement << " %");
      worst_s = std::fmax(worst_s, r.err.hoop);
      worst_u = std::fmax(worst_u, r.err.radial_displacement);
      // The tolerances (errors relative to the wall maximum of the closed form).
      CHECK(r.err.hoop < 0.02);
      CHECK(r.err.radial_displacement < 0.03);
    }
  }
  MESSAGE("Lekhnitskii worst: hoop " << 100 * worst_s << " %, u_r " << 100 * worst_u << " %");
}

TEST_CASE("Lekhnitskii: the grid reproduces the reference table of spec §3.2") {
  struct Ref {
    double lambda, theta, min_stt, max_stt, min_ur, max_ur; // MPa, mm/m (a = 1 m)
  };
  const Ref refs[] = {
      {1, 0, -43.60, -36.95, -1.444, -1.192},    {1, 45, -43.60, -36.95, -1.444, -1.192},
      {0.5, 0, -77.43, -15.15, -2.387, -0.673},  {0.5, 45, -70.85, -12.57, -2.211, -0.754},
      {0.5, 90, -82.95, -19.49, -2.008, -0.863}, {2, 0, -82.95, -19.49, -2.008, -0.863},
      {2, 90, -77.43, -15.15, -2.387, -0.673}};
  for (const auto& ref : refs) {
    ElasticHoleSpec spec;
    spec.material = TransverselyIsotropicConstants::table6(ref.theta * kDeg);
    set_lambda(spec, ref.lambda);
    const auto r = solve_hole(spec);
    // Extremes over the 5 deg wall samples the table was built from (every 2nd of 144 nodes).
    double smin = 1e300, smax = -1e300, umin = 1e300, umax = -1e300;
    for (std::size_t k = 0; k < r.wall.polar_angle.size(); k += 2) {
      smin = std::fmin(smin, r.wall.hoop_stress[k] / 1e6);
      smax = std::fmax(smax, r.wall.hoop_stress[k] / 1e6);
      umin = std::fmin(umin, r.wall.radial_displacement[k] * 1e3);
      umax = std::fmax(umax, r.wall.radial_displacement[k] * 1e3);
    }
    INFO("lambda " << ref.lambda << ", theta " << ref.theta << ": s_tt " << smin << " .. " << smax
                   << " MPa, u_r " << umin << " .. " << umax << " mm");
    // 2 % (stress) and 3 % (displacement) of the most compressive / largest value of the case.
    const double ts = 0.02 * std::fabs(ref.min_stt), tu = 0.03 * std::fabs(ref.min_ur);
    CHECK(std::fabs(smin - ref.min_stt) < ts);
    CHECK(std::fabs(smax - ref.max_stt) < ts);
    CHECK(std::fabs(umin - ref.min_ur) < tu);
    CHECK(std::fabs(umax - ref.max_ur) < tu);
  }
}

TEST_CASE("mirror identity of the discrete solution") {
  // The ring grid with n_around % 4 == 0 in a square box maps onto itself under x <-> y, and both
  // quad diagonals are used (spec §1.2), so the discrete problems (lambda, theta) and
  // (1/lambda, 90 - theta) are exact mirror images. Rollers keep the boundary conditions symmetric
  // too (the traction option pins three DOFs, which do not map onto each other).
  for (const auto outer : {HoleOuterBoundary::rollers, HoleOuterBoundary::exact_displacement}) {
    ElasticHoleSpec a;
    a.n_around = 96;
    a.n_radial = 32;
    a.outer = outer;
    a.material = TransverselyIsotropicConstants::table6(30 * kDeg);
    set_lambda(a, 0.5);
    ElasticHoleSpec b = a;
    b.material = TransverselyIsotropicConstants::table6(60 * kDeg);
    set_lambda(b, 2.0);
    const auto ra = solve_hole(a), rb = solve_hole(b);
    const int n = a.n_around;
    double worst_s = 0.0, worst_u = 0.0, smax = 0.0, umax = 0.0;
    for (int i = 0; i < n; ++i) {
      const int j = ((n / 4 - i) % n + n) % n; // phi -> 90 deg - phi
      worst_s = std::fmax(worst_s, std::fabs(ra.wall.hoop_stress[i] - rb.wall.hoop_stress[j]));
      worst_u = std::fmax(
          worst_u, std::fabs(ra.wall.radial_displacement[i] - rb.wall.radial_displacement[j]));
      smax = std::fmax(smax, std::fabs(ra.wall.hoop_stress[i]));
      umax = std::fmax(umax, std::fabs(ra.wall.radial_displacement[i]));
    }
    MESSAGE(to_string(outer) << ": mirror identity max differences: hoop " << worst_s / smax
                             << ", u_r " << worst_u / umax << " (relative)");
    // Two independent direct solves of mirror-image systems: round-off times cond(K) ~ 1e5.
    CHECK(worst_s / smax < 1e-9);
    CHECK(worst_u / umax < 1e-9);
  }
}
