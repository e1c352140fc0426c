// ctest-labels: model verification
// Issue 6 scenario item 3: the in-situ stress installation forms ~0 cracks, at λ != 1 too. The
// layered case θ = 45°, λ = 0.5 (σx = 15, σy = 30 MPa, the paper's Table 6 stresses and Table 5
// phyllite) at 16 cm grains (the default scene's 12 m region and 5 m tunnel; 5.8 cm is the slow
// test's), installation and a short coupled stage only. The layered default, stress.bonding =
// "matrix_first" (flat joints at the mean stress, layer contacts as unbonded smooth joints while
// the deviator is loaded, smooth joints bonded at the in-situ stress), against "in_situ" (every
// bond at the in-situ stress on the unbonded packing), which overstresses the oblique layer
// contacts of the force chains (docs/tunnel_validation.md §8.2, §17).
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace scenario_test;

namespace {
struct Installation {
  double cracks = 0.0, smooth_joints = 0.0, overstressed_shear = 0.0;
};
Installation install(const std::string& name, const std::string& bonding) {
  const auto dir = scratch_dir("tunnel_installation_" + name);
  const RunResult r =
      run_stratum("run " + std::string(STRATUM_SOURCE_DIR) +
                  "/cases/tunnel/theta45_lambda0.5.toml --out " + (dir / "out").string() +
                  " --quiet --set output.vtk=false --set 'dem.min_radius=\"8 cm\"'"
                  " --set solve.equilibrium_max_steps=500 --set solve.final_max_steps=1000" +
                  (bonding.empty() ? std::string() : " --set stress.bonding=" + bonding));
  INFO(r.output);
  // 3: the shortened final stage does not converge; the installation is complete.
  REQUIRE((r.exit_code == 0 || r.exit_code == 3));
  const std::string s = read_text(dir / "out" / "summary.json");
  const std::string kind = bonding.empty() ? "matrix_first" : bonding;
  CHECK(s.find("\"bonding\": \"" + kind + "\"") != std::string::npos);
  const auto ov = s.find("\"overstressed_joints_at_bonding\"");
  REQUIRE(ov != std::string::npos);
  // [loaded, tension, shear]
  const std::string arr = s.substr(s.find('[', ov) + 1, s.find(']', ov) - s.find('[', ov) - 1);
  return {json_number(s, "install_cracks"), json_number(s, "n_smooth_joints"),
          std::stod(arr.substr(arr.rfind(',') + 1))};
}
} // namespace

TEST_CASE("tunnel installation at lambda = 0.5: the layered default breaks ~0 joints") {
  const Installation d = install("default", "");
  const Installation o = install("in_situ", "in_situ");
  INFO("matrix_first: " << d.cracks << " cracks of " << d.smooth_joints << " SJs ("
                        << d.overstressed_shear << " over their shear strength at the bonding); "
                        << "in_situ: " << o.cracks << " of " << o.smooth_joints << " ("
                        << o.overstressed_shear << ")");
  REQUIRE(d.smooth_joints > 1500);
  // ~0: under 1 % of the joints (λ = 1 with "in_situ" breaks 0.2-0.5 %, §6.3, §9). Measured at
  // this grain size: 6 of 1,873 (0.32 %); at 5.8 cm 14 of 5,350 (0.26 %).
  CHECK(d.cracks < 0.01 * d.smooth_joints);
  // The joints start bonded in a state their law admits: the unbonded joints slid at μ_sj = 0.5,
  // under the bonded joint's c_b = 30 MPa unless σ_n > 60 MPa (measured: 2).
  CHECK(d.overstressed_shear < 0.005 * d.smooth_joints);
  // The comparison that makes the check meaningful: bonding every joint on the loaded unbonded
  // packing breaks 176 (9.4 %; 184 of 5,349 at 5.8 cm), as the overstress count predicts (126).
  CHECK(o.cracks > 0.05 * o.smooth_joints);
  CHECK(o.overstressed_shear > 0.05 * o.smooth_joints);
}

// stress.max_steps caps each servo stage. When the mean stress is not reached within it, the
// matrix is bonded there all the same (as "in_situ" bonds at its cap) and the deviator stage gets
// its own cap, so a layered rock never goes on unbonded. The 16 cm scene needs ~4,000 steps to
// settle at p; a cap of 1,000 stops the first stage early.
TEST_CASE("tunnel installation: the matrix is bonded when the first stage reaches its step cap") {
  const auto dir = scratch_dir("tunnel_installation_cap");
  const RunResult r =
      run_stratum("run " + std::string(STRATUM_SOURCE_DIR) +
                  "/cases/tunnel/theta45_lambda0.5.toml --out " + (dir / "out").string() +
                  " --quiet --set output.vtk=false --set 'dem.min_radius=\"8 cm\"'"
                  " --set stress.max_steps=1000 --set stress.bond_transfer_steps=500"
                  " --set solve.equilibrium_max_steps=200 --set solve.final_max_steps=200");
  INFO(r.output);
  REQUIRE((r.exit_code == 0 || r.exit_code == 3));
  const std::string s = read_text(dir / "out" / "summary.json");
  CHECK(json_number(s, "matrix_bond_install_step") == 1000);
  // Bonded: about two flat joints per particle (measured 6,349 for 3,333 particles; 6,345 when
  // the stage settles at step 4,101).
  CHECK(json_number(s, "n_flat_joints") > json_number(s, "n_particles"));
  CHECK(json_number(s, "n_smooth_joints") > 1500);
  // The deviator stage ran after it, capped at 1,000 steps of its own.
  CHECK(json_number(s, "install_steps") - json_number(s, "bond_hold_steps") > 1000);
  CHECK(json_number(s, "install_steps") - json_number(s, "bond_hold_steps") <= 2000);
}
