// ctest-labels: integration
// Specimen genesis (issue 3 test 4; spec dem.md §6.1): the 50 mm Brazilian disc with R_min = 0.2
// mm, R_max/R_min = 1.66, porosity 0.16, locked-in stress 0.1 MPa; seeding; bad input.
#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/genesis.hpp"
#include "stratum/dem/parameter_check.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

using namespace stratum::dem;

TEST_CASE("genesis: 50 mm disc reaches porosity, particle count, isotropy and locked-in stress") {
  GenesisParameters gp; // defaults = the paper's disc (spec §0.4, §6.1, §9)
  gp.n_threads = 2;
  gp.verbose = true;
  const Packing pk = pack_specimen(gp);
  const GenesisReport& r = pk.report;
  std::printf("genesis 50 mm disc: %s\n", r.summary().c_str());
  // Spec §0.4: N ≈ (1 − n) A/(π<R²>) = 7,300 for these radii; the count is fixed by the formula
  // before packing, so ±2 % only allows the rounding of the estimate "about 7,300".
  CHECK(r.n_particles > 7150);
  CHECK(r.n_particles < 7450);
  CHECK(r.porosity > 0.15); // issue: 0.16 ± 0.01
  CHECK(r.porosity < 0.17);
  CHECK(r.fabric_ratio >= 0.9); // issue: fabric eigenvalue ratio in [0.9, 1.1] (λ_min/λ_max ≤ 1)
  CHECK(r.fabric_ratio <= 1.0);
  CHECK(std::abs(r.mean_stress - gp.locked_in_stress) <= 0.1 * gp.locked_in_stress); // issue: 10 %
  // A settled frictional 2D packing has z ≈ 3–4 counting rattlers as 0. The run-time-limited
  // genesis stops earlier (z ≈ 2.5 measured); z > 2 guards against an unjammed packing (z → 0),
  // which is what a wrong stress measurement or a collapsed servo produces.
  CHECK(r.mean_coordination > 2.0);
  // Coordination recounted independently from the positions (cell grid): touching = gap < 0.
  std::size_t n_touch = 0;
  double sum_fl = 0.0, max_ov = 0.0;
  {
    const double cell = 2.0 * gp.max_radius() * 1.01;
    std::map<std::pair<long, long>, std::vector<std::size_t>> grid;
    for (std::size_t i = 0; i < pk.x.size(); ++i) {
      grid[{std::lround(std::floor(pk.x[i] / cell)), std::lround(std::floor(pk.y[i] / cell))}]
          .push_back(i);
    }
    for (std::size_t i = 0; i < pk.x.size(); ++i) {
      const long cx = std::lround(std::floor(pk.x[i] / cell)),
                 cy = std::lround(std::floor(pk.y[i] / cell));
      for (long dx = -1; dx <= 1; ++dx) {
        for (long dy = -1; dy <= 1; ++dy) {
          auto it = grid.find({cx + dx, cy + dy});
          if (it == grid.end())
            continue;
          for (std::size_t j : it->second) {
            if (j <= i)
              continue;
            const double d = std::hypot(pk.x[j] - pk.x[i], pk.y[j] - pk.y[i]);
            if (d < pk.radius[i] + pk.radius[j]) {
              ++n_touch;
              const double kn = gp.effective_modulus * 2.0 * std::min(pk.radius[i], pk.radius[j]) /
                                (pk.radius[i] + pk.radius[j]);
              sum_fl += kn * (pk.radius[i] + pk.radius[j] - d) * d;
              max_ov = std::max(max_ov, (pk.radius[i] + pk.radius[j] - d) / pk.radius[i]);
            }
          }
        }
      }
    }
  }
  const double z = 2.0 * static_cast<double>(n_touch) / static_cast<double>(pk.x.size());
  std::printf(
      "recounted mean coordination %.4f, ball-ball mean stress %.4g Pa, max overlap/R %.3g\n", z,
      0.5 * sum_fl / gp.vessel_area(), max_ov);
  CHECK(std::abs(z - r.mean_coordination) < 1e-9);
  // Every particle stays inside the vessel.
  double worst = -1.0;
  for (std::size_t i = 0; i < pk.x.size(); ++i) {
    worst = std::max(worst, std::hypot(pk.x[i], pk.y[i]) + pk.radius[i] - 0.5 * gp.diameter);
  }
  CHECK(worst < 1e-3 * gp.min_radius); // wall overlap of a 0.1 MPa packing is ~1e-5 R

  // Bond installation, joints (β = 30°, 5 mm spacing) and release: the rest of the report.
  RockSpecimenParameters rp;
  rp.n_threads = 2;
  JointSet js;
  js.angle = 30.0 * 3.14159265358979323846 / 180.0;
  rp.joint_sets = {js};
  GenesisReport full = r;
  const auto t0 = std::chrono::steady_clock::now();
  const auto sim = build_rock_specimen(pk, rp, full);
  const double t_bond =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("bonded 50 mm disc: %s; installation + release %.2f s\n", full.summary().c_str(),
              t_bond);
  CHECK(full.n_bonded + full.n_gapped + full.n_slit == full.n_flat_joints);
  CHECK(full.n_smooth_joints > 0);
  // Touching pairs (B + S) are a large share of the FJ pairs of a jammed packing (≈ half here with
  // g_ratio = 0.3); an unjammed one would have almost only G contacts.
  CHECK(full.n_bonded + full.n_slit > 0.4 * static_cast<double>(full.n_flat_joints));
  // After the release the free specimen keeps a small locked-in stress carried by the bonds
  // (spec §6.1(8)): well below the 0.1 MPa of the vessel, and no bond broke on the way.
  CHECK(std::abs(full.mean_stress_after_release) < gp.locked_in_stress);
  std::size_t n_broken = 0;
  const auto& fj = sim->batch<FlatJointBatch>().model;
  for (std::size_t c = 0; c < fj.n_contacts(); ++c) {
    n_broken +=
        fj.type(c) == FlatJointType::bonded && fj.n_bonded_elements(c) < fj.n_elements() ? 1 : 0;
  }
  CHECK(n_broken == 0);
}

TEST_CASE("genesis: same seed gives the identical specimen; another seed another one") {
  GenesisParameters gp;
  gp.diameter = 12e-3; // ≈ 420 particles: the seeding, not the statistics, is under test
  gp.porosity_tolerance = 0.05;
  gp.stress_tolerance = 0.5;
  gp.n_threads = 1;
  const Packing a = pack_specimen(gp);
  gp.n_threads = 2; // and the thread count does not matter
  const Packing b = pack_specimen(gp);
  gp.seed = 7;
  const Packing c = pack_specimen(gp);
  REQUIRE(a.x.size() == b.x.size());
  bool identical = true;
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    identical = identical && a.x[i] == b.x[i] && a.y[i] == b.y[i] && a.radius[i] == b.radius[i];
  }
  CHECK(identical); // bitwise
  CHECK((c.x.size() != a.x.size() || c.x[0] != a.x[0]));
}

TEST_CASE("genesis: bad input names the parameter") {
  auto message = [](const GenesisParameters& gp) {
    try {
      pack_specimen(gp);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  GenesisParameters gp;
  gp.porosity = 0.05; // below the hexagonal limit 0.0931: no disc packing has it
  CHECK(message(gp).find("genesis.porosity [-] = 0.05: cannot be reached") != std::string::npos);
  gp = {};
  gp.porosity = 1.2;
  CHECK(message(gp).find("genesis.porosity") != std::string::npos);
  gp = {};
  gp.min_radius = -1e-3;
  CHECK(message(gp).find("genesis.min_radius [m] = -0.001") != std::string::npos);
  gp = {};
  gp.radius_ratio = 0.5;
  CHECK(message(gp).find("genesis.radius_ratio") != std::string::npos);
  gp = {};
  gp.locked_in_stress = 0.0;
  CHECK(message(gp).find("genesis.locked_in_stress [Pa] = 0") != std::string::npos);
  // A porosity a frictionless random packing cannot reach (it jams near 0.165): reported with the
  // value reached, after the attempt.
  gp = {};
  gp.diameter = 12e-3;
  gp.porosity = 0.11;
  gp.porosity_tolerance = 0.01;
  CHECK(message(gp).find("genesis.porosity [-] = 0.11: cannot be reached") != std::string::npos);
}
