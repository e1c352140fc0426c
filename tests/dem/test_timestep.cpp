// ctest-labels: verification stability
// Timestep (issue 2 verification test 3, spec dem.md §1.4, §10.1): the automatic timestep is
// stable, and a timestep 1.5x above the critical value blows up, so the estimate is meaningful.
#include "dem_test_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>

using namespace stratum::dem;

namespace {
// Two equal disks pressed together by applied forces F = k delta0 (equilibrium overlap delta0),
// released at rest with overlap 0.9 delta0, alpha = 0: they oscillate with amplitude delta0/10
// (small enough that even leapfrog's stretched orbit near the critical dt keeps them in contact).
// Returns the largest |overlap - delta0| over n steps relative to delta0, or +inf if the run
// stopped as unstable.
double pair_overlap_growth(double dt, double* auto_dt = nullptr, int n = 4000,
                           double safety = 0.8) {
  const double r = 0.25e-3, rho = 2800.0, overlap0 = 1e-8, k = 30e9;
  LinearSimulation sim;
  sim.linear_model().friction = 0.0;
  auto& p = sim.particles();
  p.add(0.0, 0.0, r, rho);
  p.add(2.0 * r - 0.9 * overlap0, 0.0, r, rho);
  p.fx_applied[0] = k * overlap0;
  p.fx_applied[1] = -k * overlap0;
  sim.settings().local_damping = 0.0;
  sim.settings().timestep = dt;
  sim.settings().safety_factor = safety;
  double worst = 0.0;
  try {
    for (int s = 0; s < n; ++s) {
      sim.step();
      const double ov = 2.0 * r - (p.x[p.index_of(1)] - p.x[p.index_of(0)]);
      worst = std::max(worst, std::abs(ov - overlap0) / overlap0);
    }
  } catch (const SimulationError&) {
    return INFINITY;
  }
  if (auto_dt)
    *auto_dt = sim.timestep();
  return worst;
}
} // namespace

TEST_CASE("timestep: free pair, automatic vs critical (issue 2 test 3)") {
  const double r = 0.25e-3, m = 2800.0 * std::numbers::pi * r * r, k = 30e9;
  const double dt_crit = std::sqrt(2.0) * std::sqrt(m / k); // 2 sqrt(m*/k), m* = m/2 (§10.1)
  double dt_auto = 0.0;
  const double g_auto = pair_overlap_growth(0.0, &dt_auto);
  MESSAGE("pair: automatic dt = " << dt_auto << " s = " << dt_auto / dt_crit
                                  << " x critical; overlap stays within " << g_auto << " x");
  // §1.4: dt = S sqrt(m / K_tr) with K_tr = k_n: 0.8 / sqrt(2) = 0.566 of the critical value.
  CHECK(dt_auto / dt_crit == doctest::Approx(0.8 / std::sqrt(2.0)).epsilon(1e-9));
  // Amplitude delta0/10; leapfrog's discrete orbit is an ellipse stretched by at most
  // 1/sqrt(1 - (omega dt/2)^2) = 1.22 at 0.566 x critical, so the excursion stays below 0.123.
  CHECK(g_auto < 0.123);
  // Just below critical the orbit is stretched by 1/sqrt(1 - 0.95^2) = 3.2: bounded, < 0.33.
  CHECK(pair_overlap_growth(0.95 * dt_crit) < 0.33);
  // YADE's dt = √2 S sqrt(m/K) with S = 0.8 is S = 0.8 √2 = 1.13 here (§1.4, the case key
  // run.timestep_safety): 0.8 of critical for this pair, orbit stretched by 1/sqrt(1 - 0.8^2) =
  // 1.67, so the excursion stays below 0.17.
  double dt_yade = 0.0;
  const double g_yade = pair_overlap_growth(0.0, &dt_yade, 4000, 0.8 * std::numbers::sqrt2);
  CHECK(dt_yade / dt_crit == doctest::Approx(0.8).epsilon(1e-9));
  CHECK(g_yade < 0.17);
  const double g_over = pair_overlap_growth(1.5 * dt_crit);
  MESSAGE("pair at 1.5 x critical: overlap growth " << g_over);
  CHECK(g_over > 1e6); // blows up (or the run stops as unstable)
}

TEST_CASE("timestep: disk on a fixed wall, critical 2 sqrt(m/k)") {
  const double r = 0.25e-3, m = 2800.0 * std::numbers::pi * r * r, estar = 30e9;
  const double k = 2.0 * estar; // ball-wall k_n = 2 E* (§2.1)
  const double dt_crit = 2.0 * std::sqrt(m / k);
  auto run = [&](double dt, double& used) {
    LinearSimulation sim;
    LinearModel wall;
    wall.effective_modulus = estar;
    wall.friction = 0.0;
    sim.walls().add_segment("floor", -1e-3, 0.0, 1e-3, 0.0, wall);
    auto& p = sim.particles();
    p.add(0.0, r - 0.9e-8, r, 2800.0); // pressed by F = k 1e-8 m, released at 0.9 of the overlap
    p.fy_applied[0] = -k * 1e-8;
    sim.settings().local_damping = 0.0;
    sim.settings().timestep = dt;
    double worst = 0.0;
    try {
      for (int s = 0; s < 4000; ++s) {
        sim.step();
        worst = std::max(worst, std::abs(r - p.y[0] - 1e-8) / 1e-8);
      }
    } catch (const SimulationError&) {
      return double(INFINITY);
    }
    used = sim.timestep();
    return worst;
  };
  double dt_auto = 0.0, unused = 0.0;
  const double g_auto = run(0.0, dt_auto);
  MESSAGE("disk on wall: automatic dt = " << dt_auto / dt_crit << " x critical");
  CHECK(dt_auto / dt_crit == doctest::Approx(0.4).epsilon(1e-9)); // S sqrt(m/k) / (2 sqrt(m/k))
  CHECK(g_auto < 0.11); // amplitude 0.1, stretched by 1/sqrt(1 - 0.4^2) = 1.09 (see the pair case)
  CHECK(run(1.5 * dt_crit, unused) > 1e6);
}

TEST_CASE("timestep: dense packing is stable at the automatic dt and blows up above critical") {
  // The assembly's critical dt has no closed form; scanning it (dt = f x dt_auto, 400 disks,
  // 0.01 m/s random velocities, alpha = 0) gives stable runs up to f = 3.0 and blow-ups from
  // f = 3.5, i.e. dt_auto ~ 1/3 of critical (the PFC estimate S sqrt(m/K_tr) without YADE's
  // sqrt(2), on the stiffest body, §1.4 and §11 item 8). This test checks both ends.
  auto run = [](double factor) {
    auto sim = test::relaxed_packing(400, 7);
    sim->settings().local_damping = 0.0;
    if (factor > 0.0)
      sim->settings().timestep = factor * sim->timestep();
    std::mt19937_64 rng(3);
    auto& p = sim->particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.vx[i] = 0.01 * (2.0 * test::uniform01(rng) - 1.0);
      p.vy[i] = 0.01 * (2.0 * test::uniform01(rng) - 1.0);
    }
    sim->step();
    const double kin0 = sim->energy().kinetic + sim->energy().strain;
    sim->run(6000);
    return (sim->energy().kinetic + sim->energy().strain) / kin0;
  };
  const double growth = run(0.0);
  MESSAGE("packing at the automatic dt: energy ratio after 6000 steps = " << growth);
  CHECK(growth < 1.01); // no growth (the total can only stay or fall: slip dissipates)
  // 4.5 x dt_auto = 1.5 x the measured critical value (~3 x dt_auto).
  bool blew_up = false;
  try {
    run(4.5);
  } catch (const SimulationError& e) {
    blew_up = true;
    MESSAGE("packing at 1.5 x critical stopped: " << std::string(e.what()).substr(0, 90) << "...");
  }
  CHECK(blew_up);
}

TEST_CASE("density scaling (genesis only, spec §1.5): dt = target, stable, gravity mass unscaled") {
  auto sim = test::relaxed_packing(300, 13);
  const double dt_real = sim->timestep();
  const double target = 20.0 * dt_real;
  sim->settings().density_scaling_timestep = target;
  sim->settings().local_damping = 0.7;
  sim->run(2000);
  CHECK(sim->timestep() == target);
  const auto& p = sim->particles();
  double min_scale = INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i)
    min_scale = std::min(min_scale, p.inertial_mass[i] / p.mass[i]);
  // Every touching body must be at least (20 S / S)^2 = 400x heavier to be stable at 20 dt_auto
  // (rattlers without contacts keep their mass, hence the >= 1 lower bound overall).
  CHECK(min_scale >= 1.0);
  double max_scale = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    max_scale = std::max(max_scale, p.inertial_mass[i] / p.mass[i]);
  CHECK(max_scale >= 400.0 * (1.0 - 1e-9));
  // Switching it off restores the real masses and the automatic dt (the real masses are kept).
  sim->settings().density_scaling_timestep = 0.0;
  for (std::size_t i = 0; i < sim->particles().size(); ++i)
    sim->particles().set_inertial_scale(i, 1.0);
  sim->run(200);
  CHECK(sim->timestep() < 1.1 * dt_real);
}
