// ctest-labels: stability
// Issue 9 hard case 3 (spec dem.md §1.6, §2, §6.1, §7.2): a packing confined at 100 MPa, and a
// Brazilian platen speed of 1 m/s. Each must end in a correct dynamic result or a clear warning
// that the test is no longer quasi-static (with the measured imbalance), never in a blow-up.
#include "platen_util.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

using namespace stratum;
using namespace stability_test;

namespace {

// Largest ball-ball overlap / R_min of the pair and largest ball-wall overlap / R, recomputed from
// the positions (independent of the contact code).
double max_overlap_ratio(const dem::SimulationCore& sim) {
  const auto& p = sim.particles();
  double worst = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = std::hypot(p.x[j] - p.x[i], p.y[j] - p.y[i]);
      const double ov = p.radius[i] + p.radius[j] - d;
      if (ov > 0.0)
        worst = std::max(worst, ov / std::min(p.radius[i], p.radius[j]));
    }
    for (std::size_t w = 0; w < sim.walls().size(); ++w) {
      double qx, qy;
      if (!sim.walls().closest_point(w, p.x[i], p.y[i], qx, qy))
        continue;
      const double ov = p.radius[i] - std::hypot(p.x[i] - qx, p.y[i] - qy);
      if (ov > 0.0)
        worst = std::max(worst, ov / p.radius[i]);
    }
  }
  return worst;
}

} // namespace

TEST_CASE("extreme loading: a packing confined at 100 MPa is installed, stable and settles") {
  // Genesis (spec §6.1) of an 8 mm disc with σ0 = 100 MPa instead of 0.1 MPa, at its default
  // stress tolerance (10 %), then the packing back in its frictionless vessel, as genesis left it.
  const double sigma = 100e6, estar = 30e9;
  dem::GenesisParameters gp = small_disc_parameters(8e-3, 0.2e-3, 1.66, 3);
  gp.locked_in_stress = sigma;
  gp.stress_tolerance = 0.1;
  const dem::Packing pk = dem::pack_specimen(gp);
  dem::LinearSimulation sim;
  sim.linear_model() = dem::LinearModel{estar, gp.stiffness_ratio, 0.0};
  for (std::size_t i = 0; i < pk.x.size(); ++i)
    sim.particles().add(pk.x[i], pk.y[i], pk.radius[i], gp.density);
  sim.walls().add_vessel("vessel", gp.center_x, gp.center_y, 0.5 * gp.diameter,
                         dem::LinearModel{estar, gp.stiffness_ratio, 0.0});
  sim.settings().local_damping = 0.7;
  sim.run(200); // contact forces of the confined state
  const dem::Stress2D st = sim.measure_stress(dem::StressRegion::circle(
      gp.center_x, gp.center_y, 0.5 * gp.diameter + 0.01 * gp.min_radius));
  const double mean = 0.5 * (st.xx + st.yy);
  const double overlap = max_overlap_ratio(sim);
  MESSAGE("100 MPa packing: genesis " << pk.report.mean_stress / 1e6 << " MPa in "
                                      << pk.report.n_steps << " steps, confined mean stress "
                                      << mean / 1e6 << " MPa, max overlap " << overlap << " R");
  // Genesis stops within its 10 % stress tolerance (spec §6.1(5)); the confined packing keeps it
  // (measured over the vessel area, vessel contacts included, as genesis does): 2 % allows for the
  // 200 damped steps of settling, not for a packing that loses or gains confinement.
  CHECK(std::abs(pk.report.mean_stress - sigma) < 0.1 * sigma);
  CHECK(std::abs(mean - pk.report.mean_stress) < 0.02 * pk.report.mean_stress);
  // Mean contact force ≈ σ π R / (Z (1 − n)) ≈ 0.93 σ R for Z = 4, n = 0.16, so the mean overlap
  // is ≈ 0.93 σ/E* = 0.3 % of R. The linear contact law is a small-overlap model; 10 % of R is the
  // usual limit of its validity (a contact model losing stiffness, or a timestep letting
  // particles interpenetrate, gives overlaps of order R).
  CHECK(overlap < 0.1);

  // Undamped shake inside the fixed vessel at 100 MPa.
  sim.settings().local_damping = 0.0;
  shake(sim.particles(), 0.05, 3);
  sim.step();
  const dem::EnergyBudget e0 = sim.energy();
  const double E0 = e0.kinetic + e0.strain;
  double worst = 0.0, worst_balance = 0.0;
  for (int s = 0; s < 3000; ++s) {
    sim.step();
    const auto& e = sim.energy();
    worst = std::max(worst, (e.kinetic + e.strain) / E0);
    worst_balance = std::max(worst_balance, std::abs(e.balance() - e0.balance()) / E0);
  }
  MESSAGE("100 MPa packing, undamped shake over 3000 steps: max energy ratio "
          << worst << ", max energy-balance error " << worst_balance << " E0");
  CHECK(all_finite(sim.particles()));
  // The vessel is at rest and the grains frictionless, so kinetic + strain is conserved; a few
  // 1e-3 above 1 is the leapfrog error of contacts that open or close in a step (test_energy).
  CHECK(worst < 1.01);
  // Balance closed by the friction and damping terms (test_energy: < 3 % of what is dissipated;
  // here < 1 % of the total energy, which is 99 % strain at 100 MPa).
  CHECK(worst_balance < 0.01);

  // Damped again, it returns to static equilibrium (spec §6.1(4): ratio < 1e-4).
  sim.settings().local_damping = 0.7;
  std::uint64_t n = 0;
  for (; n < 40000 && !(n > 0 && n % 100 == 0 && sim.unbalanced_force_ratio() < 1e-4); ++n)
    sim.step();
  MESSAGE("100 MPa packing: back to ratio " << sim.unbalanced_force_ratio() << " in " << n
                                            << " damped steps");
  CHECK(sim.unbalanced_force_ratio() < 1e-4);
}

TEST_CASE("extreme loading: a bonded disc packed at 100 MPa is released without a blow-up") {
  // Locked-in stress 1000x the paper's (σ0 = 0.1 MPa): the bonds are installed on a packing at
  // 100 MPa and the vessel is removed at once (spec §6.1(8)). The stored strain energy (≈ σ²/E
  // per area) is released dynamically; bonds (σ_c = 50 MPa) may break, but the run must finish.
  dem::GenesisParameters gp = small_disc_parameters(8e-3, 0.2e-3, 1.66, 3);
  gp.locked_in_stress = 100e6;
  gp.stress_tolerance = 0.1;
  const dem::Packing pk = dem::pack_specimen(gp);
  dem::RockSpecimenParameters rp;
  dem::GenesisReport rep = pk.report;
  std::unique_ptr<dem::RockSimulation> sim;
  std::string error;
  try {
    sim = dem::build_rock_specimen(pk, rp, rep);
  } catch (const std::exception& e) {
    error = e.what();
  }
  REQUIRE_MESSAGE(error.empty(), error);
  MESSAGE("100 MPa locked in: genesis mean stress "
          << pk.report.mean_stress / 1e6 << " MPa, "
          << "after release " << rep.mean_stress_after_release / 1e6 << " MPa, " << rep.n_bonded
          << " bonded FJ");
  CHECK(std::abs(pk.report.mean_stress - gp.locked_in_stress) <
        gp.stress_tolerance * gp.locked_in_stress); // genesis reached its σ0 (spec §6.1(5))
  CHECK(all_finite(sim->particles()));
  // Released and relaxed: the mean stress of a free specimen falls to what the bonds lock in; it
  // cannot exceed the packing stress (it would if the release had pumped energy in).
  CHECK(std::abs(rep.mean_stress_after_release) < pk.report.mean_stress);
}

TEST_CASE("extreme loading: platens at 1 m/s give a clear not-quasi-static warning, no blow-up") {
  const double D = 8e-3;
  const dem::GenesisParameters gp = small_disc_parameters(D, 0.2e-3, 1.66, 2);
  // Quasi-static reference: 0.01 m/s (spec §1.6, ~300 P-wave transits to the peak; the number
  // of transits to the peak, ε_peak c / 2v, does not depend on D).
  const DiscRun slow = run_disc(gp, disc_loading(D, 0.01));
  // 1 m/s: both platens close at 2 m/s, i.e. 4.6 um per P-wave transit of the disc (8 mm at
  // ~3.5 km/s), more than the ~2.4 um of travel to the peak: the disc cannot equilibrate.
  const DiscRun fast = run_disc(gp, disc_loading(D, 1.0));
  for (const DiscRun* d : {&slow, &fast}) {
    const auto& q = d->result.quasi_static;
    std::string w;
    for (const auto& s : q.warnings)
      w += " [" + s + "]";
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "%s: sigma_t %.3g MPa, %lld steps, stop %s, platen imbalance %.3g, ratio %.3g, "
                  "kinetic/strain %.3g, cracks %zu; warnings:%s",
                  d == &slow ? "0.01 m/s" : "1 m/s", d->sigma_t * 1e-6,
                  static_cast<long long>(d->result.steps), d->result.stop_reason.c_str(),
                  q.force_balance_error_max, q.unbalanced_ratio_mean, q.kinetic_to_strain_max,
                  d->n_cracks, w.c_str());
    MESSAGE(buf);
    CHECK(d->result.peak_force > 0.0);
    CHECK(std::isfinite(d->result.peak_force));
  }
  const auto& qs = slow.result.quasi_static;
  const auto& qf = fast.result.quasi_static;
  // Spec §1.6 check 1: < 2 % force imbalance before the peak at the quasi-static speed.
  CHECK(qs.force_balance_error_max < driver::PlatenLoading{}.balance_tolerance);
  // At 1 m/s the imbalance exceeds the tolerance and the run says so, with the measured number.
  CHECK(qf.force_balance_error_max > driver::PlatenLoading{}.balance_tolerance);
  bool warned = false;
  for (const auto& s : qf.warnings) {
    if (s.find("not quasi-static") == std::string::npos)
      continue;
    char measured[32];
    std::snprintf(measured, sizeof measured, "%.3g", qf.force_balance_error_max);
    warned = s.find(measured) != std::string::npos;
  }
  CHECK(warned);
  // The dynamic result is not a quasi-static strength, but it is a bounded one: the peak stress
  // of a disc loaded faster than its transit time overshoots by inertia (dynamic increase factors
  // of rock reach 2-5 at high rates, and here there is no time to equilibrate at all); 20x would
  // mean a numerical, not an inertial, overshoot.
  CHECK(fast.sigma_t < 20.0 * slow.sigma_t);
}
