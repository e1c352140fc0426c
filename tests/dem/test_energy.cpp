// ctest-labels: verification
// Energy conservation (issue 2 verification test 2, spec dem.md §10.3): alpha = 0, no slip, an
// elastic assembly of >= 500 disks over 20,000 steps; the total energy must not drift.
#include "dem_test_util.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace stratum::dem;

namespace {
// The relaxed packing, brought to equilibrium (unbalanced-force ratio < 1e-6) and to rest.
std::unique_ptr<LinearSimulation> equilibrium_packing(std::size_t n, std::uint64_t seed) {
  auto sim = test::relaxed_packing(n, seed);
  for (int k = 0; k < 100000 && sim->unbalanced_force_ratio() > 1e-6; ++k)
    sim->step();
  auto& p = sim->particles();
  for (auto* v : {&p.vx, &p.vy, &p.omega})
    std::fill(v->begin(), v->end(), 0.0);
  return sim;
}

void perturb(ParticleStore& p, double v, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = v * (2.0 * test::uniform01(rng) - 1.0);
    p.vy[i] = v * (2.0 * test::uniform01(rng) - 1.0);
    p.omega[i] = v / p.radius[i] * (2.0 * test::uniform01(rng) - 1.0);
  }
}
} // namespace

TEST_CASE("energy: 600 elastic disks, alpha = 0, no slip, 20,000 steps (issue 2 test 2)") {
  auto sim = equilibrium_packing(600, 3);
  // No slip anywhere: huge friction on grains and walls; no damping.
  sim->linear_model().friction = 1e9;
  for (std::size_t w = 0; w < sim->walls().size(); ++w)
    sim->walls()[w].contact.friction = 1e9;
  sim->settings().local_damping = 0.0;
  // Random velocities of 0.01 m/s: vibration amplitude ~ v / omega ~ 1 nm, far below the ~0.1 um
  // overlaps at 7 MPa, so the loaded contacts stay closed (only rattlers touch and separate).
  perturb(sim->particles(), 0.01, 11);
  sim->step();
  const EnergyBudget e0 = sim->energy();
  const double total0 = e0.kinetic + e0.strain;
  double worst = 0.0, kin_mean = 0.0;
  const int n = 20000;
  for (int s = 0; s < n; ++s) {
    sim->step();
    worst = std::max(worst, std::abs(sim->energy().balance() - e0.balance()));
    kin_mean += sim->energy().kinetic / n;
  }
  const EnergyBudget& e1 = sim->energy();
  const double drift = std::abs(e1.balance() - e0.balance()) / total0;
  MESSAGE("energy drift after 20,000 steps = " << drift << " of the total energy (max deviation "
                                               << worst / total0
                                               << "; relative to the mean kinetic "
                                               << "energy: " << worst / kin_mean << ")");
  MESSAGE("kinetic " << e1.kinetic << " J/m, strain " << e1.strain << " J/m, slip/opening loss "
                     << e1.friction - e0.friction << " J/m");
  CHECK(drift < 1e-3);          // issue 2: total energy drift < 0.1 %
  CHECK(worst / total0 < 1e-3); // and no excursion beyond it at any step
  // Stricter: the error measured against the vibration energy alone. Rattlers that touch and
  // separate give O((omega dt)^2) errors per event; 10 % leaves room for them but not for a
  // missing energy term (which would be of the order of the kinetic energy itself).
  CHECK(worst / kin_mean < 0.1);
  CHECK(e1.damping == e0.damping); // alpha = 0: no damping loss at all
}

TEST_CASE("energy: damping and friction dissipation close the balance") {
  auto sim = equilibrium_packing(500, 5);
  sim->settings().local_damping = 0.3;
  perturb(sim->particles(), 0.05, 12); // enough to slip at the contacts that sit at mu F_n
  sim->step();
  const EnergyBudget e0 = sim->energy();
  sim->run(5000);
  const EnergyBudget& e1 = sim->energy();
  const double lost = (e1.damping - e0.damping) + (e1.friction - e0.friction);
  const double err = std::abs(e1.balance() - e0.balance()) / lost;
  MESSAGE("balance error with damping and slip = " << err << " of the dissipated energy (damping "
                                                   << e1.damping - e0.damping << ", friction "
                                                   << e1.friction - e0.friction << " J/m)");
  CHECK(e1.damping > e0.damping);
  CHECK(e1.friction > e0.friction);
  // 3 % (measured 1.2 %): the residual is the leapfrog error of slip onsets and contact events; a
  // missing or double-counted dissipation term shows as tens of percent (the elastic-loss form of
  // the slip work, (trial^2 - cap^2)/(2 k_s), gave ~30 %).
  CHECK(err < 0.03);
}

TEST_CASE("energy: run(n) evaluates the state energies on its last step, as n step() calls do") {
  // EnergyBudget: inside run(n) the kinetic and strain energies are skipped except on the last
  // step; the path integrals are summed every step. Both routes must then end in the same budget
  // and the same state, bit for bit (the skipped terms feed nothing else).
  auto a = equilibrium_packing(500, 7);
  auto b = equilibrium_packing(500, 7);
  for (auto* s : {a.get(), b.get()}) {
    s->settings().local_damping = 0.3;
    perturb(s->particles(), 0.05, 13);
  }
  a->run(777);
  for (int k = 0; k < 777; ++k)
    b->step();
  const EnergyBudget ea = a->energy(); // copies: the budget object is updated in place
  const EnergyBudget eb = b->energy();
  CHECK(ea.kinetic > 0.0);
  CHECK(ea.strain > 0.0);
  CHECK(ea.friction > 0.0);
  CHECK(ea.kinetic == eb.kinetic);
  CHECK(ea.strain == eb.strain);
  CHECK(ea.friction == eb.friction);
  CHECK(ea.damping == eb.damping);
  CHECK(ea.boundary == eb.boundary);
  CHECK(a->particles().x == b->particles().x);
  CHECK(a->particles().omega == b->particles().omega);
  // Inside a run the state energies keep the last snapshot: one more run(1) refreshes them.
  a->step(false);
  CHECK(a->energy().kinetic == ea.kinetic);
  CHECK(a->energy().damping != ea.damping);
  a->run(1);
  CHECK(a->energy().kinetic != ea.kinetic);
}
