#pragma once
// Flat-joint contact model (keyword `flat_joint`), 2D. Spec dem.md §3; paper [P] §3.1.
//
// What it represents: a finite flat interface of half-length R̄ = λ·min(R1, R2) centred on the
// contact point x_c and lying along the tangent t̂, split into N_r elements of width w = 2R̄/N_r.
// Each element is bonded (carries tension, shear and bending up to its strength) or unbonded
// (compression only, Coulomb friction). A fully broken interface keeps its width, so under
// compression N it still resists relative rotation with a moment up to N·R̄ (spec §3.1, §3.7). Unit
// out-of-plane thickness.
//
// Equations (spec §3.3–3.8b; normal force positive in compression, forces on particle 2):
//   k_n = E*/(R1 + R2), k_s = k_n/κ*                                    per-area stiffness [Pa/m]
//   g_s = g_c − g_ref, θ_b += (ω2 − ω1)·dt, u(ξ) = θ_b ξ − g_s         overlap along the interface
//   bonded element:    F_n^e = k_n w u(ξ_e),  M^e = −k_n [u(ξ_e) w ξ_e + θ_b w³/12]
//   unbonded element:  p = k_n max(u, 0) integrated in closed form, also when u changes sign inside
//                      the element (root ξ0 = g_s/θ_b; F = ½ k_n u_max ℓ at ξ0 + ⅔(ξ_end − ξ0))
//   shear:             F_s^e −= k_s w Δδ_s,  Δδ_s = Δu·t̂ (same for every element in 2D)
//   breakage (bonded): tension if −F_n^e/w ≥ σ_c (checked first), else shear if |F_s^e|/w ≥ c + σ
//   tanφ unbonded shear:    |F_s^e| ≤ μ F_n^e (zero when open) F2 = F_n n̂ + F_s t̂ at x_c;  M2 =
//   (x_c − x2) × F2 + M_c,  M1 = (x_c − x1) × (−F2) − M_c
//
// Parameters (FlatJointParameters, SI): effective_modulus E* [Pa], stiffness_ratio κ* [-],
// friction_coefficient μ of unbonded elements [-], friction_angle φ [rad], radius_multiplier λ [-],
// n_elements N_r [-]; per contact: tensile_strength σ_c [Pa], cohesion c [Pa] (drawn at
// installation). History per contact: θ_b, and per element (stride N_r): state (bonded / broken in
// tension / broken in shear / never bonded), shear force F_s^e, last normal force F_n^e.
//
// Assumptions and limits: small strain (the interface frame follows the branch each step; R̄ is
// fixed at installation); reference gap option A of spec §3.2(4) by default (g_ref = 0, so touching
// contacts start with the packing's compressive overlap force); a broken element never re-bonds;
// after a shear break the element's shear force is capped at μ F_n (PFC 5 behaviour, spec §11.4)
// unless `shear_break_drops_to_zero` is set (PFC ≥ 6 with fj_resmode 0); when an element breaks in
// tension its force for that step is zero and its neighbours pick the load up next step (spec §3.8b
// caveat).
#include "stratum/dem/contact_kernel.hpp"
#include "stratum/dem/contact_store.hpp"
#include "stratum/dem/crack_log.hpp"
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

/// Model-wide flat-joint parameters (spec §3.3, §5; defaults §9 and Table 2 of [P]).
struct FlatJointParameters {
  double effective_modulus = 30e9;   ///< Ē_c, bond effective modulus E* [Pa] ([P] Table 2)
  double stiffness_ratio = 2.5;      ///< κ* = k_n/k_s [-] ([P] Table 2)
  double friction_coefficient = 0.5; ///< μ of unbonded elements [-] (spec §0.1: particle μ)
  double friction_angle = 0.0872664625997; ///< φ in τ_c = c + σ tanφ [rad] (5° = φ_r, spec §0.1)
  double radius_multiplier = 1.0;          ///< λ, R̄ = λ min(R1, R2) [-] (PFC default, spec §9)
  int n_elements = 2;                      ///< N_r, elements per interface [-] (spec §3.3)
  bool shear_break_drops_to_zero = false; ///< true: PFC ≥ 6 fj_resmode 0 (spec §3.6)
  bool stress_free_installation = false;  ///< true: g_ref = min(g_c, 0) (option B, spec §3.2)

  /// Throws InvalidParameter (naming the parameter, value and reason) for a bad value.
  void validate() const;
  /// Name, unit, default and doc of every parameter, in declaration order.
  static std::span<const ModelParameterInfo> info();
};

/// Initial microstructural type of a flat-joint contact ([P] §3.1 Fig. 4, spec §3.2).
enum class FlatJointType : std::uint8_t {
  bonded = 0, ///< B: touching, all elements bonded
  gapped = 1, ///< G: not touching at installation, all elements unbonded
  slit = 2,   ///< S: touching, all elements unbonded (pre-existing crack)
};

/// State of one interface element (spec §3.9).
enum class FlatJointElementState : std::uint8_t {
  bonded = 0,
  broken_tension = 1,
  broken_shear = 2,
  never_bonded = 3,
};

/// Normal force and moment (about x_c, on particle 2) of one element spanning [a, b] (spec §3.5).
struct ElementResultant {
  double fn = 0.0; ///< normal force [N/m], compression positive
  double m = 0.0;  ///< moment on particle 2 about the contact point [N m/m]
};

/// Bonded element (or unbonded and fully closed): the linear traction k_n u(ξ) integrated exactly.
inline ElementResultant flat_joint_bonded_element(double a, double b, double theta_b, double gs,
                                                  double kn) {
  const double w = b - a;
  const double xe = 0.5 * (a + b);
  const double ue = theta_b * xe - gs;
  return {kn * w * ue, -kn * (ue * w * xe + theta_b * w * w * w * (1.0 / 12.0))};
}

/// Unbonded element: traction k_n max(u(ξ), 0), closed form also when u changes sign in [a, b].
inline ElementResultant flat_joint_unbonded_element(double a, double b, double theta_b, double gs,
                                                    double kn) {
  const double ua = theta_b * a - gs;
  const double ub = theta_b * b - gs;
  if (ua >= 0.0 && ub >= 0.0) {
    return flat_joint_bonded_element(a, b, theta_b, gs, kn);
  }
  if (ua <= 0.0 && ub <= 0.0) {
    return {};
  }
  // u changes sign strictly inside (a, b), so theta_b != 0: triangular traction from the root xi0
  // to the closed end, resultant at its centroid (2/3 of the way from the root).
  const double xi0 = gs / theta_b;
  const double xend = ub > 0.0 ? b : a;
  const double umax = ub > 0.0 ? ub : ua;
  const double ell = std::abs(xend - xi0);
  const double fn = 0.5 * kn * umax * ell;
  const double xstar = xi0 + (2.0 / 3.0) * (xend - xi0);
  return {fn, -fn * xstar};
}

/// The flat-joint batch: model parameters plus per-contact state as structure-of-arrays.
class FlatJointModel {
public:
  static constexpr std::string_view keyword = "flat_joint";

  explicit FlatJointModel(const FlatJointParameters& parameters = {});

  const FlatJointParameters& parameters() const { return p_; }
  int n_elements() const { return nr_; }
  std::size_t n_contacts() const { return rbar_.size(); }

  /// Adds a contact for the pair in its current configuration and returns its batch index. The
  /// interface radius, stiffness and reference gap are fixed now (spec §3.2–3.3). B contacts start
  /// with all elements bonded, G and S contacts with all elements never bonded. Strengths are per
  /// contact [Pa]; they are checked (> 0) here.
  std::size_t add_contact(const PairKinematics& k, FlatJointType type, double tensile_strength,
                          double cohesion);
  /// Re-initialises contact c as a new installation of the given type and strengths (all history
  /// reset; used after Simulation::install_contact, spec §3.2).
  void set_installation(std::size_t c, const PairKinematics& k, FlatJointType type,
                        double tensile_strength, double cohesion);
  /// Keeps contacts keep[0], keep[1], ... in that order (keep[k] >= k; ContactBatch compaction).
  void keep_only(std::span<const std::uint32_t> keep);
  void clear();
  void reserve(std::size_t n);

  /// Force update of contact c over one step dt (spec §3.8b). Appends element breaks to `breaks`.
  /// With track_energy, adds the contact's stored elastic energy to `strain` and the energy lost
  /// by slip and breakage in this update to `dissipated` [J/m].
  template <bool track_energy, bool track_strain = track_energy>
  inline ContactForce update(std::size_t c, const PairKinematics& k, double dt,
                             std::vector<BondBreak>& breaks, double& strain, double& dissipated);
  /// Force update without energy bookkeeping.
  ContactForce update(std::size_t c, const PairKinematics& k, double dt,
                      std::vector<BondBreak>& breaks) {
    double strain = 0.0, dissipated = 0.0;
    return update<false>(c, k, dt, breaks, strain, dissipated);
  }
  /// The batch loop (FlatJointBatch::update): update() of the contacts [begin, end), whose pairs
  /// are (i1[c], i2[c]), with the forces stored in `out` (4 doubles per contact, ForceSpan) and,
  /// when erase_gap_ratio >= 0, erase[c] = 1 for a contact that FlatJointBatch's deletion rule
  /// removes (returns true if any). Bitwise the same forces, history, breaks (in contact order) and
  /// energy sums (added in contact and element order) as update() called contact by contact; with
  /// N_r = 2 and no state energy it runs two contacts at a time (flat_joint.cpp).
  template <bool track_energy, bool track_strain>
  bool update_contacts(std::size_t begin, std::size_t end, const ParticleStore& p,
                       const std::uint32_t* i1, const std::uint32_t* i2, double dt,
                       double erase_gap_ratio, std::uint8_t* erase, double* out,
                       std::vector<BondBreak>& breaks, double& strain, double& dissipated);

  /// Spring stiffnesses for the critical timestep (spec §3.8): K_n = k_n 2R̄, K_s = k_s 2R̄,
  /// K_b = k_n (2R̄)³/12, used even when the interface is partly open (conservative).
  void timestep_stiffness(std::size_t c, double& kn, double& ks, double& kb) const {
    const double len = 2.0 * rbar_[c];
    kn = kn_[c] * len;
    ks = kn_[c] * inv_kappa_ * len;
    kb = kn_[c] * len * len * len / 12.0;
  }

  // Read access to the per-contact state (output, tests, checkpoints).
  FlatJointType type(std::size_t c) const { return type_[c]; }
  double interface_radius(std::size_t c) const { return rbar_[c]; }
  double normal_stiffness(std::size_t c) const { return kn_[c]; }
  double shear_stiffness(std::size_t c) const { return kn_[c] * inv_kappa_; }
  double tensile_strength(std::size_t c) const { return sigma_c_[c]; }
  double cohesion(std::size_t c) const { return coh_[c]; }
  double reference_gap(std::size_t c) const { return g_ref_[c]; }
  double bend_rotation(std::size_t c) const { return theta_b_[c]; }
  FlatJointElementState element_state(std::size_t c, int e) const {
    return state_[c * static_cast<std::size_t>(nr_) + static_cast<std::size_t>(e)];
  }
  double element_shear_force(std::size_t c, int e) const {
    return fs_[c * static_cast<std::size_t>(nr_) + static_cast<std::size_t>(e)];
  }
  /// Sets contact c's history: reference gap g_ref [m] and every element's shear force [N/m] (a
  /// bond that takes over a loaded contact's force, dem::inherit_contact_forces).
  void set_history(std::size_t c, double reference_gap, double element_shear_force) {
    g_ref_[c] = reference_gap;
    const auto n = static_cast<std::size_t>(nr_);
    for (std::size_t e = 0; e < n; ++e)
      fs_[c * n + e] = element_shear_force;
  }
  /// Number of bonded elements of contact c.
  int n_bonded_elements(std::size_t c) const;
  /// True while any element is bonded.
  bool is_bonded(std::size_t c) const { return n_bonded_elements(c) > 0; }

  /// Per-contact and per-element history under `prefix` (checkpoints, simulation_state.hpp); load
  /// checks that the archive has n_contacts contacts of this model's n_elements.
  void save_state(const std::string& prefix, StateArchive& archive) const;
  void load_state(const std::string& prefix, const StateArchive& archive, std::size_t n_contacts);

private:
  void keep_first_(std::size_t n_keep);
  template <bool track_energy, bool track_strain>
  bool update_one_(std::size_t c, const ParticleStore& p, std::uint32_t a, std::uint32_t b,
                   double dt, double erase_gap_ratio, std::uint8_t* erase, double* out,
                   std::vector<BondBreak>& breaks, double& strain, double& dissipated);
  template <bool track_energy, bool track_strain>
  bool update_two_lanes_(std::size_t begin, std::size_t end, const ParticleStore& p,
                         const std::uint32_t* i1, const std::uint32_t* i2, double dt,
                         double erase_gap_ratio, std::uint8_t* erase, double* out,
                         std::vector<BondBreak>& breaks, double& strain, double& dissipated);

  FlatJointParameters p_;
  int nr_;
  double tan_phi_;
  double mu_;
  // per contact
  double inv_nr_, inv_kappa_;
  std::vector<double> rbar_, kn_, sigma_c_, coh_, g_ref_, theta_b_;
  std::vector<FlatJointType> type_;
  // per element, stride nr_
  std::vector<FlatJointElementState> state_;
  std::vector<double> fs_;
};

// Elastic energy of one element's normal traction, ½ k_n ∫ u² over the loaded part of [a, b].
inline double flat_joint_element_normal_energy(double a, double b, double theta_b, double gs,
                                               double kn, bool bonded) {
  const double ua = theta_b * a - gs, ub = theta_b * b - gs;
  if (bonded || (ua >= 0.0 && ub >= 0.0)) {
    return 0.5 * kn * (b - a) * (ua * ua + ua * ub + ub * ub) * (1.0 / 3.0);
  }
  if (ua <= 0.0 && ub <= 0.0) {
    return 0.0;
  }
  const double umax = ub > 0.0 ? ub : ua;
  const double ell = std::abs((ub > 0.0 ? b : a) - gs / theta_b);
  return 0.5 * kn * umax * umax * ell * (1.0 / 3.0);
}

template <bool track_energy, bool track_strain>
inline ContactForce FlatJointModel::update(std::size_t c, const PairKinematics& k, double dt,
                                           std::vector<BondBreak>& breaks, double& strain,
                                           double& dissipated) {
  const ContactFrame f = make_frame(k);
  double ux, uy;
  relative_contact_velocity(k, f, ux, uy);
  const double dds = (ux * f.tx + uy * f.ty) * dt; // Δδ_s, spec §3.4
  const double thb = theta_b_[c] + (k.w2 - k.w1) * dt;
  theta_b_[c] = thb;
  const double gs = f.gap - g_ref_[c];
  const double rb = rbar_[c];
  const double kn = kn_[c];
  const double w = 2.0 * rb * inv_nr_;
  const double ksw = kn * inv_kappa_ * w;
  // Divisions hoisted out of the element loop (they dominated its cost): 1/ksw for the energies,
  // and the strength tests below are written on forces (σ w, τ w) instead of stresses.
  const double inv_ksw = 1.0 / ksw;
  const double sc = sigma_c_[c];
  const double coh = coh_[c];
  const std::size_t base = c * static_cast<std::size_t>(nr_);
  double fn_sum = 0.0, fs_sum = 0.0, mc = 0.0;
  for (int e = 0; e < nr_; ++e) {
    const std::size_t i = base + static_cast<std::size_t>(e);
    const double a = -rb + e * w;
    const double b = a + w;
    const bool bonded = state_[i] == FlatJointElementState::bonded;
    ElementResultant r = bonded ? flat_joint_bonded_element(a, b, thb, gs, kn)
                                : flat_joint_unbonded_element(a, b, thb, gs, kn);
    const double fs_trial = fs_[i] - ksw * dds;
    double fs = fs_trial;
    bool loaded = true; // false once a tension break has zeroed the element for this step
    if (bonded) {
      // Centroid stresses σ = F_n / w (compression positive) and τ = |F_s| / w (spec §3.6); the
      // tests -σ ≥ σ_c and τ ≥ c + σ tan φ are multiplied through by w > 0.
      const double fn_e = r.fn;
      if (-fn_e >= sc * w) {
        state_[i] = FlatJointElementState::broken_tension;
        if constexpr (track_energy) {
          dissipated += flat_joint_element_normal_energy(a, b, thb, gs, kn, true) +
                        0.5 * fs_trial * fs_trial * inv_ksw;
        }
        r = {};
        fs = 0.0;
        loaded = false;
        const double xe = 0.5 * (a + b);
        breaks.push_back(
            {c, e, CrackMode::flat_joint_tension, f.xc + xe * f.tx, f.yc + xe * f.ty, f.nx, f.ny});
      } else if (std::abs(fs) >= coh * w + fn_e * tan_phi_) {
        state_[i] = FlatJointElementState::broken_shear;
        const double cap = p_.shear_break_drops_to_zero ? 0.0 : mu_ * std::max(r.fn, 0.0);
        fs = std::copysign(std::min(std::abs(fs), cap), fs);
        const double xe = 0.5 * (a + b);
        breaks.push_back(
            {c, e, CrackMode::flat_joint_shear, f.xc + xe * f.tx, f.yc + xe * f.ty, f.nx, f.ny});
      }
    } else if (r.fn <= 0.0) {
      fs = 0.0;
    } else if (std::abs(fs) > mu_ * r.fn) {
      fs = std::copysign(mu_ * r.fn, fs);
    }
    if constexpr (track_energy) {
      if (loaded) {
        // Energy lost in this update, as in linear_contact_force, so that the balance closes
        // increment by increment. An open unbonded element releases the shear spring energy it
        // stored (its trial increment was never stored: booking ½ fs_trial²/ksw here charged
        // ½ ksw Δδ_s² every step to every gapped element, issue 9 hard case 1); Coulomb slip
        // dissipates force × slip (the elastic-loss form overcounts by ½ ksw slip², see
        // linear.hpp); a shear break releases the elastic drop.
        if (!bonded && r.fn <= 0.0)
          dissipated += 0.5 * fs_[i] * fs_[i] * inv_ksw;
        else if (!bonded)
          dissipated += std::abs(fs) * (std::abs(fs_trial) - std::abs(fs)) * inv_ksw;
        else
          dissipated += 0.5 * (fs_trial * fs_trial - fs * fs) * inv_ksw;
        if constexpr (track_strain) // the state energy, on snapshot steps (UpdateContext)
          strain +=
              flat_joint_element_normal_energy(a, b, thb, gs, kn, bonded) + 0.5 * fs * fs * inv_ksw;
      }
    }
    fs_[i] = fs;
    fn_sum += r.fn;
    fs_sum += fs;
    mc += r.m;
  }
  ContactForce out;
  out.fx = fn_sum * f.nx + fs_sum * f.tx;
  out.fy = fn_sum * f.ny + fs_sum * f.ty;
  lever_arm_moments(k, f, out, mc);
  return out;
}

/// The flat-joint batch of a Simulation (ContactBatch, contact_store.hpp): pairs + FlatJointModel.
/// Contacts enter by installation (install_flat_joints, bond_installation.hpp) and never from the
/// neighbour search (spec §3.7: no new FJ contacts during a test).
struct FlatJointBatch {
  static constexpr std::string_view keyword = FlatJointModel::keyword;
  FlatJointModel model;
  ContactPairs pairs;
  /// Bond breaks are recorded here (contact id = pair key of the stable ids) when set.
  CrackLog* crack_log = nullptr;
  /// Strengths given to a contact added by Simulation::install_contact before its installation
  /// state is set with FlatJointModel::set_installation [Pa] ([P] Table 2 means).
  double default_tensile_strength = 50e6;
  double default_cohesion = 50e6;
  /// Spec §3.7 deletion rule: a contact with no bonded element is erased once its surface gap
  /// exceeds max(erase_gap_ratio, 0.5)·min(R1, R2) (erase_gap_ratio = the installation gap ratio;
  /// at least half a radius so that the pair cannot touch again before the next neighbour rebuild
  /// hands it to the new-pair policy); < 0 disables erasure.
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
  /// Breaks of the last update, in contact order (also recorded in crack_log when set).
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
