// ctest-labels: stability
// Issue 9 hard case 2 (spec dem.md §1.4, §6.1, §7): size ratio R_max/R_min up to 5 and particles
// down to 0.02 mm radius: genesis and a Brazilian disc run.
//
// Three discs of ≈ 250 particles each, the paper's base rock ([P] Table 2, no weak planes):
//   A: R_min = 0.16 mm, R_max/R_min = 5 (D ≈ 18 mm);
//   B: A scaled by exactly 1/8 (R_min = 0.02 mm, D ≈ 2.2 mm), same seeds;
//   C: R_min = 0.02 mm at the paper's ratio 1.66 (D ≈ 0.93 mm).
// Scale invariance makes B a sharp check of the small sizes. With the stiffness of a contact ∝ E*
// (independent of size), strengths in Pa and masses ∝ L², every length scales by L, the timestep
// by L and forces by L; at the SAME platen speed the loading takes the same steps per transit
// time (the quasi-static quality ε_peak c / 2v does not depend on D). A factor 1/8 = 2⁻³ is exact
// in binary floating point: every product and sum of the run is the unscaled one times a power of
// two, so B must reproduce A to round-off, step by step, unless the code holds an absolute length,
// time or force somewhere (a fixed tolerance, a minimum radius, a skin in metres ...). The platen
// speed is 0.01 m/s (spec §1.6: ~300 transit times to the peak).
#include "platen_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace stratum;
using namespace stability_test;

namespace {

// Diameter that holds ≈ n particles at porosity 0.16 (spec §6.1(2): N = (1 − n) A / (π ⟨R²⟩)).
double diameter_for(std::size_t n, double r_min, double ratio) {
  const double r_max = ratio * r_min;
  const double mean_r2 = (r_max * r_max * r_max - r_min * r_min * r_min) / (3.0 * (r_max - r_min));
  return 2.0 * std::sqrt(double(n) * mean_r2 / 0.84);
}

DiscRun run(double r_min, double ratio, double diameter) {
  dem::GenesisParameters gp = small_disc_parameters(diameter, r_min, ratio, 11);
  const DiscRun d = run_disc(gp, disc_loading(diameter, 0.01));
  const auto& q = d.result.quasi_static;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "R_min %.3g mm, R_max/R_min %.3g, D %.3g mm: %zu particles, porosity %.4f, "
                "coordination %.3f, floaters %.3f, genesis %zu steps; Brazilian sigma_t %.4g MPa "
                "after %lld steps (stop %s), imbalance %.3g, ratio %.3g, cracks %zu",
                r_min * 1e3, ratio, diameter * 1e3, d.n_particles, d.genesis.porosity,
                d.genesis.mean_coordination, d.genesis.floater_fraction, d.genesis.n_steps,
                d.sigma_t * 1e-6, static_cast<long long>(d.result.steps),
                d.result.stop_reason.c_str(), q.force_balance_error_max, q.unbalanced_ratio_mean,
                d.n_cracks);
  MESSAGE(buf);
  return d;
}

void check_disc(const DiscRun& d, bool must_crack) {
  // A real test: a peak, and the post-peak drop to f_stop confirmed (not a travel/step limit).
  CHECK(d.result.stop_reason == "f_stop");
  CHECK(std::isfinite(d.sigma_t));
  // A bonded disc cannot be stronger in tension than its bonds' mean tensile strength (50 MPa,
  // [P] Table 2); BPM Brazilian strengths are typically 0.1–0.5 of it (spec §10.8).
  CHECK(d.sigma_t > 0.0);
  CHECK(d.sigma_t < 50e6);
  // The disc did break bonds. (At R_max/R_min = 5 genesis leaves a poorly bonded network,
  // coordination ≈ 3.2 with ≈ 12 % floaters: its peak is set by slip of unbonded contacts, and
  // may come with no bond break at all; measured 0 cracks, σ_t ≈ 1.2 MPa.)
  if (must_crack)
    CHECK(d.n_cracks > 0);
}

} // namespace

TEST_CASE("size ratio 5 and radius 0.02 mm: genesis and a Brazilian test, scale invariant") {
  const double dA = diameter_for(250, 0.16e-3, 5.0);
  const DiscRun a = run(0.16e-3, 5.0, dA);
  const DiscRun b = run(0.16e-3 / 8.0, 5.0, dA / 8.0);
  check_disc(a, false);
  check_disc(b, false);
  CHECK(a.n_particles == b.n_particles);
  CHECK(a.genesis.n_steps == b.genesis.n_steps);
  CHECK(a.result.steps == b.result.steps);
  CHECK(a.n_cracks == b.n_cracks);
  const double dn = std::abs(a.genesis.porosity - b.genesis.porosity);
  const double rel = std::abs(b.sigma_t - a.sigma_t) / a.sigma_t;
  MESSAGE("scale invariance (x1/8): porosity difference " << dn << ", sigma_t(0.02 mm) / "
                                                          << "sigma_t(0.16 mm) - 1 = " << rel);
  // Exact scaling: equal to round-off (a relative 1e-12 leaves room for the few operations whose
  // operands are not all scaled, e.g. a dimensionless ratio computed from scaled lengths).
  CHECK(dn < 1e-12);
  CHECK(rel < 1e-12);
}

TEST_CASE("radius 0.02 mm at the paper's size ratio 1.66: genesis and a Brazilian test") {
  const DiscRun c = run(0.02e-3, 1.66, diameter_for(250, 0.02e-3, 1.66));
  check_disc(c, true);
}
