// ctest-labels: model verification
// The explicit FLAC-style cycle (spec §1): patch test on a distorted mesh, zero unbalanced force
// under in-situ stress alone, explicit static solution = CHOLMOD solution of the same operator
// (spec §6 use 1), thread-count determinism, timestep and mass rules (spec §1.8), the quiet
// boundary (spec §1.10) and the coupling API.
#include <doctest/doctest.h>

#include "stratum/continuum/continuum_model.hpp"
#include "stratum/continuum/elastic_hole.hpp"
#include "stratum/continuum/static_solve.hpp"

#include <omp.h>

#include <cmath>
#include <numbers>

using namespace stratum::continuum;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// Deterministic pseudo-random numbers in [-1, 1] (a fixed LCG: the test must not depend on libc).
struct Lcg {
  unsigned long long s = 12345;
  double next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return 2.0 * static_cast<double>(s >> 11) / 9007199254740992.0 - 1.0;
  }
};

Grid distorted_block(int nx, int ny, double h, double amplitude) {
  Grid g = make_block_grid({0.0, 0.0, h, h, nx, ny});
  Lcg rng;
  for (int j = 1; j < ny; ++j) {
    for (int i = 1; i < nx; ++i) {
      const int n = j * (nx + 1) + i;
      g.x[n] += amplitude * h * rng.next();
      g.y[n] += amplitude * h * rng.next();
    }
  }
  return g;
}

double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return std::sqrt(num / den);
}
} // namespace

TEST_CASE("patch test: a uniform strain is reproduced to round-off on a distorted mesh") {
  // Interior nodes moved by up to 30 % of the zone size; TI at 30 deg so C16, C26 != 0.
  const Grid g = distorted_block(6, 5, 0.4, 0.3);
  ContinuumModel m(g, {TransverselyIsotropicConstants::table6(30 * kDeg)});
  m.set_in_situ_stress(-15e6, -30e6, -20e6, 2e6);
  const double exx = 1e-4, eyy = -3e-4, gxy = 2e-4; // engineering shear
  auto ux = [&](double x, double y) { return exx * x + 0.5 * gxy * y; };
  auto uy = [&](double x, double y) { return 0.5 * gxy * x + eyy * y; };
  for (int n : g.outer_nodes) {
    m.prescribe_displacement(n, 0, ux(g.x[n], g.y[n]));
    m.prescribe_displacement(n, 1, uy(g.x[n], g.y[n]));
  }
  // The in-situ stress is uniform, so its boundary forces must be supplied too: traction s0 n.
  m.add_traction(g.outer_edges, [](double, double) {
    return std::array<double, 3>{-15e6, -30e6, 2e6};
  });
  const auto stats = solve_static(m);
  double worst_u = 0.0;
  for (int n = 0; n < g.n_nodes(); ++n) {
    worst_u = std::fmax(worst_u, std::fabs(m.displacement_x(n) - ux(g.x[n], g.y[n])));
    worst_u = std::fmax(worst_u, std::fabs(m.displacement_y(n) - uy(g.x[n], g.y[n])));
  }
  const auto& c = m.zone_law(0).stiffness();
  const double s_exact[3] = {-15e6 + c[0] * exx + c[1] * eyy + c[2] * gxy,
                             -30e6 + c[3] * exx + c[4] * eyy + c[5] * gxy,
                             2e6 + c[6] * exx + c[7] * eyy + c[8] * gxy};
  double worst_s = 0.0;
  for (int z = 0; z < m.n_zones(); ++z) {
    for (int t = 0; t < 4; ++t) {
      const auto s = m.triangle_stress(z, t);
      worst_s = std::fmax(worst_s, std::fabs(s.xx - s_exact[0]));
      worst_s = std::fmax(worst_s, std::fabs(s.yy - s_exact[1]));
      worst_s = std::fmax(worst_s, std::fabs(s.xy - s_exact[2]));
    }
  }
  MESSAGE("patch test (CHOLMOD): max |u - u_exact| / |u| = "
          << worst_u / 6e-4 << ", max |s - s_exact| / |s| = " << worst_s / 4e7);
  // Round-off: cond(K) ~ 1e3 for this mesh times 1e-16, with margin.
  CHECK(worst_u / 6e-4 < 1e-11);
  CHECK(worst_s / 4e7 < 1e-10);
  CHECK(stats.relative_residual < 1e-12);
  // The explicit force computation sees the linear field as equilibrium: zero unbalanced force.
  m.cycle(1);
  MESSAGE("patch test (explicit): unbalanced-force ratio mean " << m.ratio().mean << ", local "
                                                                << m.ratio().local);
  CHECK(m.ratio().mean < 1e-13); // round-off of sums of ~1e7 N/m forces
  CHECK(m.ratio().local < 1e-11);
}

TEST_CASE("in-situ stress alone gives zero unbalanced force") {
  SUBCASE("rectangular hole (DEM region), traction s0 n on both boundaries, shear included") {
    RingGridSpec s;
    s.hole_shape = HoleShape::rectangle;
    s.hole_half_width = 20;
    s.hole_half_height = 20;
    s.x_min = s.y_min = -40;
    s.x_max = s.y_max = 40;
    s.n_around = 80;
    s.n_radial = 8;
    s.grading = 3;
    const Grid g = make_ring_grid(s);
    ContinuumModel m(g, {TransverselyIsotropicConstants::table6(30 * kDeg)});
    m.set_in_situ_stress(-15e6, -30e6, -20e6, 4e6);
    auto s0 = [](double, double) { return std::array<double, 3>{-15e6, -30e6, 4e6}; };
    m.add_traction(g.outer_edges, s0);
    m.add_traction(g.inner_edges, s0);
    // Pin rigid modes (no load on them).
    m.fix(g.outer_nodes[0], true, true);
    m.fix(g.outer_nodes[40], false, true);
    m.cycle(1);
    MESSAGE("rectangular hole: ratio mean " << m.ratio().mean << ", local " << m.ratio().local);
    CHECK(m.ratio().mean < 1e-14); // round-off of the force sums
    CHECK(m.ratio().local < 1e-12);
    m.cycle(100);
    double umax = 0;
    for (double u : m.displacement())
      umax = std::fmax(umax, std::fabs(u));
    CHECK(umax < 1e-15 * 40.0); // nothing moves beyond round-off
  }
  SUBCASE("circular hole, rollers on the box, traction on the wall") {
    ElasticHoleSpec spec;
    spec.n_around = 48;
    spec.n_radial = 12;
    spec.outer = HoleOuterBoundary::rollers;
    auto m = make_elastic_hole_model(spec);
    m.add_traction(m.grid().inner_edges, [&](double, double) {
      return std::array<double, 3>{spec.sigma_x, spec.sigma_y, 0.0};
    });
    m.cycle(1);
    MESSAGE("circular hole + rollers: ratio mean " << m.ratio().mean);
    CHECK(m.ratio().mean < 1e-14);
  }
}

TEST_CASE("explicit static solution at ratio 1e-8 matches CHOLMOD to 1e-6") {
  ElasticHoleSpec spec;
  spec.material = TransverselyIsotropicConstants::table6(30 * kDeg);
  spec.n_around = 48;
  spec.n_radial = 16;
  spec.grading = 6;
  spec.outer = HoleOuterBoundary::exact_displacement;
  auto direct = make_elastic_hole_model(spec);
  const auto sol = solve_static_cholmod(direct);
  auto expl = make_elastic_hole_model(spec);
  const auto rep = expl.solve(1e-8, 2'000'000);
  REQUIRE(rep.converged);
  const double d = rel_diff(expl.displacement(), sol.displacement);
  MESSAGE("explicit (static, mass-scaled, alpha 0.8) to ratio 1e-8: "
          << rep.steps << " steps, " << rep.wall_time_s
          << " s; ||u_explicit - u_cholmod|| / ||u_cholmod|| = " << d << "; CHOLMOD residual "
          << sol.stats.relative_residual);
  CHECK(d < 1e-6); // the requirement
  // The final elastic state does not depend on the damping path (spec §7 #8): alpha = 0.5.
  auto other = make_elastic_hole_model(spec);
  other.set_local_damping(0.5);
  const auto rep2 = other.solve(1e-8, 2'000'000);
  REQUIRE(rep2.converged);
  const double d2 = rel_diff(other.displacement(), sol.displacement);
  MESSAGE("alpha 0.5: " << rep2.steps << " steps, difference " << d2);
  CHECK(d2 < 1e-6);
  // Nor on the masses: real masses (dynamic mode, automatic dt) with local damping, same state.
  auto dyn = make_elastic_hole_model(spec);
  dyn.set_mass_mode(MassMode::dynamic);
  const auto rep3 = dyn.solve(1e-8, 2'000'000);
  REQUIRE(rep3.converged);
  const double d3 = rel_diff(dyn.displacement(), sol.displacement);
  MESSAGE("real masses: " << rep3.steps << " steps, difference " << d3);
  CHECK(d3 < 1e-6);
}

TEST_CASE("explicit vs CHOLMOD with traction boundaries (soft rigid-rotation mode)") {
  // With the exact traction on the whole outer boundary and only three pinned DOFs, the slowest
  // mode is a near rigid rotation: its stiffness is ~1e3 x smaller than the typical nodal one, so
  // a force ratio r leaves a displacement error ~1e3 r (measured: ratio 1e-8 -> 8.3e-6, 1e-9 ->
  // 8.8e-7). The 1e-6 is reached at ratio 1e-9 here.
  ElasticHoleSpec spec;
  spec.material = TransverselyIsotropicConstants::table6(30 * kDeg);
  spec.n_around = 48;
  spec.n_radial = 16;
  spec.grading = 6;
  auto direct = make_elastic_hole_model(spec);
  const auto sol = solve_static_cholmod(direct);
  auto expl = make_elastic_hole_model(spec);
  const auto rep8 = expl.solve(1e-8, 2'000'000);
  const double d8 = rel_diff(expl.displacement(), sol.displacement);
  const auto rep9 = expl.solve(1e-9, 2'000'000);
  const double d9 = rel_diff(expl.displacement(), sol.displacement);
  MESSAGE("traction BC: ratio 1e-8 after " << rep8.steps << " steps -> " << d8
                                           << "; ratio 1e-9 after " << rep9.steps << " more -> "
                                           << d9);
  REQUIRE(rep9.converged);
  CHECK(d8 < 2e-5); // 2 x the measured 1e3 r
  CHECK(d9 < 2e-6);
}

TEST_CASE("results do not depend on the thread count") {
  ElasticHoleSpec spec;
  spec.material = TransverselyIsotropicConstants::table6(60 * kDeg);
  // >= 1e4 zones: smaller grids run the zone loop serially (kParallelMinZones).
  spec.n_around = 256;
  spec.n_radial = 40;
  std::vector<double> u1, u2;
  ForceRatio r1, r2;
  const int saved = omp_get_max_threads();
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    auto m = make_elastic_hole_model(spec);
    m.cycle(300);
    (threads == 1 ? u1 : u2) = m.displacement();
    (threads == 1 ? r1 : r2) = m.ratio();
  }
  omp_set_num_threads(saved);
  CHECK(u1 == u2); // bitwise
  CHECK(r1.mean == r2.mean);
}

TEST_CASE("timestep and masses (spec §1.8)") {
  ElasticHoleSpec spec;
  spec.material = TransverselyIsotropicConstants::table6(45 * kDeg);
  spec.n_around = 48;
  spec.n_radial = 12;
  auto m = make_elastic_hole_model(spec);
  CHECK(m.timestep() == 1.0);
  // Static mode: m_n = (1 + alpha) k_n / (4 s^2).
  CHECK(m.nodal_mass(100) == doctest::Approx(1.8 * m.gershgorin_stiffness(100) / (4 * 0.64)));
  m.set_mass_mode(MassMode::dynamic);
  const double dt = m.timestep();
  // The Gershgorin bound is below the geometric estimate 2 h_min / c_p of the stiffest direction
  // (it bounds the true maximum frequency); h_min is the smallest triangle altitude.
  const Grid& g = m.grid();
  double hmin = 1e300;
  for (const auto& z : g.zones) {
    for (int t = 0; t < 4; ++t) {
      static constexpr int tri[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}};
      const int p = z[tri[t][0]], q = z[tri[t][1]], r = z[tri[t][2]];
      const double a2 =
          std::fabs((g.x[q] - g.x[p]) * (g.y[r] - g.y[p]) - (g.x[r] - g.x[p]) * (g.y[q] - g.y[p]));
      for (auto [a, b] : {std::pair{p, q}, std::pair{q, r}, std::pair{r, p}}) {
        hmin = std::fmin(hmin, a2 / std::hypot(g.x[b] - g.x[a], g.y[b] - g.y[a]));
      }
    }
  }
  const double cp = std::sqrt(m.zone_law(0).max_p_wave_modulus() / 2600.0);
  MESSAGE("dynamic dt = " << dt << " s; h_min / c_p,max = " << hmin / cp << " s");
  CHECK(dt < 2.0 * hmin / cp);
  CHECK(dt > 0.1 * hmin / cp); // not absurdly conservative
  // Coupling API: added nodal stiffness lowers the timestep.
  m.add_nodal_stiffness(m.grid().inner_nodes[0], 1e3 * m.gershgorin_stiffness(0));
  CHECK(m.timestep() < 0.2 * dt);
  m.clear_nodal_stiffness();
  CHECK(m.timestep() == doctest::Approx(dt));
}

TEST_CASE("coupling API: step forces act for one cycle, persistent forces stay") {
  const Grid g = make_block_grid({0.0, 0.0, 1.0, 1.0, 4, 4});
  ContinuumModel m(g, {TransverselyIsotropicConstants::isotropic(10e9, 0.25, 2000)});
  for (int n : g.bottom_nodes)
    m.fix(n, true, true);
  m.set_local_damping(0.0);
  const int top = g.top_nodes[2];
  m.add_step_force(top, 0.0, -1e6);
  m.cycle(1);
  const double v1 = m.velocity_y(top);
  CHECK(v1 == doctest::Approx(-1e6 / m.nodal_mass(top))); // dt = 1, first step from rest
  // Persistent forces: the CHOLMOD solution equals the converged explicit one.
  ContinuumModel p(g, {TransverselyIsotropicConstants::isotropic(10e9, 0.25, 2000)});
  for (int n : g.bottom_nodes)
    p.fix(n, true, true);
  p.add_persistent_force(top, 2e5, -1e6);
  const auto sol = solve_static_cholmod(p);
  const auto rep = p.solve(1e-9, 1'000'000);
  CHECK(rep.converged);
  CHECK(rel_diff(p.displacement(), sol.displacement) < 1e-6); // ratio 1e-9 on a 5x5-node mesh
}

TEST_CASE("quiet boundary absorbs a normal wave, a fixed end reflects it") {
  // A 1D bar of 200 square zones with rollers top and bottom; a short force pulse at the left end.
  auto run = [](bool quiet) {
    const Grid g = make_block_grid({0.0, 0.0, 1.0, 1.0, 200, 1});
    ContinuumModel m(g, {TransverselyIsotropicConstants::isotropic(10e9, 0.25, 2500)});
    m.set_mass_mode(MassMode::dynamic);
    m.set_local_damping(0.0);
    for (int n : g.bottom_nodes)
      m.fix(n, false, true);
    for (int n : g.top_nodes)
      m.fix(n, false, true);
    std::vector<std::array<int, 2>> right;
    for (const auto& e : g.outer_edges) {
      if (g.x[e[0]] > 199.5 && g.x[e[1]] > 199.5)
        right.push_back(e);
    }
    if (quiet) {
      m.set_quiet_boundary(right);
    } else {
      for (int n : g.right_nodes)
        m.fix(n, true, true);
    }
    const double dt = m.timestep();
    const double cp = std::sqrt(10e9 * 0.75 / (1.25 * 0.5) / 2500.0); // K + 4G/3 in plane strain
    const long pulse = static_cast<long>(5.0 / (cp * dt));            // ~5 m long pulse
    double vmax_during = 0.0;
    for (long s = 0; s < pulse; ++s) {
      for (int n : g.left_nodes)
        m.add_step_force(n, 1e6, 0.0);
      m.cycle(1);
    }
    const long travel = static_cast<long>(200.0 / (cp * dt));
    for (long s = 0; s < travel / 2; ++s) {
      m.cycle(1);
      for (int n = 0; n < g.n_nodes(); ++n)
        vmax_during = std::fmax(vmax_during, std::fabs(m.velocity_x(n)));
    }
    // Let the pulse reach the right end and (if reflected) come back to the middle.
    m.cycle(travel);
    double vmax_after = 0.0;
    for (int n = 0; n < g.n_nodes(); ++n)
      vmax_after = std::fmax(vmax_after, std::fabs(m.velocity_x(n)));
    return vmax_after / vmax_during;
  };
  const double quiet = run(true), fixed = run(false);
  MESSAGE("max |v| after the pulse met the right end / during: quiet " << quiet << ", fixed "
                                                                       << fixed);
  // Normal incidence on a Lysmer dashpot with the exact impedance reflects (almost) nothing; the
  // residual is the left-end free-surface tail and dispersion of the lumped grid, well below 10 %.
  CHECK(quiet < 0.1);
  CHECK(fixed > 0.5); // a fixed end reflects the pulse with full amplitude (undamped)
}
