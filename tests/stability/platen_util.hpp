#pragma once
// A small Brazilian disc for the hard cases (issue 9 items 2 and 3): genesis, bond installation
// with the paper's base rock ([P] Table 2, no weak planes) and the driver's platen test (spec
// dem.md §7), with the loading lengths scaled to the disc diameter.
#include "stability_util.hpp"

#include "platen_test.hpp"

#include <algorithm>
#include <memory>
#include <numbers>

namespace stability_test {

struct DiscRun {
  dem::GenesisReport genesis;
  driver::PlatenTestResult result;
  std::size_t n_particles = 0, n_cracks = 0;
  double sigma_t = 0.0; ///< 2 F_peak / (π D) [Pa] ([P] Eq. 1)
};

/// Loading of the Brazilian scenario (scenario_brazilian.cpp) scaled from its 50 mm reference disc
/// to diameter D: ramp 2 µm, travel limit 2 % of D, stop confirmation over 0.05 % of D. The platen
/// speed is the caller's.
inline driver::PlatenLoading disc_loading(double diameter, double platen_velocity) {
  driver::PlatenLoading L;
  const double scale = diameter / 50e-3;
  L.platen_velocity = platen_velocity;
  L.ramp_travel = 2e-6 * scale;
  L.max_travel = 0.02 * diameter;
  L.stop_confirm_travel = 5e-4 * diameter;
  L.max_steps = 400'000; // a hang guard: the discs here peak within ~1e4 steps
  return L;
}

/// Packs the disc (spec §6.1), installs the base rock's bonds and loads it between platens.
inline DiscRun run_disc(const dem::GenesisParameters& gp, const driver::PlatenLoading& loading) {
  DiscRun d;
  const dem::Packing pk = dem::pack_specimen(gp);
  dem::RockSpecimenParameters rp; // [P] Table 2 base rock; isotropic (no joint sets)
  d.genesis = pk.report;
  auto sim = dem::build_rock_specimen(pk, rp, d.genesis);
  dem::CrackLog log;
  const double mean_r = 0.5 * gp.min_radius * (1.0 + gp.radius_ratio);
  const auto region = dem::StressRegion::circle(gp.center_x, gp.center_y,
                                                std::min(5.0 * mean_r, 0.25 * gp.diameter));
  d.result = driver::run_platen_test(*sim, log, loading, gp.center_x, 0.6 * gp.diameter, region,
                                     nullptr, nullptr);
  d.n_particles = sim->particles().size();
  d.n_cracks = log.n_events();
  d.sigma_t = 2.0 * d.result.peak_force / (std::numbers::pi * gp.diameter);
  return d;
}

} // namespace stability_test
