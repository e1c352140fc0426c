#pragma once
// Bond installation after packing: flat joints on the rock matrix, smooth joints on the weak
// planes, and the policy for contacts that form later. Spec dem.md §3.2, §3.7, §4.6, §6.1(7)–(9);
// paper [P] §3.1–3.3.
//
//  install_flat_joints: an FJ on every ball–ball pair with surface gap g_c < g_ratio·min(R_A, R_B)
//    ([P] §3.1). Type G (gapped, all elements unbonded) when g_c > 0; among the touching pairs
//    N_S = round(φ_s·N_base) chosen at random become type S (slit, unbonded), the rest type B
//    (bonded). With bond_gapped_pairs the pairs with a gap are not G but S/B candidates too,
//    installed with their notional surfaces in contact (g_ref = g_c, stress-free). N_base is the
//    number of all FJ contacts (spec §9 default; [P]: "10 % of the total number of contacts") or,
//    with slit_fraction_of_touching, of the touching ones (spec §3.2(3) flag). σ_c and c are drawn
//    per contact from independent Gaussians (mean, sd), redrawn while ≤ 0 (spec §0.1).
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
#include <unordered_map>
#include <vector>

namespace stratum::dem {

/// The simulation type of a bonded rock: linear (batch 0), flat joints, smooth joints.
using RockSimulation = Simulation<FlatJointBatch, SmoothJointBatch>;

/// How flat joints are installed ([P] Table 2; spec §3.2, §9).
struct FlatJointInstallation {
  double gap_ratio = 0.3;                 ///< g_ratio [-] ([P] Table 2)
  double slit_fraction = 0.1;             ///< φ_s [-] ([P] Table 2)
  bool slit_fraction_of_touching = false; ///< base of φ_s: false = all FJ contacts (spec §9)
  /// Pairs with a gap at installation (0 < g_c < g_ratio·min R). false (spec §3.2(2) [I], the
  /// reading of [P] Fig. 4): type G, all elements unbonded, the interface open by g_c, so the pair
  /// carries nothing until the gap closes. true (PFC's flat-jointed material: the installation gap
  /// picks the face neighbours and each interface starts with its notional surfaces in contact,
  /// initial surface gap g_0 = 0): the pair is a B or S candidate like a touching one, installed
  /// stress-free with g_ref = g_c (docs/validation_fj_audit.md).
  bool bond_gapped_pairs = false;
  /// Smooth joints on pairs with a gap (install_smooth_joints): true (spec §4.6(2)
  /// recommendation, a continuous joint): bonded, stress-free across the gap; false (PFC's
  /// smoothjoint `bond` default gap interval (−∞, 0]): installed unbonded, open by their gap.
  bool smooth_joint_bond_gapped_pairs = true;
  double tensile_strength_mean = 50e6; ///< σ̄_c mean [Pa] ([P] Table 2)
  double tensile_strength_sd = 10e6;   ///< σ̄_c standard deviation [Pa]
  double cohesion_mean = 50e6;         ///< τ̄_c (cohesion c) mean [Pa] ([P] Table 2)
  double cohesion_sd = 10e6;           ///< cohesion standard deviation [Pa]
  std::uint64_t strength_seed = 2;     ///< stream for the strengths
  std::uint64_t slit_seed = 3;         ///< stream for the slit selection

  /// Throws InvalidParameter naming the parameter: g_ratio < 0, φ_s outside [0, 1], means ≤ 0, sd <
  /// 0.
  void validate() const;
};

/// Counts of an installation (issue 3 "B/G/S counts are reported").
struct InstallationCounts {
  std::size_t n_flat_joints = 0; ///< FJ contacts installed (before SJ replacement)
  std::size_t n_bonded = 0, n_gapped = 0, n_slit = 0;
  std::size_t n_touching = 0;      ///< touching pairs among them
  std::size_t n_bonded_gapped = 0; ///< B contacts on pairs with a gap (bond_gapped_pairs only)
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
/// Pairs whose centre segment crosses a plane of `leave_joint_pairs` are left as they are (their
/// linear contact, if any, stays; install_smooth_joints bonds them later, the tunnel's
/// stress.bonding = "matrix_first"). Their strength and slit draws are still made and they count in
/// the slit base, so every FJ that is installed is the one install_flat_joints would install
/// without them; they do not count in the returned B/G/S counts or n_flat_joints.
InstallationCounts install_flat_joints(RockSimulation& sim, const FlatJointInstallation& inst,
                                       const std::vector<JointSet>& leave_joint_pairs = {});

/// Installs bonded smooth joints on every pair within gap_ratio·min(R) that crosses a plane of the
/// sets, replacing FJs; stores the sets in the SJ batch. Adds the SJ counts to `counts` and also
/// subtracts replaced FJs from its B/G/S counts (so they describe the FJs that remain).
/// With bond_gapped = false the pairs with a gap get an unbonded SJ instead (PFC's bond interval).
void install_smooth_joints(RockSimulation& sim, const std::vector<JointSet>& sets, double gap_ratio,
                           InstallationCounts& counts, bool bond_gapped = true);

/// New ball–ball contacts: linear, or unbonded SJ when the centre segment crosses a joint plane of
/// sim.batch<SmoothJointBatch>().joint_sets.
void use_rock_new_pair_policy(RockSimulation& sim);

/// The force every touching ball-ball linear contact carries at the current positions, by pair
/// (stable ids), in its contact frame (n̂ from id1 to id2, t̂ = k̂ × n̂; force on id2: F_n n̂ + F_s
/// t̂, compression positive). Recorded before install_flat_joints / install_smooth_joints replace
/// those contacts, for inherit_contact_forces.
struct LinearContactForces {
  struct Force {
    double normal = 0.0, shear = 0.0; ///< F_n, F_s [N/m]
  };
  std::unordered_map<PairKey, Force> by_pair;
};
LinearContactForces record_linear_contact_forces(const RockSimulation& sim);

/// What inherit_contact_forces changed.
struct InheritedForceCounts {
  std::size_t n_flat_joints = 0;              ///< FJs that took over a touching contact's force
  std::size_t n_smooth_joints = 0;            ///< SJs that did
  std::size_t n_smooth_joints_in_tension = 0; ///< of them, F·n̂_j < 0 (the joint starts in tension)
  /// Per particle (by stable id): the force and moment the replaced contacts exerted on it that no
  /// bond took over (the smooth joints' when they are left stress-free) [N/m, N m/m].
  std::vector<double> released_fx, released_fy, released_moment;
};

/// Bonds installed on a loaded assembly (the tunnel's in-situ stress) take over the force of the
/// contact they replace, so the assembly stays in the equilibrium it was in. Without it the smooth
/// joints, which start stress-free (δ_n = 0), and the flat joints' shear, which starts at zero,
/// drop every layer contact's force and all the contact shear at once (measured, issue 6: with the
/// paper's joint stiffness a quarter of the joints then break within ~50 steps). This is the
/// continuity PFC's parallel bond has (the linear part keeps its force, the bond adds stiffness).
///  - FJ (touching pairs): every element's shear force F_s / N_r (equal-width elements); the
///    normal force through the reference gap, g_ref = g_c + F_n / (k̄_n 2R̄), so that the element
///    overlap force k̄_n 2R̄ (g_ref − g_c) equals F_n = k_lin (−g_c) (g_ref = 0, option A of spec
///    dem.md §3.2, when the FJ and linear stiffnesses agree, as for every rock of [P] Table 5);
///  - SJ (touching bonded pairs), with smooth_joints: the force vector F = F_n n̂ + F_s t̂ in the
///    joint frame, δ_n = F·n̂_j / (k̄_n A), F_s = F·t̂_j. Without smooth_joints the SJs keep their
///    stress-free start and the force their contacts exerted on each particle (force and the
///    linear law's moment −d_i F_s) is returned in released_* for the caller to apply and remove
///    gradually (the tunnel's stress.bond_forces = "transfer").
/// Bonds on pairs that carried no force (gapped) keep their stress-free start. Strengths are not
/// touched: a bond whose inherited force exceeds its strength breaks at the first step and counts
/// as a crack like any other. The models' history is set with their set_history.
InheritedForceCounts inherit_contact_forces(RockSimulation& sim, const LinearContactForces& forces,
                                            bool smooth_joints = true);

/// How many bonded smooth joints would be over their strength if they carried the force of the
/// linear contact they replace (`forces`, recorded before the installation), resolved in the joint
/// frame: tension F·n̂_j ≤ −σ_c A, or shear |F·t̂_j| ≥ (c_b + (F·n̂_j / A) tan φ_b) A (the bonded
/// joint's break tests). A diagnostic of the in-situ state (the tunnel's installation cracks);
/// changes nothing.
struct OverstressedJoints {
  std::size_t n_loaded = 0; ///< bonded SJs whose pair carried a force
  std::size_t n_tension = 0, n_shear = 0;
};
OverstressedJoints count_overstressed_smooth_joints(const RockSimulation& sim,
                                                    const LinearContactForces& forces);

/// The layers as unbonded smooth joints before the bonding (the tunnel's stress.layer_contacts =
/// "smooth_joint"): the assembly is loaded with its layer contacts obeying the joint's residual
/// law (no tension, Coulomb sliding along the plane at μ_sj F_n), so it reaches the in-situ stress
/// in a state the layers can carry. Every pair within gap_ratio·min(R) whose centre segment
/// crosses a plane of `sets` becomes an unbonded SJ (replacing its linear contact) that takes over
/// that contact's force resolved in the joint frame (δ_n = max(F·n̂_j, 0) / (k̄_n A), F_s = F·t̂_j
/// capped at μ_sj of that normal force); the sets go to the SJ batch and the new-pair policy is
/// use_rock_new_pair_policy's. Returns the number of joints installed.
std::size_t install_unbonded_smooth_joints(RockSimulation& sim, const std::vector<JointSet>& sets,
                                           double gap_ratio);

/// Closure, shear force and joint normal of every closed (δ_n > 0) unbonded smooth joint, by pair,
/// and its force in the contact frame of the current positions (as record_linear_contact_forces
/// gives a linear contact's); recorded before the bonds replace them.
struct SmoothJointHistory {
  struct Entry {
    double closure = 0.0, shear = 0.0, nx = 0.0, ny = 0.0;
    LinearContactForces::Force contact_frame;
  };
  std::unordered_map<PairKey, Entry> by_pair;
};
SmoothJointHistory record_unbonded_smooth_joints(const RockSimulation& sim);

/// Bonded smooth joints of the pairs in `h` (same joint normal) take over the recorded closure and
/// shear force, so each carries exactly what the unbonded joint it replaces carried (the assembly
/// stays in equilibrium). The pairs whose bond is not such a joint (a flat joint now: the centres
/// no longer straddle the plane; or another plane) have their force added to `forces`, for
/// inherit_contact_forces as a linear contact's. Returns the number of joints set.
std::size_t restore_smooth_joint_history(RockSimulation& sim, const SmoothJointHistory& h,
                                         LinearContactForces& forces);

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
