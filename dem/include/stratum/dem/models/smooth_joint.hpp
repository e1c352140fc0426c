#pragma once
// Smooth-joint contact model (keyword `smooth_joint`), 2D. Spec dem.md §4; paper [P] §3.2.
//
// What it represents: a planar interface with a fixed orientation (the joint plane's normal n̂_j,
// not the branch direction) between two particles on opposite sides of a weak plane (bedding). It
// is linear elastic, bonded (tensile strength, cohesion, friction angle) or unbonded (Coulomb
// sliding with dilation), and carries no contact couple (spec §4.1).
//
// Equations (spec §4.3–4.5; compression positive, forces on particle 2):
//   R̄ = λ̄ min(R1, R2), A = 2R̄ (unit thickness), K_n = k̄_n A, K_s = k̄_s A       [k̄ in Pa/m]
//   Δu = v_rel,c dt at x_c;  Δδ_n = −Δu·n̂_j (closing positive), Δδ_s = Δu·t̂_j,  t̂_j = k̂ × n̂_j
//   δ_n += Δδ_n (total closure since installation, so an opened joint re-closes where it opened)
//   F_n = K_n δ_n,  F_s −= K_s Δδ_s
//   bonded:   F_n ≤ −σ_c A → tension break (F_n = F_s = 0); else |F_s| ≥ (c_b + (F_n/A) tanφ_b) A →
//             shear break, F_s capped at μ_sj max(F_n, 0)
//   unbonded: δ_n ≤ 0 → F = 0; |F_s| > μ_sj F_n → slide, slip = (|F_s| − μ_sj F_n)/K_s,
//             δ_n += slip tanψ (dilation), F_n = K_n δ_n
//   F2 = F_n n̂_j + F_s t̂_j acting at x_c: M2 = (x_c − x2) × F2, M1 = (x_c − x1) × (−F2) (PFC), or
//   M1 = M2 = 0 with `torque_at_contact_point = false` (YADE JCFpm variant, spec §4.5, §11.5).
//
// Parameters (SmoothJointParameters, SI): normal_stiffness k̄_n [Pa/m], shear_stiffness k̄_s [Pa/m],
// tensile_strength σ_c [Pa], cohesion c_b [Pa], friction_angle φ_b [rad], friction_coefficient μ_sj
// [-], dilation_angle ψ [rad], radius_multiplier λ̄ [-], torque_at_contact_point.
// History per contact: joint normal n̂_j (oriented from 1 to 2), area A, closure δ_n, shear force
// F_s, bonded flag and break mode.
//
// Assumptions and limits: small-strain mode (never deleted by the model; spec §4.1, §11.7); μ_sj is
// its own parameter (default 0.5) and is not tan φ_b (spec §4.7); bonded SJs start at δ_n = 0 (PFC
// sj_gap default, so an installed joint starts stress-free), new unbonded SJs at the projected
// overlap.
#include "stratum/dem/contact_kernel.hpp"
#include "stratum/dem/contact_store.hpp"
#include "stratum/dem/crack_log.hpp"
#include "stratum/dem/joint_set.hpp"
#include "stratum/dem/models/batch_kinematics.hpp"
#include "stratum/dem/models/model_parameter.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stratum::dem {

/// Model-wide smooth-joint parameters (spec §4, §5; defaults §4.7, §9; [P] Table 3 case 0).
struct SmoothJointParameters {
  double normal_stiffness = 1e14;          ///< k̄_n per unit area [Pa/m] ([P] Table 3)
  double shear_stiffness = 1e14;           ///< k̄_s per unit area [Pa/m] ([P] Table 3)
  double tensile_strength = 50e6;          ///< σ_c [Pa] ([P] Table 3 case 0)
  double cohesion = 50e6;                  ///< c_b [Pa] ([P] Table 3 case 0)
  double friction_angle = 0.0872664625997; ///< φ_b [rad] (5° = φ_r of Table 3, spec §0.1)
  double friction_coefficient = 0.5;   ///< μ_sj of the unbonded joint [-] (assumed, spec §4.7)
  double dilation_angle = 0.0;         ///< ψ [rad] (assumed, spec §4.7)
  double radius_multiplier = 1.0;      ///< λ̄, R̄ = λ̄ min(R1, R2) [-] (PFC default)
  bool torque_at_contact_point = true; ///< false: YADE JCFpm no-torque variant (spec §4.5)

  /// Throws InvalidParameter (naming the parameter, value and reason) for a bad value.
  void validate() const;
  /// Name, unit, default and doc of every parameter, in declaration order.
  static std::span<const ModelParameterInfo> info();
};

/// State of one smooth joint.
enum class SmoothJointState : std::uint8_t {
  bonded = 0,
  broken_tension = 1,
  broken_shear = 2,
  unbonded = 3, ///< created unbonded (a contact that formed after installation, spec §4.6(3))
};

/// The smooth-joint batch: model parameters plus per-contact state as structure-of-arrays.
class SmoothJointModel {
public:
  static constexpr std::string_view keyword = "smooth_joint";

  explicit SmoothJointModel(const SmoothJointParameters& parameters = {});

  const SmoothJointParameters& parameters() const { return p_; }
  std::size_t n_contacts() const { return area_.size(); }

  /// Adds a joint for the pair in its current configuration; (jnx, jny) is the joint plane's normal
  /// (either sense, flipped here so that n̂_j·(x2 − x1) ≥ 0, spec §4.2). Bonded joints start with
  /// δ_n = 0; unbonded ones with the overlap projected on n̂_j, δ_n = −g_c (n̂·n̂_j).
  std::size_t add_contact(const PairKinematics& k, double jnx, double jny, bool bonded);
  /// Re-initialises contact c as a new joint (all history reset), as add_contact does.
  void set_installation(std::size_t c, const PairKinematics& k, double jnx, double jny,
                        bool bonded);
  /// Keeps contacts keep[0], keep[1], ... in that order (keep[k] >= k; ContactBatch compaction).
  void keep_only(std::span<const std::uint32_t> keep);
  void clear();
  void reserve(std::size_t n);

  /// Force update of contact c over one step dt (spec §4.5). Appends a break to `breaks`. With
  /// track_energy, adds the energy lost by slip and breakage to `dissipated` [J/m] and, with
  /// track_strain (the steps that evaluate the state energies, UpdateContext::energy_snapshot),
  /// the stored elastic energy to `strain`.
  template <bool track_energy, bool track_strain = track_energy>
  inline ContactForce update(std::size_t c, const PairKinematics& k, double dt,
                             std::vector<BondBreak>& breaks, double& strain, double& dissipated);
  /// Force update without energy bookkeeping.
  ContactForce update(std::size_t c, const PairKinematics& k, double dt,
                      std::vector<BondBreak>& breaks) {
    double strain = 0.0, dissipated = 0.0;
    return update<false>(c, k, dt, breaks, strain, dissipated);
  }

  /// Spring stiffnesses for the critical timestep (spec §1.4): K_n = k̄_n A, K_s = k̄_s A, K_b = 0.
  void timestep_stiffness(std::size_t c, double& kn, double& ks, double& kb) const {
    kn = p_.normal_stiffness * area_[c];
    ks = p_.shear_stiffness * area_[c];
    kb = 0.0;
  }

  double joint_normal_x(std::size_t c) const { return njx_[c]; }
  double joint_normal_y(std::size_t c) const { return njy_[c]; }
  double area(std::size_t c) const { return area_[c]; }
  double closure(std::size_t c) const { return dn_[c]; }
  double shear_force(std::size_t c) const { return fs_[c]; }
  /// Sets contact c's history: normal closure δ_n [m] and shear force F_s [N/m] (a bond that
  /// takes over a loaded contact's force, dem::inherit_contact_forces).
  void set_history(std::size_t c, double closure, double shear_force) {
    dn_[c] = closure;
    fs_[c] = shear_force;
  }
  SmoothJointState state(std::size_t c) const { return state_[c]; }
  bool is_bonded(std::size_t c) const { return state_[c] == SmoothJointState::bonded; }

  /// Per-contact history under `prefix` (checkpoints, simulation_state.hpp).
  void save_state(const std::string& prefix, StateArchive& archive) const;
  void load_state(const std::string& prefix, const StateArchive& archive, std::size_t n_contacts);

private:
  SmoothJointParameters p_;
  double tan_phi_, tan_psi_;
  std::vector<double> njx_, njy_, area_, dn_, fs_;
  std::vector<SmoothJointState> state_;
};

template <bool track_energy, bool track_strain>
inline ContactForce SmoothJointModel::update(std::size_t c, const PairKinematics& k, double dt,
                                             std::vector<BondBreak>& breaks, double& strain,
                                             double& dissipated) {
  const ContactFrame f = make_frame(k);
  double ux, uy;
  relative_contact_velocity(k, f, ux, uy);
  const double njx = njx_[c], njy = njy_[c];
  const double tjx = -njy, tjy = njx;
  const double a = area_[c];
  const double kn = p_.normal_stiffness * a;
  const double ks = p_.shear_stiffness * a;
  double dn = dn_[c] - (ux * njx + uy * njy) * dt; // Δδ_n = −Δu·n̂_j (spec §4.4)
  const double fs_trial = fs_[c] - ks * (ux * tjx + uy * tjy) * dt;
  double fs = fs_trial;
  double fn = kn * dn;
  const double mu = p_.friction_coefficient;
  // Energy lost in this update: 0 elastic drop, 1 booked at the break, 2 open, 3 slip.
  [[maybe_unused]] int lost = 0;
  if (state_[c] == SmoothJointState::bonded) {
    if (fn <= -p_.tensile_strength * a) {
      lost = 1;
      state_[c] = SmoothJointState::broken_tension;
      if constexpr (track_energy) {
        dissipated += 0.5 * (fn * fn / kn + fs * fs / ks);
      }
      fn = 0.0;
      fs = 0.0;
      breaks.push_back({c, 0, CrackMode::smooth_joint_tension, f.xc, f.yc, njx, njy});
    } else if (std::abs(fs) >= (p_.cohesion + (fn / a) * tan_phi_) * a) {
      state_[c] = SmoothJointState::broken_shear;
      fs = std::copysign(std::min(std::abs(fs), mu * std::max(fn, 0.0)), fs);
      breaks.push_back({c, 0, CrackMode::smooth_joint_shear, f.xc, f.yc, njx, njy});
    }
  } else if (dn <= 0.0) {
    lost = 2;
    fn = 0.0;
    fs = 0.0;
  } else if (std::abs(fs) > mu * fn) {
    lost = 3;
    const double slip = (std::abs(fs) - mu * fn) / ks;
    fs = std::copysign(mu * fn, fs);
    dn += slip * tan_psi_; // dilation (spec §4.5)
    fn = kn * dn;
  }
  if constexpr (track_energy) {
    // Shear energy lost, as in linear_contact_force: an open joint releases the shear energy it
    // stored (its trial increment was never stored: booking ½ fs_trial²/ks charged ½ ks Δδ_s²
    // every step to every open joint, and a tension break booked its shear energy twice; issue 9
    // hard case 1); slip dissipates force × slip; a shear break releases the elastic drop. The
    // normal energy added by dilation is work of the particles and shows in the strain energy.
    if (lost == 2)
      dissipated += 0.5 * fs_[c] * fs_[c] / ks;
    else if (lost == 3)
      dissipated += std::abs(fs) * (std::abs(fs_trial) - std::abs(fs)) / ks;
    else if (lost == 0)
      dissipated += 0.5 * (fs_trial * fs_trial - fs * fs) / ks;
    if constexpr (track_strain) {
      if (fn != 0.0 || fs != 0.0)
        strain += 0.5 * (fn * fn / kn + fs * fs / ks);
    }
  }
  dn_[c] = dn;
  fs_[c] = fs;
  ContactForce out;
  out.fx = fn * njx + fs * tjx;
  out.fy = fn * njy + fs * tjy;
  if (p_.torque_at_contact_point) {
    lever_arm_moments(k, f, out);
  }
  return out;
}

/// The smooth-joint batch of a Simulation (ContactBatch, contact_store.hpp): pairs + model.
/// Contacts enter by installation (install_smooth_joints, bonded) or from the neighbour search
/// through the new-pair policy (unbonded, joint normal from the plane their centre segment crosses,
/// spec §4.6(3)).
struct SmoothJointBatch {
  static constexpr std::string_view keyword = SmoothJointModel::keyword;
  SmoothJointModel model;
  ContactPairs pairs;
  /// The joint planes; a contact added by the neighbour search takes the normal of the plane its
  /// centre segment crosses (or the branch normal if it crosses none).
  std::vector<JointSet> joint_sets;
  /// Bond breaks are recorded here (contact id = pair key of the stable ids) when set.
  CrackLog* crack_log = nullptr;
  /// An unbonded joint that is open (δ_n ≤ 0) with a surface gap above max(erase_gap_ratio, 0.5)·
  /// min(R) is erased (the neighbour search re-creates it unbonded if the pair comes back; half a
  /// radius keeps it from touching again before the next rebuild); < 0: never.
  double erase_gap_ratio = -1.0;

  void update(const ParticleStore& p, double dt, const UpdateContext& ctx, ForceSpan out,
              BatchEnergy& energy);
  /// The phases of update() (BlockedBatch, contact_store.hpp).
  std::size_t begin_update(const ParticleStore& p, double dt, const UpdateContext& ctx,
                           ForceSpan out);
  void update_block(std::size_t block);
  void end_update(const UpdateContext& ctx, BatchEnergy& energy);
  void stiffness(const ParticleStore& p, StiffnessSpan out) const;
  void add_contact(const NewPair& np, const ParticleStore& p);
  void keep_only(std::span<const std::uint32_t> keep);
  const std::vector<BondBreak>& last_breaks() const { return last_breaks_; }
  /// Pairs and model history under `prefix` (checkpoints, simulation_state.hpp).
  void save_state(const std::string& prefix, StateArchive& archive) const;
  void load_state(const std::string& prefix, const StateArchive& archive, std::size_t n_particles);

private:
  BlockedPass pass_;
  BondBlockResults blocks_;
  std::vector<BondBreak> last_breaks_;
};

} // namespace stratum::dem
