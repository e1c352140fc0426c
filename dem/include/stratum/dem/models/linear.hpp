#pragma once
// LinearModel (keyword `linear`): the linear contact of PFC with Coulomb friction, used for grain
// contacts that are not flat or smooth joints and for particle-wall contacts (spec dem.md §2).
//
//   k_n = E* A / L with A = 2 min(R1, R2) (unit thickness), L = R1 + R2   (ball-ball, §2.1)
//       = E* 2 R / R = 2 E*                                               (ball-wall, L = R_ball)
//   k_s = k_n / kappa*
//   F_n = k_n max(-g_c, 0)        (absolute overlap, compression positive, §2.3)
//   F_s <- F_s - k_s (du . t)     (incremental, stored as a scalar in the contact frame, §2.2)
//   |F_s| <= mu F_n               (Coulomb slip)
//   force on 2: F2 = F_n n + F_s t, applied at the mid-overlap point; lever-arm moments on both.
// History: the shear force F_s per contact. Open contacts (g_c >= 0) carry no force and reset F_s.
// Limits: no rolling resistance, no viscous dashpot (damping is the local damping of §1.3).
#include "stratum/dem/contact_kernel.hpp"
#include "stratum/dem/contact_store.hpp"

#include <cmath>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stratum::dem {

/// Parameters of the linear model.
struct LinearModel {
  static constexpr std::string_view keyword = "linear";
  double effective_modulus = 30e9; ///< E*, contact effective modulus [Pa]
  double stiffness_ratio = 2.5;    ///< kappa* = k_n / k_s [-]
  double friction = 0.5;           ///< mu, Coulomb friction coefficient [-]

  /// Throws InvalidParameter (naming `prefix`.field) unless E* > 0, kappa* > 0 and mu >= 0.
  void validate(std::string_view prefix = "linear") const;

  /// Ball-ball normal stiffness k_n = E* 2 min(R1, R2) / (R1 + R2) [N/m per m] (§2.1).
  double normal_stiffness(double r1, double r2) const {
    return effective_modulus * 2.0 * std::min(r1, r2) / (r1 + r2);
  }
  /// Ball-wall normal stiffness k_n = 2 E* (L = R_ball, A = 2 R_ball, §2.1).
  double wall_normal_stiffness() const { return 2.0 * effective_modulus; }
};

/// One linear contact's force update (the inner kernel, shared by ball-ball and ball-wall
/// contacts: for a wall, piece 1 is a virtual disk behind the wall point moving with the wall).
/// fs is the contact's shear force history; inv_ks = 1 / ks (the caller often has it for free).
/// If energy is true, strain and friction receive this contact's stored elastic energy and the
/// energy lost by slip in this update [J/m].
///
/// The frame, relative velocity and moments are those of contact_kernel.hpp (make_frame,
/// relative_contact_velocity, lever_arm_moments) written out for the linear law, where they
/// simplify: with d_i = |x_c - x_i| = R_i + g_c/2 the shear rate is (v2 - v1).t - (w1 d1 + w2 d2)
/// (spec §2.2) and the lever-arm moments of F2 = F_n n + F_s t are M1 = -d1 F_s, M2 = -d2 F_s.
/// Open pairs (the Verlet pairs within the skin that do not touch) cost no square root.
inline ContactForce linear_contact_force(const PairKinematics& k, double kn, double ks,
                                         double inv_ks, double mu, double dt, double& fs,
                                         bool energy, double& strain, double& friction) {
  ContactForce out;
  const double dx = k.x2 - k.x1, dy = k.y2 - k.y1, rsum = k.r1 + k.r2;
  const double dist2 = dx * dx + dy * dy;
  if (!(dist2 < rsum * rsum)) { // also catches NaN positions, which then stay visible
    // The shear spring's energy is released when the contact opens (F_s is forgotten); book it
    // as dissipation so that the energy balance stays closed.
    if (energy && fs != 0.0)
      friction = 0.5 * fs * fs * inv_ks;
    fs = 0.0;
    return out;
  }
  const double dist = std::sqrt(dist2), inv = 1.0 / dist;
  const double nx = dx * inv, ny = dy * inv; // t = (-ny, nx)
  const double gap = dist - rsum;
  const double d1 = k.r1 + 0.5 * gap, d2 = k.r2 + 0.5 * gap;
  const double ut = -(k.vx2 - k.vx1) * ny + (k.vy2 - k.vy1) * nx - (k.w1 * d1 + k.w2 * d2);
  const double fn = -kn * gap;
  const double trial = fs - ks * ut * dt;
  const double cap = mu * fn;
  const double fs_new = std::abs(trial) > cap ? std::copysign(cap, trial) : trial;
  if (energy) {
    // Slip work = |capped force| x slip (|trial| - cap)/k_s. (The elastic energy removed by the
    // cap, (trial^2 - cap^2)/(2 k_s), overcounts by k_s slip^2/2; measured in test_energy, the
    // force x slip form closes E_kin + E_strain + W_friction + W_damping - W_boundary to 0.1 %.)
    if (fs_new != trial)
      friction = cap * (std::abs(trial) - cap) * inv_ks;
    strain = 0.5 * (fn * (-gap) + fs_new * fs_new * inv_ks);
  }
  fs = fs_new;
  out.fx = fn * nx - fs_new * ny;
  out.fy = fn * ny + fs_new * nx;
  out.m1 = -d1 * fs_new;
  out.m2 = -d2 * fs_new;
  return out;
}

/// The batch of linear ball-ball contacts. Its pairs are the Verlet-list pairs (within the skin)
/// that no other batch holds; the simulation rebuilds the pair list at neighbour rebuilds and
/// carries the shear history over (move_history_from).
struct LinearBatch {
  static constexpr std::string_view keyword = LinearModel::keyword;
  LinearModel model;
  ContactPairs pairs;
  std::vector<double> shear_force; ///< F_s per contact [N/m]

  void update(const ParticleStore& p, double dt, const UpdateContext& ctx, ForceSpan out,
              BatchEnergy& energy);
  /// The phases of update() (BlockedBatch, contact_store.hpp).
  std::size_t begin_update(const ParticleStore& p, double dt, const UpdateContext& ctx,
                           ForceSpan out);
  void update_block(std::size_t block);
  void end_update(const UpdateContext& ctx, BatchEnergy& energy);
  /// Whether update_block reads the particles' velocities: all but the frictionless pass, which
  /// reads positions and radii only.
  bool reads_velocities(const UpdateContext& ctx) const {
    return !frictionless_pass(ctx.track_energy);
  }
  /// update_block takes the frictionless pass: μ = 0 without energy tracking (the genesis).
  bool frictionless_pass(bool track_energy) const { return !track_energy && model.friction == 0.0; }
  void stiffness(const ParticleStore& p, StiffnessSpan out) const;
  void add_contact(const NewPair& np, const ParticleStore& p);
  void keep_only(std::span<const std::uint32_t> keep);
  /// Number of pairs that are touching (g_c < 0) at the current positions.
  std::size_t n_touching(const ParticleStore& p) const;
  /// Pairs and shear forces under `prefix` (checkpoints, simulation_state.hpp).
  void save_state(const std::string& prefix, StateArchive& archive) const;
  void load_state(const std::string& prefix, const StateArchive& archive, std::size_t n_particles);

private:
  BlockedPass pass_;
  std::vector<double> block_sums_; ///< per block: strain, friction (with energy tracking)
};

} // namespace stratum::dem
