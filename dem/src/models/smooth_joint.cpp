#include "stratum/dem/models/smooth_joint.hpp"

#include "stratum/dem/parameter_check.hpp"
#include "stratum/dem/thread_split.hpp"

#include <array>
#include <numbers>

namespace stratum::dem {

namespace {
constexpr std::array<ModelParameterInfo, 9> smooth_joint_info{{
    {"normal_stiffness", "Pa/m", 1e14, "joint normal stiffness per unit area [Pa/m] (Table 3)"},
    {"shear_stiffness", "Pa/m", 1e14, "joint shear stiffness per unit area [Pa/m] (Table 3)"},
    {"tensile_strength", "Pa", 50e6, "bond tensile strength sigma_c [Pa] (Table 3 case 0)"},
    {"cohesion", "Pa", 50e6, "bond cohesion c_b [Pa] (Table 3 case 0)"},
    {"friction_angle", "rad", 5.0 * std::numbers::pi / 180.0,
     "bond friction angle phi_b [rad] (phi_r = 5 deg of Table 3, spec §0.1)"},
    {"friction_coefficient", "-", 0.5,
     "friction coefficient mu_sj of the unbonded joint [-] ([P] gives none; not tan(phi_b), §4.7)"},
    {"dilation_angle", "rad", 0.0, "dilation angle psi [rad] ([P] gives none, spec §4.7)"},
    {"radius_multiplier", "-", 1.0, "lambda_bar, joint area 2 lambda_bar min(R1,R2) [-] (PFC)"},
    {"torque_at_contact_point", "-", 1.0,
     "1: force acts at the contact point (PFC); 0: no torques (YADE JCFpm) [-] (spec §4.5)"},
}};
} // namespace

void SmoothJointParameters::validate() const {
  require_positive("smooth_joint.normal_stiffness [Pa/m]", normal_stiffness);
  require_positive("smooth_joint.shear_stiffness [Pa/m]", shear_stiffness);
  require_positive("smooth_joint.tensile_strength [Pa]", tensile_strength);
  require_positive("smooth_joint.cohesion [Pa]", cohesion);
  require_in_closed("smooth_joint.friction_angle [rad]", friction_angle, 0.0,
                    0.5 * std::numbers::pi - 1e-9);
  require_non_negative("smooth_joint.friction_coefficient [-]", friction_coefficient);
  require_in_closed("smooth_joint.dilation_angle [rad]", dilation_angle, 0.0,
                    0.5 * std::numbers::pi - 1e-9);
  require_positive("smooth_joint.radius_multiplier [-]", radius_multiplier);
}

std::span<const ModelParameterInfo> SmoothJointParameters::info() {
  return smooth_joint_info;
}

SmoothJointModel::SmoothJointModel(const SmoothJointParameters& parameters)
    : p_(parameters), tan_phi_(std::tan(parameters.friction_angle)),
      tan_psi_(std::tan(parameters.dilation_angle)) {
  p_.validate();
}

std::size_t SmoothJointModel::add_contact(const PairKinematics& k, double jnx, double jny,
                                          bool bonded) {
  const std::size_t c = area_.size();
  for (auto* v : {&njx_, &njy_, &area_, &dn_, &fs_}) {
    v->resize(c + 1);
  }
  state_.resize(c + 1);
  try {
    set_installation(c, k, jnx, jny, bonded);
  } catch (...) {
    for (auto* v : {&njx_, &njy_, &area_, &dn_, &fs_}) {
      v->resize(c);
    }
    state_.resize(c);
    throw;
  }
  return c;
}

void SmoothJointModel::set_installation(std::size_t c, const PairKinematics& k, double jnx,
                                        double jny, bool bonded) {
  const double len = std::hypot(jnx, jny);
  require_positive("smooth_joint joint normal length [-]", len);
  require_positive("smooth_joint particle radius [m]", std::min(k.r1, k.r2));
  const ContactFrame f = make_frame(k);
  double nx = jnx / len, ny = jny / len;
  // Spec §4.2: "surface 2" is the side n_j points into, so orient n_j from particle 1 to 2.
  if (nx * f.nx + ny * f.ny < 0.0) {
    nx = -nx;
    ny = -ny;
  }
  njx_[c] = nx;
  njy_[c] = ny;
  area_[c] = 2.0 * p_.radius_multiplier * std::min(k.r1, k.r2);
  // Bonded: δ_n = 0 (PFC sj_gap default, stress-free). Unbonded: the overlap projected on n_j, so
  // a joint formed by two touching particles starts closed by what they overlap.
  dn_[c] = bonded ? 0.0 : -f.gap * (f.nx * nx + f.ny * ny);
  fs_[c] = 0.0;
  state_[c] = bonded ? SmoothJointState::bonded : SmoothJointState::unbonded;
}

void SmoothJointModel::keep_only(std::span<const std::uint32_t> keep) {
  for (auto* v : {&njx_, &njy_, &area_, &dn_, &fs_}) {
    stratum::dem::keep_only(*v, keep);
  }
  stratum::dem::keep_only(state_, keep);
}

void SmoothJointModel::clear() {
  for (auto* v : {&njx_, &njy_, &area_, &dn_, &fs_}) {
    v->clear();
  }
  state_.clear();
}

void SmoothJointModel::reserve(std::size_t n) {
  for (auto* v : {&njx_, &njy_, &area_, &dn_, &fs_}) {
    v->reserve(n);
  }
  state_.reserve(n);
}

void SmoothJointBatch::update(const ParticleStore& p, double dt, const UpdateContext& ctx,
                              ForceSpan out, BatchEnergy& energy) {
  run_blocked_update(*this, p, dt, ctx, out, energy);
}

// Fixed blocks with their own break lists and energy sums, combined in block order (the same for
// any thread count), on a measured split, as in FlatJointBatch (a disc's ~1,000 joints were one
// block of 1024, so one thread ran them while the other waited).
constexpr std::size_t smooth_joint_block = 256;

std::size_t SmoothJointBatch::begin_update(const ParticleStore& p, double dt,
                                           const UpdateContext& ctx, ForceSpan out) {
  pass_ = BlockedPass(p, dt, ctx, out);
  blocks_.prepare(pass_.n_blocks(smooth_joint_block));
  return blocks_.n_blocks;
}

void SmoothJointBatch::update_block(std::size_t blk) {
  const ParticleStore& p = *pass_.particles;
  const std::uint32_t* i1 = pairs.i1.data();
  const std::uint32_t* i2 = pairs.i2.data();
  std::uint8_t* erase = pairs.erase_flag.data();
  const double dt = pass_.dt, erase_ratio = erase_gap_ratio;
  const ForceSpan out = pass_.out;
  std::vector<BondBreak>& br = blocks_.breaks[blk];
  br.clear();
  double strain = 0.0, dissipated = 0.0;
  const std::size_t end = pass_.last(blk, smooth_joint_block);
  for (std::size_t c = pass_.first(blk, smooth_joint_block); c < end; ++c) {
    const PairKinematics k = pair_kinematics(p, i1[c], i2[c]);
    // The strain energy only on the steps that evaluate the state energies (two divisions per
    // joint, as FlatJointBatch::update).
    const ContactForce f =
        !pass_.track_energy     ? model.update<false>(c, k, dt, br, strain, dissipated)
        : pass_.energy_snapshot ? model.update<true, true>(c, k, dt, br, strain, dissipated)
                                : model.update<true, false>(c, k, dt, br, strain, dissipated);
    out.store(c, f.fx, f.fy, f.m1, f.m2);
    if (erase_ratio >= 0.0 && !model.is_bonded(c) && model.closure(c) <= 0.0) {
      const double dx = k.x2 - k.x1, dy = k.y2 - k.y1;
      const double reach = k.r1 + k.r2 + std::max(erase_ratio, 0.5) * std::min(k.r1, k.r2);
      if (dx * dx + dy * dy > reach * reach) {
        erase[c] = 1;
        blocks_.erase[blk] = 1;
      }
    }
  }
  blocks_.sums[2 * blk] = strain;
  blocks_.sums[2 * blk + 1] = dissipated;
}

void SmoothJointBatch::end_update(const UpdateContext& ctx, BatchEnergy& energy) {
  blocks_.combine(energy, pairs, last_breaks_, crack_log, ctx);
}

void SmoothJointBatch::stiffness(const ParticleStore&, StiffnessSpan out) const {
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    model.timestep_stiffness(c, out.kn[c], out.ks[c], out.kb[c]);
  }
}

void SmoothJointBatch::add_contact(const NewPair& np, const ParticleStore& p) {
  const PairKinematics k = pair_kinematics(p, np.i1, np.i2);
  double nx = k.x2 - k.x1, ny = k.y2 - k.y1;
  if (auto cross = find_joint_crossing(joint_sets, k.x1, k.y1, k.x2, k.y2)) {
    nx = cross->nx;
    ny = cross->ny;
  }
  model.add_contact(k, nx, ny, false);
  pairs.push_back(np.id1, np.id2, np.i1, np.i2);
}

void SmoothJointBatch::keep_only(std::span<const std::uint32_t> keep) {
  model.keep_only(keep);
  stratum::dem::keep_only(pairs, keep);
}

} // namespace stratum::dem
