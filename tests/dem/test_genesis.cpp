// ctest-labels: integration
// Specimen genesis (issue 3 test 4; spec dem.md §6.1): the 50 mm Brazilian disc with R_min = 0.2
// mm, R_max/R_min = 1.66, porosity 0.16, locked-in stress 0.1 MPa; a coarse UCS box; bond
// installation on a packed disc; seeding; bad input.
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

namespace {

struct Recount {
  double mean_coordination = 0.0; ///< 2 N_touching(ball-ball)/N
  double ball_ball_stress = 0.0;  ///< (1/2A) Σ F·l over touching ball-ball pairs [Pa]
  double max_overlap = 0.0;       ///< largest overlap / R
};

// Touching pairs (gap < 0) recounted independently of the DEM core from the positions (cell grid).
Recount recount(const Packing& pk) {
  const GenesisParameters& gp = pk.parameters;
  const double cell = 2.0 * gp.max_radius() * 1.5; // floater growth may exceed R_max a little
  std::map<std::pair<long, long>, std::vector<std::size_t>> grid;
  auto key = [&](std::size_t i) {
    return std::pair<long, long>{std::lround(std::floor(pk.x[i] / cell)),
                                 std::lround(std::floor(pk.y[i] / cell))};
  };
  for (std::size_t i = 0; i < pk.x.size(); ++i)
    grid[key(i)].push_back(i);
  std::size_t n_touch = 0;
  Recount out;
  double sum_fl = 0.0;
  for (std::size_t i = 0; i < pk.x.size(); ++i) {
    const auto [cx, cy] = key(i);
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
            out.max_overlap =
                std::max(out.max_overlap, (pk.radius[i] + pk.radius[j] - d) / pk.radius[i]);
          }
        }
      }
    }
  }
  out.mean_coordination = 2.0 * static_cast<double>(n_touch) / static_cast<double>(pk.x.size());
  out.ball_ball_stress = 0.5 * sum_fl / gp.vessel_area();
  return out;
}

} // namespace

TEST_CASE("genesis: 50 mm disc reaches porosity, particle count, isotropy, stress, coordination") {
  GenesisParameters gp; // defaults = the paper's disc (spec §0.4, §6.1, §9)
  // One thread: results do not depend on it (tested below), and on a loaded 2-core machine two
  // OpenMP threads ran this 5× slower.
  gp.n_threads = 1;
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
  // A settled frictionless 2D packing is isostatic, z = 4 on its force-bearing particles, minus
  // the rattlers (≈ 5 %) and the rim's wall contacts, which 2 N_c/N does not count: z ≈ 3.6–3.7
  // measured. 3.3 separates it from an unsettled packing (the previous genesis gave 2.54).
  CHECK(r.mean_coordination >= 3.3);
  // Floater reduction (spec §6.1(6)) leaves < 5 % particles with < 3 contacts (≈ 4 % measured);
  // an unsettled packing has ≈ 30 %.
  CHECK(r.floater_fraction < 0.05);
  const Recount rc = recount(pk);
  std::printf(
      "recounted mean coordination %.4f, ball-ball mean stress %.4g Pa, max overlap/R %.3g\n",
      rc.mean_coordination, rc.ball_ball_stress, rc.max_overlap);
  CHECK(std::abs(rc.mean_coordination - r.mean_coordination) < 1e-9); // same count, other code
  // Every particle stays inside the vessel.
  double worst = -1.0;
  for (std::size_t i = 0; i < pk.x.size(); ++i) {
    worst = std::max(worst, std::hypot(pk.x[i], pk.y[i]) + pk.radius[i] - 0.5 * gp.diameter);
  }
  CHECK(worst < 1e-3 * gp.min_radius); // wall overlap of a 0.1 MPa packing is ~1e-5 R
}

TEST_CASE(
    "genesis: UCS box 50 x 100 mm (coarse particles) reaches porosity, stress, coordination") {
  GenesisParameters gp;
  gp.shape = VesselShape::rectangle;
  gp.width = 50e-3;
  gp.height = 100e-3;
  gp.min_radius = 0.8e-3; // ≈ 1,150 particles: the rectangle path, not the paper's resolution
  gp.porosity_tolerance = 0.015;
  gp.n_threads = 1;
  const Packing pk = pack_specimen(gp);
  const GenesisReport& r = pk.report;
  std::printf("genesis UCS box: %s\n", r.summary().c_str());
  // Flat walls leave a looser layer one particle thick along the 300 mm perimeter (≈ 12 % of the
  // particles at this size), so the porosity is ≈ 0.005–0.01 above that of the fine disc; 0.015
  // allows that and no more.
  CHECK(std::abs(r.porosity - gp.porosity) <= 0.015);
  CHECK(std::abs(r.mean_stress - gp.locked_in_stress) <= 0.1 * gp.locked_in_stress); // issue: 10 %
  CHECK(r.fabric_ratio >= 0.85); // 1,150 contacts' normals: sampling scatter ~ 2/sqrt(N_c) ≈ 0.05
  // As for the disc (z ≈ 3.6 settled), less the larger share of wall particles whose wall
  // contacts 2 N_c/N does not count.
  CHECK(r.mean_coordination >= 3.2);
  CHECK(r.floater_fraction < 0.06); // floater reduction leaves ≈ 4–5 % here (disc: < 5 %)
  const Recount rc = recount(pk);
  CHECK(std::abs(rc.mean_coordination - r.mean_coordination) < 1e-9); // same count, other code
  double worst = -1.0;
  for (std::size_t i = 0; i < pk.x.size(); ++i) {
    worst = std::max({worst, std::abs(pk.x[i]) + pk.radius[i] - 0.5 * gp.width,
                      std::abs(pk.y[i]) + pk.radius[i] - 0.5 * gp.height});
  }
  CHECK(worst < 1e-3 * gp.min_radius); // wall overlap of a 0.1 MPa packing is ~1e-5 R
}

TEST_CASE("genesis: bond installation and release on a packed 20 mm disc") {
  GenesisParameters gp;
  gp.diameter = 20e-3;          // ≈ 1,160 particles
  gp.porosity_tolerance = 0.02; // the rim's looser layer is a larger share of a small disc
  const Packing pk = pack_specimen(gp);
  RockSpecimenParameters rp;
  JointSet js;
  js.angle = 30.0 * 3.14159265358979323846 / 180.0;
  rp.joint_sets = {js};
  GenesisReport full = pk.report;
  const auto t0 = std::chrono::steady_clock::now();
  const auto sim = build_rock_specimen(pk, rp, full);
  const double t_bond =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("bonded 20 mm disc: %s; installation + release %.2f s\n", full.summary().c_str(),
              t_bond);
  CHECK(full.n_bonded + full.n_gapped + full.n_slit == full.n_flat_joints);
  CHECK(full.n_smooth_joints > 0);
  // Touching pairs (B + S) of a settled packing: z ≈ 3.6 touching against ≈ 5.5 FJ pairs per
  // particle with g_ratio = 0.3, so ≈ 65 %; an unjammed packing would have almost only G contacts.
  CHECK(full.n_bonded + full.n_slit > 0.5 * static_cast<double>(full.n_flat_joints));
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
  gp.diameter = 8e-3; // ≈ 190 particles: the seeding, not the statistics, is under test
  gp.porosity_tolerance = 0.05;
  gp.stress_tolerance = 0.5;
  gp.n_threads = 1;
  const Packing a = pack_specimen(gp);
  gp.n_threads = 2; // and the thread count does not matter: fixed, or changed per step
  gp.adaptive_threads = false;
  const Packing b = pack_specimen(gp);
  gp.adaptive_threads = true; // the ThreadGovernor's choice, which may switch between 1 and 2
  const Packing b2 = pack_specimen(gp);
  gp.seed = 7;
  const Packing c = pack_specimen(gp);
  for (const Packing* q : {&b, &b2}) {
    REQUIRE(a.x.size() == q->x.size());
    bool identical = true;
    for (std::size_t i = 0; i < a.x.size(); ++i) {
      identical =
          identical && a.x[i] == q->x[i] && a.y[i] == q->y[i] && a.radius[i] == q->radius[i];
    }
    CHECK(identical); // bitwise
    CHECK(a.report.n_steps == q->report.n_steps);
  }
  CHECK((c.x.size() != a.x.size() || c.x[0] != a.x[0]));
}

TEST_CASE("genesis: above the threaded-loop size the packing is the same on 1 and 2 threads") {
  // The FIRE velocity update and the density-scaled masses (update_timestep_) run on threads
  // from threaded_loop_min_size (4,096) particles on; the 8 mm disc above stays below that. A 40 mm
  // disc has 4,653 particles; short relaxations keep it to about a second (the packing's quality is
  // not under test, so the tolerances are loose).
  GenesisParameters gp;
  gp.diameter = 40e-3;
  gp.max_relax_steps = 300;
  gp.max_stress_iterations = 4;
  gp.stress_tolerance = 0.5;
  gp.porosity_tolerance = 0.05;
  gp.adaptive_threads = false;
  gp.n_threads = 1;
  const Packing a = pack_specimen(gp);
  gp.n_threads = 2;
  const Packing b = pack_specimen(gp);
  REQUIRE(a.x.size() >= threaded_loop_min_size);
  REQUIRE(a.x.size() == b.x.size());
  CHECK(a.x == b.x); // bitwise
  CHECK(a.y == b.y);
  CHECK(a.radius == b.radius);
  CHECK(a.report.n_steps == b.report.n_steps);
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
  gp = {};
  gp.max_floater_growth = 0.0;
  CHECK(message(gp).find("genesis.max_floater_growth [-] = 0") != std::string::npos);
  gp = {};
  gp.check_interval = 0;
  CHECK(message(gp).find("genesis.check_interval") != std::string::npos);
  // A porosity a frictionless random packing cannot reach (it jams near 0.165–0.17): reported
  // with the value reached, after the attempt.
  gp = {};
  gp.diameter = 12e-3;
  gp.porosity = 0.11;
  gp.porosity_tolerance = 0.01;
  CHECK(message(gp).find("genesis.porosity [-] = 0.11: cannot be reached") != std::string::npos);
  // The error names the target for a driver to translate into its case key.
  try {
    pack_specimen(gp);
    FAIL("no GenesisError");
  } catch (const GenesisError& e) {
    CHECK(e.parameter() == "porosity");
    CHECK(e.value() == 0.11);
    CHECK(e.unit() == "-");
    CHECK(e.reason().rfind("cannot be reached", 0) == 0);
  }
}
