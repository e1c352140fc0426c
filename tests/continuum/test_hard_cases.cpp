// ctest-labels: stability verification
// Hard numerical cases of spec §7 (issue 5 verification item 6): strong anisotropy E/E' = 10,
// nu = 0.49, zones of aspect ratio 10, and a stiffness contrast of 1e3 between neighbouring zones.
// Each (a) converges in static mode (mass scaling, Gershgorin masses) to the CHOLMOD solution of
// the same operator and (b) stays stable in dynamic mode with real masses and the automatic
// timestep.
//
// Problem: a block on a fixed base, rollers on the sides, a suddenly applied strip load (footing)
// on the left half of the top. No closed form is needed: CHOLMOD is the reference (spec §6 use 2).
#include <doctest/doctest.h>

#include "stratum/continuum/continuum_model.hpp"
#include "stratum/continuum/static_solve.hpp"

#include <cmath>
#include <numbers>
#include <string>

using namespace stratum::continuum;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

struct HardCase {
  std::string name;
  std::vector<TransverselyIsotropicConstants> materials;
  bool checkerboard = false;
  double dx = 1.0, dy = 1.0;
  int nx = 16, ny = 16;
};

ContinuumModel build(const HardCase& h) {
  const Grid g = make_block_grid({0.0, 0.0, h.dx, h.dy, h.nx, h.ny});
  std::vector<int> mat(g.n_zones(), 0);
  if (h.checkerboard) {
    for (int j = 0; j < h.ny; ++j) {
      for (int i = 0; i < h.nx; ++i)
        mat[j * h.nx + i] = (i + j) % 2;
    }
  }
  ContinuumModel m(g, h.materials, mat);
  for (int n : g.bottom_nodes)
    m.fix(n, true, true);
  for (int n : g.left_nodes)
    m.fix(n, true, false);
  for (int n : g.right_nodes)
    m.fix(n, true, false);
  const double width = h.dx * h.nx, top = h.dy * h.ny;
  std::vector<std::array<int, 2>> strip;
  for (const auto& e : g.outer_edges) {
    const bool on_top = std::fabs(g.y[e[0]] - top) < 1e-9 && std::fabs(g.y[e[1]] - top) < 1e-9;
    if (on_top && std::fmax(g.x[e[0]], g.x[e[1]]) <= 0.5 * width + 1e-9)
      strip.push_back(e);
  }
  m.add_traction(strip, [](double, double) { return std::array<double, 3>{0.0, -10e6, 0.0}; });
  return m;
}

double energy_norm2(const ContinuumModel& m, const std::vector<double>& u) {
  double e = 0.0;
  for (int z = 0; z < m.n_zones(); ++z) {
    const auto k = m.zone_stiffness(z);
    const auto& c = m.grid().zones[z];
    double uz[8];
    for (int a = 0; a < 8; ++a)
      uz[a] = u[2 * c[a / 2] + a % 2];
    for (int a = 0; a < 8; ++a) {
      for (int b = 0; b < 8; ++b)
        e += uz[a] * k[8 * a + b] * uz[b];
    }
  }
  return e;
}

double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return std::sqrt(num / den);
}

std::vector<HardCase> hard_cases() {
  std::vector<HardCase> out;
  TransverselyIsotropicConstants strong;
  strong.young_in_plane = 50e9;
  strong.young_normal = 5e9; // E/E' = 10
  strong.poisson_in_plane = 0.25;
  strong.poisson_normal = 0.1; // bound of spec §2.5 (5): sqrt(0.75 x 0.1 / 2) = 0.19
  strong.shear_normal = 2e9;
  strong.bedding_angle = 30 * kDeg;
  strong.density = 2600;
  out.push_back({"E/E' = 10 at 30 deg", {strong}});
  out.push_back({"nu = 0.49", {TransverselyIsotropicConstants::isotropic(10e9, 0.49, 2600)}});
  HardCase slim{"aspect ratio 10", {TransverselyIsotropicConstants::table6(30 * kDeg)}};
  slim.dx = 1.0;
  slim.dy = 0.1;
  slim.nx = 8;
  slim.ny = 40;
  out.push_back(slim);
  HardCase contrast{"contrast 1e3 (checkerboard)",
                    {TransverselyIsotropicConstants::isotropic(50e9, 0.25, 2600),
                     TransverselyIsotropicConstants::isotropic(50e6, 0.25, 2600)}};
  contrast.checkerboard = true;
  out.push_back(contrast);
  return out;
}
} // namespace

TEST_CASE("hard cases: static explicit solution agrees with CHOLMOD") {
  for (const auto& h : hard_cases()) {
    auto ref = build(h);
    const auto sol = solve_static_cholmod(ref);
    auto m = build(h);
    const auto rep8 = m.solve(1e-8, 3'000'000);
    const double d8 = rel_diff(m.displacement(), sol.displacement);
    const auto rep10 = m.solve(1e-10, 3'000'000);
    const double d10 = rel_diff(m.displacement(), sol.displacement);
    MESSAGE(h.name << ": ratio 1e-8 after " << rep8.steps << " steps -> ||du||/||u|| = " << d8
                   << "; ratio 1e-10 after " << rep10.steps << " more -> " << d10);
    REQUIRE(rep8.converged);
    REQUIRE(rep10.converged);
    // The requirement (ratio 1e-8 -> 1e-6 relative; measured <= 3.7e-7). The error is the
    // residual over the softest mode's stiffness, so it scales with the ratio: 1e-10 -> 1e-8.
    CHECK(d8 < 1e-6);
    CHECK(d10 < 1e-8);
  }
}

TEST_CASE("hard cases: dynamic mode with the automatic timestep is stable") {
  for (const auto& h : hard_cases()) {
    auto ref = build(h);
    const auto sol = solve_static_cholmod(ref);
    const double e_static = energy_norm2(ref, sol.displacement);
    auto m = build(h);
    m.set_mass_mode(MassMode::dynamic);
    m.set_local_damping(0.0);
    const double dt = m.timestep();
    double worst = 0.0;
    for (int chunk = 0; chunk < 40; ++chunk) {
      m.cycle(100);
      worst = std::fmax(worst, energy_norm2(m, m.displacement()) / e_static);
    }
    MESSAGE(h.name << ": dt = " << dt << " s, max ||u||_K^2 / ||u_static||_K^2 over 4000 undamped "
                   << "steps = " << worst);
    // Undamped response to a suddenly applied load from rest conserves energy, so
    // ||u - u_s||_K <= ||u_s||_K, i.e. ||u||_K^2 <= 4 ||u_s||_K^2; leapfrog conserves a shadow
    // energy that differs by O((dt omega)^2) of the first step's kinetic term: allow 10 %. An
    // unstable timestep grows exponentially and exceeds this by orders of magnitude.
    CHECK(worst < 4.4);
    CHECK(worst > 0.5); // the load did act (the run is not trivially at rest)
  }
}
