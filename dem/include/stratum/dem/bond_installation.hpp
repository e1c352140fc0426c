#pragma once
// Bond installation after packing: flat joints on the rock matrix, smooth joints on the weak
// planes, and the policy for contacts that form later. Spec dem.md §3.2, §3.7, §4.6, §6.1(7)–(9);
// paper [P] §3.1–3.3.
//
//  install_flat_joints: an FJ on every ball–ball pair with surface gap g_c < g_ratio·min(R_A, R_B)
//    ([P] §3.1). Type G (gapped, all elements unbonded) when g_c > 0; among the touching pairs
//    N_S = round(φ_s·N_base) chosen at random become type S (slit, unbonded), the rest type B
//    (bonded). N_base is the number of all FJ contacts (spec §9 default; [P]: "10 % of the total
//    number of contacts") or, with slit_fraction_of_touching, of the touching ones (spec §3.2(3)
//    flag). σ_c and c are drawn per contact from independent Gaussians (mean, sd), redrawn while ≤
//    0 (spec §0.1).
//  install_smooth_joints: every pair within the installation gap whose centre-to-centre segment
//    crosses a joint plane becomes a bonded SJ with that plane's normal (gapped pairs included, so
//    the joint is continuous, spec §4.6(2)); its FJ (if any) is removed.
//  use_rock_new_pair_policy: contacts that form later get the linear model (Table 2 "particle"
//    parameters, set in sim.linear_model()), except pairs whose centre segment crosses a joint
//    plane, which get an unbonded smooth joint (spec §3.7, §4.6(3)).
// All random choices use their own seeded streams and visit pairs in (id1, id2) order, so the same
// packing and seeds give the same installation for any thread count.
#include "stratum/dem/genesis.hpp"
#include "stratum/dem/joint_set.hpp"
#include "stratum/dem/models/flat_joint.hpp"
#include "stratum/dem/models/smooth_joint.hpp"
#include "stratum/dem/simulation.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace stratum::dem {

/// The simulation type of a bonded rock: linear (batch 0), flat joints, smooth joints.
using RockSimulation = Simulation<FlatJointBatch, SmoothJointBatch>;

/// How flat joints are installed ([P] Table 2; spec §3.2, §9).
struct FlatJointInstallation {
  double gap_ratio = 0.3;                 ///< g_ratio [-] ([P] Table 2)
  double slit_fraction = 0.1;             ///< φ_s [-] ([P] Table 2)
  bool slit_fraction_of_touching = false; ///< base of φ_s: false = all FJ contacts (spec §9)
  double tensile_strength_mean = 50e6;    ///< σ̄_c mean [Pa] ([P] Table 2)
  double tensile_strength_sd = 10e6;      ///< σ̄_c standard deviation [Pa]
  double cohesion_mean = 50e6;            ///< τ̄_c (cohesion c) mean [Pa] ([P] Table 2)
  double cohesion_sd = 10e6;              ///< cohesion standard deviation [Pa]
  std::uint64_t strength_seed = 2;        ///< stream for the strengths
  std::uint64_t slit_seed = 3;            ///< stream for the slit selection

  /// Throws InvalidParameter naming the parameter: g_ratio < 0, φ_s outside [0, 1], means ≤ 0, sd <
  /// 0.
  void validate() const;
};

/// Counts of an installation (issue 3 "B/G/S counts are reported").
struct InstallationCounts {
  std::size_t n_flat_joints = 0; ///< FJ contacts installed (before SJ replacement)
  std::size_t n_bonded = 0, n_gapped = 0, n_slit = 0;
  std::size_t n_touching = 0; ///< touching pairs among them
  std::size_t n_smooth_joints = 0, n_smooth_joints_gapped = 0;
};

/// Pairs (storage indices, i1 has the smaller stable id) with surface gap < gap_ratio·min(R),
/// sorted by stable ids; found with a cell grid from the current positions.
struct InstallationPair {
  std::uint32_t id1, id2;
  double gap;
};
std::vector<InstallationPair> find_installation_pairs(const ParticleStore& particles,
                                                      double gap_ratio);

/// Installs flat joints (see the top of this file). The FJ model parameters are those of
/// sim.batch<FlatJointBatch>().model. Returns the B/G/S counts.
InstallationCounts install_flat_joints(RockSimulation& sim, const FlatJointInstallation& inst);

/// Installs bonded smooth joints on every pair within gap_ratio·min(R) that crosses a plane of the
/// sets, replacing FJs; stores the sets in the SJ batch. Adds the SJ counts to `counts` and also
/// subtracts replaced FJs from its B/G/S counts (so they describe the FJs that remain).
void install_smooth_joints(RockSimulation& sim, const std::vector<JointSet>& sets, double gap_ratio,
                           InstallationCounts& counts);

/// New ball–ball contacts: linear, or unbonded SJ when the centre segment crosses a joint plane of
/// sim.batch<SmoothJointBatch>().joint_sets.
void use_rock_new_pair_policy(RockSimulation& sim);

/// Everything build_rock_specimen needs besides the packing.
struct RockSpecimenParameters {
  LinearModel particle_contact{30e9, 2.5, 0.5}; ///< new contacts ([P] Table 2 "particle")
  FlatJointParameters flat_joint;
  FlatJointInstallation installation;
  SmoothJointParameters smooth_joint;
  std::vector<JointSet> joint_sets; ///< empty: an isotropic (unjointed) specimen
  int n_threads = 1;
  int max_release_steps = 3000;          ///< cap on the relaxation after the walls are removed
  double release_ratio_tolerance = 1e-3; ///< unbalanced-force ratio that ends the relaxation
};

/// Spec §6.1(7)–(9): a RockSimulation with the packing's particles (same stable ids), FJs and SJs
/// installed, the new-pair policy set, no walls, relaxed with real masses. Fills the bond part of
/// `report` (B/G/S, SJ counts, mean stress after release).
std::unique_ptr<RockSimulation> build_rock_specimen(const Packing& packing,
                                                    const RockSpecimenParameters& parameters,
                                                    GenesisReport& report);

} // namespace stratum::dem
