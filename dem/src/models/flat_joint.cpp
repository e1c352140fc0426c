#include "stratum/dem/models/flat_joint.hpp"

#include "stratum/dem/parameter_check.hpp"

#include <array>
#include <cmath>
#include <numbers>

namespace stratum::dem {

namespace {
constexpr std::array<ModelParameterInfo, 8> flat_joint_info{{
    {"effective_modulus", "Pa", 30e9,
     "bond effective modulus E*, k_n = E*/(R1+R2) per area [Pa] (Table 2 Ebar_c)"},
    {"stiffness_ratio", "-", 2.5, "normal-to-shear stiffness ratio k_n/k_s [-] (Table 2)"},
    {"friction_coefficient", "-", 0.5,
     "friction coefficient of unbonded elements [-] (spec §0.1: the particle mu, [P] gives none)"},
    {"friction_angle", "rad", 5.0 * std::numbers::pi / 180.0,
     "local friction angle phi in tau_c = c + sigma tan(phi) [rad] (phi_r = 5 deg, spec §0.1)"},
    {"radius_multiplier", "-", 1.0, "lambda, interface radius Rbar = lambda min(R1,R2) [-] (§9)"},
    {"n_elements", "-", 2.0, "N_r, elements per interface [-] (spec §3.3, §9: assumed)"},
    {"shear_break_drops_to_zero", "-", 0.0,
     "1: shear force drops to zero at a shear break (PFC>=6 fj_resmode 0); 0: Coulomb cap [-]"},
    {"stress_free_installation", "-", 0.0,
     "1: reference gap g_ref = min(g_c,0) (spec §3.2 option B); 0: g_ref = 0 (option A) [-]"},
}};
} // namespace

void FlatJointParameters::validate() const {
  require_positive("flat_joint.effective_modulus [Pa]", effective_modulus);
  require_positive("flat_joint.stiffness_ratio [-]", stiffness_ratio);
  require_non_negative("flat_joint.friction_coefficient [-]", friction_coefficient);
  require_in_closed("flat_joint.friction_angle [rad]", friction_angle, 0.0,
                    0.5 * std::numbers::pi - 1e-9);
  require_positive("flat_joint.radius_multiplier [-]", radius_multiplier);
  if (n_elements < 1) {
    throw InvalidParameter("flat_joint.n_elements [-]", n_elements, "must be >= 1");
  }
}

std::span<const ModelParameterInfo> FlatJointParameters::info() {
  return flat_joint_info;
}

FlatJointModel::FlatJointModel(const FlatJointParameters& parameters)
    : p_(parameters), nr_(parameters.n_elements), tan_phi_(std::tan(parameters.friction_angle)),
      mu_(parameters.friction_coefficient), inv_nr_(1.0 / parameters.n_elements),
      inv_kappa_(1.0 / parameters.stiffness_ratio) {
  p_.validate();
}

std::size_t FlatJointModel::add_contact(const PairKinematics& k, FlatJointType type,
                                        double tensile_strength, double cohesion) {
  const std::size_t c = rbar_.size();
  const std::size_t m = (c + 1) * static_cast<std::size_t>(nr_);
  for (auto* v : {&rbar_, &kn_, &sigma_c_, &coh_, &g_ref_, &theta_b_}) {
    v->resize(c + 1);
  }
  type_.resize(c + 1);
  state_.resize(m);
  fs_.resize(m);
  try {
    set_installation(c, k, type, tensile_strength, cohesion);
  } catch (...) {
    keep_first_(c);
    throw;
  }
  return c;
}

void FlatJointModel::set_installation(std::size_t c, const PairKinematics& k, FlatJointType type,
                                      double tensile_strength, double cohesion) {
  require_positive("flat_joint.tensile_strength [Pa]", tensile_strength);
  require_positive("flat_joint.cohesion [Pa]", cohesion);
  require_positive("flat_joint particle radius [m]", std::min(k.r1, k.r2));
  const ContactFrame f = make_frame(k);
  // Spec §3.3: per-area stiffness k_n = E*/L with L = R1 + R2, so that with lambda = 1 the
  // interface stiffness k_n 2 Rbar equals the linear model's k_n = E* 2 min(R)/(R1+R2) (§2.1).
  const double kn = p_.effective_modulus / (k.r1 + k.r2);
  rbar_[c] = p_.radius_multiplier * std::min(k.r1, k.r2);
  kn_[c] = kn;
  sigma_c_[c] = tensile_strength;
  coh_[c] = cohesion;
  g_ref_[c] = p_.stress_free_installation ? std::min(f.gap, 0.0) : 0.0;
  theta_b_[c] = 0.0;
  type_[c] = type;
  const auto s = type == FlatJointType::bonded ? FlatJointElementState::bonded
                                               : FlatJointElementState::never_bonded;
  const auto n = static_cast<std::size_t>(nr_);
  for (std::size_t e = 0; e < n; ++e) {
    state_[c * n + e] = s;
    fs_[c * n + e] = 0.0;
  }
}

void FlatJointModel::keep_first_(std::size_t n_keep) {
  for (auto* v : {&rbar_, &kn_, &sigma_c_, &coh_, &g_ref_, &theta_b_}) {
    v->resize(n_keep);
  }
  type_.resize(n_keep);
  const std::size_t m = n_keep * static_cast<std::size_t>(nr_);
  state_.resize(m);
  fs_.resize(m);
}

void FlatJointModel::keep_only(std::span<const std::uint32_t> keep) {
  for (auto* v : {&rbar_, &kn_, &sigma_c_, &coh_, &g_ref_, &theta_b_}) {
    stratum::dem::keep_only(*v, keep);
  }
  stratum::dem::keep_only(type_, keep);
  const auto n = static_cast<std::size_t>(nr_);
  for (std::size_t k = 0; k < keep.size(); ++k) {
    for (std::size_t e = 0; e < n; ++e) {
      state_[k * n + e] = state_[keep[k] * n + e];
      fs_[k * n + e] = fs_[keep[k] * n + e];
    }
  }
  state_.resize(keep.size() * n);
  fs_.resize(keep.size() * n);
}

void FlatJointModel::clear() {
  for (auto* v : {&rbar_, &kn_, &sigma_c_, &coh_, &g_ref_, &theta_b_, &fs_}) {
    v->clear();
  }
  type_.clear();
  state_.clear();
}

void FlatJointModel::reserve(std::size_t n) {
  for (auto* v : {&rbar_, &kn_, &sigma_c_, &coh_, &g_ref_, &theta_b_}) {
    v->reserve(n);
  }
  type_.reserve(n);
  const auto m = n * static_cast<std::size_t>(nr_);
  state_.reserve(m);
  fs_.reserve(m);
}

int FlatJointModel::n_bonded_elements(std::size_t c) const {
  int n = 0;
  for (int e = 0; e < nr_; ++e) {
    n += element_state(c, e) == FlatJointElementState::bonded ? 1 : 0;
  }
  return n;
}

void FlatJointBatch::update(const ParticleStore& p, double dt, const UpdateContext& ctx,
                            ForceSpan out, BatchEnergy& energy) {
  const std::size_t n = pairs.size();
  // Fixed blocks (independent of the thread count) with their own break lists and energy sums,
  // combined in block order: the results and the crack log are the same for any thread count.
  constexpr std::size_t block = 1024;
  const std::size_t n_blocks = (n + block - 1) / block;
  if (block_breaks_.size() < n_blocks) {
    block_breaks_.resize(n_blocks);
  }
  block_sums_.assign(2 * n_blocks, 0.0);
  block_erase_.assign(n_blocks, 0);
  const std::uint32_t* i1 = pairs.i1.data();
  const std::uint32_t* i2 = pairs.i2.data();
  std::uint8_t* erase = pairs.erase_flag.data();
  const double erase_ratio = erase_gap_ratio;
  const bool energy_on = ctx.track_energy, snapshot = ctx.energy_snapshot;
#pragma omp parallel for num_threads(ctx.n_threads) schedule(static)
  for (std::size_t blk = 0; blk < n_blocks; ++blk) {
    std::vector<BondBreak>& br = block_breaks_[blk];
    br.clear();
    double strain = 0.0, dissipated = 0.0;
    const std::size_t end = std::min(n, (blk + 1) * block);
    for (std::size_t c = blk * block; c < end; ++c) {
      const PairKinematics k = pair_kinematics(p, i1[c], i2[c]);
      const ContactForce f = !energy_on ? model.update<false>(c, k, dt, br, strain, dissipated)
                             : snapshot
                                 ? model.update<true, true>(c, k, dt, br, strain, dissipated)
                                 : model.update<true, false>(c, k, dt, br, strain, dissipated);
      out.store(c, f.fx, f.fy, f.m1, f.m2);
      if (erase_ratio >= 0.0) {
        const double dx = k.x2 - k.x1, dy = k.y2 - k.y1;
        const double reach = k.r1 + k.r2 + std::max(erase_ratio, 0.5) * std::min(k.r1, k.r2);
        if (dx * dx + dy * dy > reach * reach && !model.is_bonded(c)) {
          erase[c] = 1;
          block_erase_[blk] = 1;
        }
      }
    }
    block_sums_[2 * blk] = strain;
    block_sums_[2 * blk + 1] = dissipated;
  }
  combine_block_results(n_blocks, block_sums_, block_erase_, block_breaks_, energy, pairs,
                        last_breaks_, crack_log, ctx);
}

void FlatJointBatch::stiffness(const ParticleStore&, StiffnessSpan out) const {
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    model.timestep_stiffness(c, out.kn[c], out.ks[c], out.kb[c]);
  }
}

void FlatJointBatch::add_contact(const NewPair& np, const ParticleStore& p) {
  model.add_contact(pair_kinematics(p, np.i1, np.i2), FlatJointType::bonded,
                    default_tensile_strength, default_cohesion);
  pairs.push_back(np.id1, np.id2, np.i1, np.i2);
}

void FlatJointBatch::keep_only(std::span<const std::uint32_t> keep) {
  model.keep_only(keep);
  stratum::dem::keep_only(pairs, keep);
}

} // namespace stratum::dem
