// ctest-labels: stability
// Issue 9 hard case 1 (spec dem.md §1.4, §3.8, §4.3, §10.3): smooth-joint stiffness from 1e10 to
// 1e15 Pa/m and flat-joint moduli from 1 to 200 GPa. The automatic timestep must keep every run
// stable: the energy stays bounded and no particle moves faster than a physical bound.
//
// Set-up: a small bonded disc (D = 8 mm, ≈ 190 particles, FJ matrix with 10 % slits, three
// horizontal smooth-joint planes), released from its vessel and relaxed by build_rock_specimen,
// then shaken with random velocities of 0.05 m/s and run undamped (α = 0) for 3000 steps at the
// automatic timestep. The two ends of each range are combined with each other too (the worst
// stiffness contrast: SJ 1e15 Pa/m on FJ 1 GPa is K_SJ/K_FJ ≈ 500).
//
// Physical speed bound. With α = 0 and no external work the mechanical energy E(t) = kinetic +
// strain can only fall (slip and bond breaks dissipate), so every particle obeys ½ m_i v_i² ≤ E0.
// Leapfrog conserves the time-centred energy ½ m v₋·v₊ + strain (the form the simulation books);
// the half-step kinetic energy ½ m v₊² exceeds it by at most 1/(1 − (ω dt/2)²). Gershgorin on the
// stiffness matrix gives ω_max² ≤ 2 max_i K_tr,i/m_i, and the automatic dt = 0.8 min_i
// sqrt(m_i/K_tr,i) (§1.4), so ω_max dt ≤ 0.8 √2 = 1.13 and the factor is ≤ 1/(1 − 0.32) = 1.47.
// Hence |v_i| ≤ v_bound,i = sqrt(2 · 1.47 E0 / m_i) in any stable run; an unstable one exceeds it
// exponentially.
#include "stability_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

using namespace stratum;
using namespace stability_test;

namespace {

const dem::Packing& disc() {
  static const dem::Packing pk = dem::pack_specimen(small_disc_parameters(8e-3, 0.2e-3, 1.66));
  return pk;
}

struct RunFigures {
  double dt = 0.0;
  double max_energy_ratio = 0.0; ///< max_t (kinetic + strain)(t) / E0
  double max_speed_ratio = 0.0;  ///< max_t,i |v_i| / v_bound,i
  double dissipated = 0.0;       ///< friction + breaks over the run / E0
  double balance_error = 0.0;    ///< max_t |balance(t) − balance(0)| / E0 (EnergyBudget)
  std::size_t n_smooth_joints = 0;
  std::size_t n_steps = 0;
};

std::unique_ptr<dem::RockSimulation> build(double fj_modulus, double sj_stiffness) {
  dem::RockSpecimenParameters rp;
  // The linear model of new contacts follows the FJ modulus (spec §5: E_c = Ē_c), so the range
  // covers every contact kind; the platen/vessel walls are gone after the release.
  rp.particle_contact.effective_modulus = fj_modulus;
  rp.flat_joint.effective_modulus = fj_modulus;
  rp.smooth_joint.normal_stiffness = sj_stiffness;
  rp.smooth_joint.shear_stiffness = sj_stiffness;
  dem::JointSet js;
  js.angle = 0.5 * std::numbers::pi; // horizontal planes (β = 90°)
  js.spacing = 2e-3;                 // three planes cross the 8 mm disc
  rp.joint_sets.push_back(js);
  dem::GenesisReport rep = disc().report;
  auto sim = dem::build_rock_specimen(disc(), rp, rep);
  REQUIRE(rep.n_smooth_joints > 0);
  return sim;
}

// Undamped shake at the automatic timestep (or at `fixed_dt` if > 0).
RunFigures shake_run(dem::RockSimulation& sim, double fixed_dt = 0.0, int n_steps = 3000) {
  RunFigures r;
  sim.settings().local_damping = 0.0;
  sim.settings().track_energy = true;
  sim.settings().timestep = fixed_dt;
  sim.request_timestep_update();
  auto& p = sim.particles();
  shake(p, 0.05, 7);
  sim.step();
  const dem::EnergyBudget e0 = sim.energy();
  const double E0 = e0.kinetic + e0.strain;
  r.dt = sim.timestep();
  for (int s = 0; s < n_steps; ++s) {
    sim.step();
    const dem::EnergyBudget& e = sim.energy();
    r.max_energy_ratio = std::max(r.max_energy_ratio, (e.kinetic + e.strain) / E0);
    r.balance_error = std::max(r.balance_error, std::abs(e.balance() - e0.balance()) / E0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double v = std::hypot(p.vx[i], p.vy[i]);
      const double bound = std::sqrt(2.0 * 1.47 * E0 / p.mass[i]);
      r.max_speed_ratio = std::max(r.max_speed_ratio, v / bound);
    }
    ++r.n_steps;
  }
  r.dissipated = (sim.energy().friction - e0.friction) / E0;
  r.n_smooth_joints = sim.batch<dem::SmoothJointBatch>().pairs.size();
  return r;
}

} // namespace

TEST_CASE("stiffness range: SJ 1e10..1e15 Pa/m x FJ 1..200 GPa at the automatic timestep") {
  struct Combo {
    double fj, sj;
  };
  std::vector<Combo> combos;
  for (double sj : {1e10, 1e11, 1e12, 1e13, 1e14, 1e15})
    combos.push_back({30e9, sj}); // SJ range on the paper's matrix ([P] Table 2)
  for (double fj : {1e9, 10e9, 100e9, 200e9})
    combos.push_back({fj, 1e14}); // FJ range with the Table 3 joints
  for (double fj : {1e9, 200e9})
    for (double sj : {1e10, 1e15})
      combos.push_back({fj, sj}); // the corners: largest contrasts either way
  double worst_energy = 0.0, worst_speed = 0.0, worst_balance = 0.0;
  for (const Combo& c : combos) {
    auto sim = build(c.fj, c.sj);
    const RunFigures r = shake_run(*sim);
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "FJ E* = %6.3g GPa, SJ k = %7.1e Pa/m: dt = %.3e s, %zu steps, max energy ratio "
                  "%.6f, max |v|/v_bound %.4f, dissipated %.3f E0, balance error %.3f E0",
                  c.fj * 1e-9, c.sj, r.dt, r.n_steps, r.max_energy_ratio, r.max_speed_ratio,
                  r.dissipated, r.balance_error);
    MESSAGE(buf);
    CHECK(all_finite(sim->particles()));
    // The time-centred energy of leapfrog is conserved up to the O((ω dt)²) error of contacts that
    // open or close within a step; a few 1e-3 is that error (test_energy: 1e-3 over 20,000 steps).
    // An unstable mode grows by orders of magnitude within 3000 steps.
    CHECK(r.max_energy_ratio < 1.01);
    CHECK(r.max_speed_ratio <= 1.0); // the bound derived at the top of this file
    // The energy budget closes: what kinetic + strain lose is booked as slip/break dissipation.
    // The residual is the O(dt) error of flat-joint elements that open, close or start to slip
    // part-way through a step (their integrals use the end-of-step gap): ~10 % of the dissipated
    // energy, at most ~0.1 E0 here. Before the fix of issue 9 in flat_joint.hpp / smooth_joint.hpp
    // (open gapped elements booked ½ k_s Δδ_s² of "friction" every step) it was 3–20 E0.
    CHECK(r.balance_error < 0.15);
    worst_energy = std::max(worst_energy, r.max_energy_ratio);
    worst_speed = std::max(worst_speed, r.max_speed_ratio);
    worst_balance = std::max(worst_balance, r.balance_error);
  }
  MESSAGE("stiffness range: worst max energy ratio "
          << worst_energy << ", worst |v|/v_bound " << worst_speed << ", worst balance error "
          << worst_balance << " E0 over " << combos.size() << " runs");
}

TEST_CASE("stiffness range: the timestep follows the joint stiffness (and ignoring it blows up)") {
  auto soft = build(30e9, 1e10);
  const RunFigures rs = shake_run(*soft, 0.0, 200);
  auto stiff = build(30e9, 1e15);
  const RunFigures ra = shake_run(*stiff, 0.0, 200);
  MESSAGE("automatic dt: " << rs.dt << " s with SJ 1e10 Pa/m, " << ra.dt << " s with SJ 1e15 Pa/m");
  // The SJ springs of 1e15 Pa/m are K = k 2R̄ ≈ 4e11 N/m against the FJ's ≈ 2.3e10 N/m, so on a
  // joint particle K_tr grows by a factor of several and dt must fall by its square root; a
  // timestep blind to the SJ stiffness would not move.
  CHECK(ra.dt < 0.5 * rs.dt);
  // The PFC estimate is conservative by ~3 (test_timestep: critical ≈ 3 dt_auto on a packing), so
  // twice the soft specimen's dt is still stable for it, but not for the stiff joints.
  const double dt_test = 2.0 * rs.dt;
  auto soft2 = build(30e9, 1e10);
  const RunFigures rs2 = shake_run(*soft2, dt_test, 3000);
  MESSAGE("SJ 1e10 Pa/m at 2x its automatic dt: max energy ratio " << rs2.max_energy_ratio);
  CHECK(rs2.max_energy_ratio < 1.01); // as in the range test above
  auto blind = build(30e9, 1e15);
  std::string message;
  try {
    shake_run(*blind, dt_test, 3000);
  } catch (const dem::SimulationError& e) {
    message = e.what();
  }
  MESSAGE("SJ 1e15 Pa/m at the same dt: " << message.substr(0, 200));
  // The run must stop with an error naming the step and the particle (project rule), not run on.
  REQUIRE(!message.empty());
  CHECK(message.find("step ") != std::string::npos);
  CHECK(message.find("particle ") != std::string::npos);
}
