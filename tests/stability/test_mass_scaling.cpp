// ctest-labels: stability
// Issue 9 hard case 4 (spec dem.md §1.5; continuum_coupling.md §7 item 8): mass (density) scaling
// on and off give the same static equilibrium. The final elastic state must not depend on the
// inertial masses; only the path to it may.
//
// Problem with a unique equilibrium: a bonded disc (D = 8 mm, every touching pair a bonded flat
// joint: no slits, so no friction path-dependence), its bottom cap of particles held fixed, loaded
// by a body force (gravity, which acts on the real mass, spec §1.5) and a horizontal force on its
// top cap. Loads stay far below the bond strength (no breaks). Both runs start from the same
// relaxed specimen and are cycled with local damping to an unbalanced-force ratio of 1e-7.
#include "stability_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace stratum;
using namespace stability_test;

namespace {

const dem::Packing& disc() {
  static const dem::Packing pk = dem::pack_specimen(small_disc_parameters(8e-3, 0.2e-3, 1.66, 4));
  return pk;
}

struct Equilibrium {
  std::vector<double> ux, uy; ///< displacement from the relaxed specimen, stable-id order [m]
  dem::Stress2D stress;       ///< mean stress of the inner disc [Pa]
  std::uint64_t steps = 0;
  double ratio = 0.0, dt = 0.0;
  std::size_t n_cracks = 0;
};

Equilibrium solve(double scaling_factor) {
  dem::RockSpecimenParameters rp;
  rp.installation.slit_fraction = 0.0;
  dem::GenesisReport rep = disc().report;
  auto sim = dem::build_rock_specimen(disc(), rp, rep);
  dem::CrackLog log;
  sim->batch<dem::FlatJointBatch>().crack_log = &log;
  sim->batch<dem::SmoothJointBatch>().crack_log = &log;
  auto& p = sim->particles();
  // Particles without a bonded flat joint (rattlers, or held only by gapped contacts) are not part
  // of the elastic network: under gravity they would fall until they land somewhere, which is
  // path-dependent (friction at landing). They are held at rest so that the equilibrium is unique.
  std::vector<int> n_bonds(p.size(), 0);
  const auto& fj = sim->batch<dem::FlatJointBatch>();
  for (std::size_t c = 0; c < fj.pairs.size(); ++c)
    if (fj.model.is_bonded(c))
      ++n_bonds[fj.pairs.i1[c]], ++n_bonds[fj.pairs.i2[c]];
  std::vector<double> x0(p.size()), y0(p.size());
  const double R = 0.5 * disc().parameters.diameter;
  for (std::size_t i = 0; i < p.size(); ++i) {
    x0[p.id[i]] = p.x[i], y0[p.id[i]] = p.y[i];
    p.vx[i] = p.vy[i] = p.omega[i] = 0.0;
    if (p.y[i] < -0.7 * R || n_bonds[i] == 0)
      p.fixed[i] = 1; // held at rest: the support (and the rattlers)
    if (p.y[i] > 0.7 * R && !p.fixed[i])
      p.fx_applied[i] = 50.0; // N/m per particle, ~0.2 % of an FJ's tensile capacity (2.3e4 N/m)
  }
  // g = 1e5 m/s²: m g ≈ 60 N/m on a mean particle, of the order of the top load.
  sim->settings().gravity_y = -1e5;
  sim->settings().local_damping = 0.7;
  sim->step();
  const double dt_real = sim->timestep();
  if (scaling_factor > 1.0) {
    // PFC "scaled" mode (§1.5): every body's inertial mass raised so that it is stable at the
    // target dt, here scaling_factor x the real-mass dt (inertial masses up to factor² heavier).
    sim->settings().density_scaling_timestep = scaling_factor * dt_real;
    sim->request_timestep_update();
  }
  Equilibrium out;
  for (; out.steps < 400000; ++out.steps) {
    sim->step();
    if (out.steps % 100 == 0 && sim->unbalanced_force_ratio() < 1e-7)
      break;
  }
  out.ratio = sim->unbalanced_force_ratio();
  out.dt = sim->timestep();
  out.ux.resize(p.size());
  out.uy.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    out.ux[p.id[i]] = p.x[i] - x0[p.id[i]];
    out.uy[p.id[i]] = p.y[i] - y0[p.id[i]];
  }
  out.stress = sim->measure_stress(dem::StressRegion::circle(0.0, 0.0, 0.5 * R));
  out.n_cracks = log.n_events();
  return out;
}

} // namespace

TEST_CASE("mass scaling on and off: the same static equilibrium of a loaded bonded disc") {
  const Equilibrium real = solve(1.0);
  double u_max = 0.0;
  for (std::size_t k = 0; k < real.ux.size(); ++k)
    u_max = std::max(u_max, std::hypot(real.ux[k], real.uy[k]));
  REQUIRE(u_max > 0.0);
  for (double factor : {10.0, 100.0}) {
    const Equilibrium scaled = solve(factor);
    double num = 0.0, den = 0.0, worst = 0.0;
    for (std::size_t k = 0; k < real.ux.size(); ++k) {
      const double dx = scaled.ux[k] - real.ux[k], dy = scaled.uy[k] - real.uy[k];
      num += dx * dx + dy * dy;
      den += real.ux[k] * real.ux[k] + real.uy[k] * real.uy[k];
      worst = std::max(worst, std::hypot(dx, dy));
    }
    const double rel = std::sqrt(num / den);
    const double ds =
        std::hypot(scaled.stress.xx - real.stress.xx, scaled.stress.yy - real.stress.yy) /
        std::hypot(real.stress.xx, real.stress.yy);
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "dt x%.0f (inertial mass up to x%.0f): %llu steps (real masses: %llu), "
                  "||du||/||u|| = %.3e, max |du| = %.3e of max |u| = %.3e m, stress difference "
                  "%.3e, cracks %zu/%zu",
                  factor, factor * factor, static_cast<unsigned long long>(scaled.steps),
                  static_cast<unsigned long long>(real.steps), rel, worst / u_max, u_max, ds,
                  scaled.n_cracks, real.n_cracks);
    MESSAGE(buf);
    REQUIRE(real.ratio < 1e-7);
    REQUIRE(scaled.ratio < 1e-7);
    CHECK(real.n_cracks == 0); // elastic: the loads are far below the strengths
    CHECK(scaled.n_cracks == 0);
    // What may differ. Residual forces of 1e-7 of the contact forces move the result by ~1e-6 at
    // most (measured: the difference does not change between ratio 1e-6 and 1e-10). The
    // incremental shear springs of PFC-type contacts are hypoelastic: integrated in a frame that
    // turns with the branch, their force depends on the path at O(rotation) of the increments,
    // and the contact rotations here are ~u/R. So two correct runs along different paths agree to
    // ~u_max/R_min relative (1.9e-3 for u_max = 0.38 µm); twice that is the tolerance. Gravity on
    // the scaled mass, or contact increments integrated with the new instead of the last dt
    // (measured 4.4e-3 at 100x before the fix in simulation.hpp), break it.
    const double tolerance = 2.0 * u_max / disc().parameters.min_radius;
    CHECK(rel < tolerance);
    CHECK(ds < tolerance);
  }
}
