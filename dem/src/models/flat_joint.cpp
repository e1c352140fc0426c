#include "stratum/dem/models/flat_joint.hpp"

#include "stratum/dem/parameter_check.hpp"
#include "stratum/dem/thread_split.hpp"

#include "../lanes.hpp"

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
  stratum::dem::keep_only(state_, keep, n);
  stratum::dem::keep_only(fs_, keep, n);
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

template <bool track_energy, bool track_strain>
bool FlatJointModel::update_one_(std::size_t c, const ParticleStore& p, std::uint32_t a,
                                 std::uint32_t b, double dt, double erase_gap_ratio,
                                 std::uint8_t* erase, double* out, std::vector<BondBreak>& breaks,
                                 double& strain, double& dissipated) {
  const PairKinematics k = pair_kinematics(p, a, b);
  const ContactForce f = update<track_energy, track_strain>(c, k, dt, breaks, strain, dissipated);
  double* o = out + 4 * c;
  o[0] = f.fx, o[1] = f.fy, o[2] = f.m1, o[3] = f.m2;
  if (erase_gap_ratio >= 0.0) {
    const double dx = k.x2 - k.x1, dy = k.y2 - k.y1;
    const double reach = k.r1 + k.r2 + std::max(erase_gap_ratio, 0.5) * std::min(k.r1, k.r2);
    if (dx * dx + dy * dy > reach * reach && !is_bonded(c)) {
      erase[c] = 1;
      return true;
    }
  }
  return false;
}

// N_r = 2, two contacts per instruction (lanes.hpp) for the contacts whose two elements are both
// bonded (most of a specimen before it cracks) and for the open unbonded ones (pass 1b below: the
// gapped pairs), update() for the others.
//
// Pass 1 takes the all-bonded contacts of a chunk in pairs and does update()'s arithmetic lane by
// lane in the same order, so forces and history are bitwise update()'s. A lane whose contact
// leaves the elastic path (an element reaches its tensile or shear strength, or a non-finite shear
// force) stores nothing and is left to pass 2. Pass 2 runs update() on the remaining contacts in
// contact order, so the breaks keep their order and the energy lost is summed in update()'s
// order: an elastic bonded element's term, ½ (F_s,trial² − F_s²)/(k_s w) with F_s = F_s,trial, is
// +0 exactly, and adding +0 leaves the sum (which starts at +0 and adds no negative terms)
// bitwise unchanged, so pass 1 need not add it. All-bonded contacts are never erased. With
// track_strain (snapshot steps) pass 1 also sums its contacts' elastic energy per lane.
template <bool track_energy, bool track_strain>
bool FlatJointModel::update_two_lanes_(std::size_t begin, std::size_t end, const ParticleStore& p,
                                       const std::uint32_t* __restrict i1,
                                       const std::uint32_t* __restrict i2, double dt,
                                       double erase_gap_ratio, std::uint8_t* erase, double* out,
                                       std::vector<BondBreak>& breaks, double& strain,
                                       double& dissipated) {
  using lanes::v2d;
  using lanes::v2m;
  const double* __restrict px = p.x.data();
  const double* __restrict py = p.y.data();
  const double* __restrict pvx = p.vx.data();
  const double* __restrict pvy = p.vy.data();
  const double* __restrict pw = p.omega.data();
  const double* __restrict pr = p.radius.data();
  const double* __restrict prb = rbar_.data();
  const double* __restrict pkn = kn_.data();
  const double* __restrict psc = sigma_c_.data();
  const double* __restrict pcoh = coh_.data();
  const double* __restrict pgref = g_ref_.data();
  // Not restrict: pass 2 updates the same arrays through the members.
  double* pthb = theta_b_.data();
  double* pfs = fs_.data();
  const FlatJointElementState* pst = state_.data();
  const double inv_nr = inv_nr_, inv_kappa = inv_kappa_, tan_phi = tan_phi_;
  const v2d zero{0.0, 0.0};
  // |F_s,trial| below this: its square is finite, so the elastic energy term above is +0.
  const v2d finite_square{1e150, 1e150};
  constexpr auto bonded = FlatJointElementState::bonded;
  constexpr std::size_t chunk = 256;
  // With track_strain: pass 1's elastic energies per lane, added to `strain` after pass 2 (so
  // the sum is update()'s to round-off, not bitwise; it is read, not integrated).
  v2d strain_lanes = zero;
  bool any_erase = false;
  for (std::size_t cb = begin; cb < end; cb += chunk) {
    const std::size_t ce = std::min(end, cb + chunk);
    std::array<std::uint32_t, chunk> list;      // pass 1: all-bonded contacts of the chunk
    std::array<std::uint32_t, chunk> open_list; // pass 1b: unbonded, no shear force stored
    std::array<std::uint8_t, chunk> done{};     // stored by pass 1 or 1b
    std::size_t n_list = 0, n_open = 0;
    // Stores the lanes `take` of contacts (c, d): θ_b, the element shear forces, and the force and
    // moments as update() assembles them (lever_arm_moments, with the interface couple mc).
    auto store = [&](std::size_t c, std::size_t d, v2m take, v2d thb, v2d fs0, v2d fs1, v2d fn_sum,
                     v2d fs_sum, v2d mc, v2d nx, v2d ny, v2d r1x, v2d r1y, v2d r2x, v2d r2y) {
      const v2d fx = fn_sum * nx + fs_sum * -ny;
      const v2d fy = fn_sum * ny + fs_sum * nx;
      const v2d m2 = r2x * fy - r2y * fx + mc;
      const v2d m1 = -(r1x * fy - r1y * fx) - mc;
      const std::size_t cc[2] = {c, d};
      for (int l = 0; l < 2; ++l) {
        if (!take[l])
          continue;
        const std::size_t q = cc[l];
        pthb[q] = thb[l];
        pfs[2 * q] = fs0[l], pfs[2 * q + 1] = fs1[l];
        double* o = out + 4 * q;
        o[0] = fx[l], o[1] = fy[l], o[2] = m1[l], o[3] = m2[l];
        done[q - cb] = 1;
      }
    };
    for (std::size_t c = cb; c < ce; ++c) {
      list[n_list] = static_cast<std::uint32_t>(c);
      n_list += (pst[2 * c] == bonded) & (pst[2 * c + 1] == bonded);
      open_list[n_open] = static_cast<std::uint32_t>(c);
      n_open += (pst[2 * c] != bonded) & (pst[2 * c + 1] != bonded) & (pfs[2 * c] == 0.0) &
                (pfs[2 * c + 1] == 0.0);
    }
    for (std::size_t k = 0; k < n_list; k += 2) {
      const std::size_t c = list[k], d = list[k + 1 < n_list ? k + 1 : k]; // odd tail: c twice
      const std::uint32_t a0 = i1[c], a1 = i1[d], b0 = i2[c], b1 = i2[d];
      const v2d x1 = lanes::load(px, a0, a1), y1 = lanes::load(py, a0, a1);
      const v2d x2 = lanes::load(px, b0, b1), y2 = lanes::load(py, b0, b1);
      const v2d r1 = lanes::load(pr, a0, a1), r2 = lanes::load(pr, b0, b1);
      // make_frame
      const v2d dx = x2 - x1, dy = y2 - y1;
      const v2d dist = lanes::sqrt(dx * dx + dy * dy);
      const v2d inv = lanes::select(dist > zero, 1.0 / dist, zero);
      const v2d nx = dx * inv, ny = dy * inv; // t = (-ny, nx)
      const v2d gap = dist - (r1 + r2);
      const v2d s = r1 + 0.5 * gap;
      const v2d xc = x1 + s * nx, yc = y1 + s * ny;
      // relative_contact_velocity
      const v2d r1x = xc - x1, r1y = yc - y1, r2x = xc - x2, r2y = yc - y2;
      const v2d w1 = lanes::load(pw, a0, a1), w2 = lanes::load(pw, b0, b1);
      const v2d v1x = lanes::load(pvx, a0, a1) - w1 * r1y;
      const v2d v1y = lanes::load(pvy, a0, a1) + w1 * r1x;
      const v2d v2x = lanes::load(pvx, b0, b1) - w2 * r2y;
      const v2d v2y = lanes::load(pvy, b0, b1) + w2 * r2x;
      const v2d ux = v2x - v1x, uy = v2y - v1y;
      // update(): the interface and its two bonded elements (flat_joint_bonded_element)
      const v2d dds = (ux * -ny + uy * nx) * dt;
      const v2d thb = v2d{pthb[c], pthb[d]} + (w2 - w1) * dt;
      const v2d gs = gap - v2d{pgref[c], pgref[d]};
      const v2d rb{prb[c], prb[d]};
      const v2d kn{pkn[c], pkn[d]};
      const v2d w = 2.0 * rb * inv_nr;
      const v2d ksw_dds = kn * inv_kappa * w * dds;
      const v2d sc_w = v2d{psc[c], psc[d]} * w;
      const v2d coh_w = v2d{pcoh[c], pcoh[d]} * w;
      v2d fn_sum = zero, fs_sum = zero, mc = zero, fs_e[2];
      [[maybe_unused]] v2d el_strain = zero;
      v2m leaves{0, 0};
      v2d ea = -rb + 0.0 * w; // a = -R̄ + e w, e = 0
      for (int e = 0; e < 2; ++e) {
        const v2d eb = ea + w;
        const v2d we = eb - ea;
        const v2d xe = 0.5 * (ea + eb);
        const v2d ue = thb * xe - gs;
        const v2d fn = kn * we * ue;
        const v2d m = -kn * (ue * we * xe + thb * we * we * we * (1.0 / 12.0));
        const v2d trial = v2d{pfs[2 * c + e], pfs[2 * d + e]} - ksw_dds;
        const v2d abs_trial = lanes::abs(trial);
        leaves |=
            (-fn >= sc_w) | (abs_trial >= coh_w + fn * tan_phi) | ~(abs_trial < finite_square);
        fn_sum += fn;
        fs_sum += trial;
        mc += m;
        fs_e[e] = trial;
        if constexpr (track_strain) {
          // flat_joint_element_normal_energy (bonded) + ½ F_s² / (k_s w); lanes that leave the
          // elastic path are masked out below.
          const v2d ua = thb * ea - gs, ub = thb * eb - gs;
          const v2d ksw = kn * inv_kappa * w;
          el_strain += 0.5 * kn * we * (ua * ua + ua * ub + ub * ub) * (1.0 / 3.0) +
                       0.5 * trial * trial * (1.0 / ksw);
        }
        ea = -rb + w; // e = 1: -R̄ + 1·w
      }
      if constexpr (track_strain) {
        // the odd tail has c twice: count it once
        const v2m once{-1, k + 1 < n_list ? -1 : 0};
        strain_lanes += lanes::select(~leaves & once, el_strain, zero);
      }
      store(c, d, ~leaves, thb, fs_e[0], fs_e[1], fn_sum, fs_sum, mc, nx, ny, r1x, r1y, r2x, r2y);
    }
    // Pass 1b: the unbonded contacts (gapped, slit or broken) whose interface is open over its
    // whole width, u(ξ) = θ_b ξ − g_s < 0 at all four element ends, and which carried no shear
    // force: update() gives them zero element forces, stores F_s = 0 and the new θ_b, and adds
    // ½ F_s,old² / (k_s w) = +0 to the energy lost, so pass 1b stores the same and adds nothing.
    // Most are the gapped pairs (type G, open by ~20 µm), a quarter of a specimen's flat joints.
    // A lane that is not open, or whose pair update_one_ would erase, is left to pass 2.
    for (std::size_t k = 0; k < n_open; k += 2) {
      const std::size_t c = open_list[k], d = open_list[k + 1 < n_open ? k + 1 : k];
      const std::uint32_t a0 = i1[c], a1 = i1[d], b0 = i2[c], b1 = i2[d];
      const v2d x1 = lanes::load(px, a0, a1), y1 = lanes::load(py, a0, a1);
      const v2d x2 = lanes::load(px, b0, b1), y2 = lanes::load(py, b0, b1);
      const v2d r1 = lanes::load(pr, a0, a1), r2 = lanes::load(pr, b0, b1);
      const v2d dx = x2 - x1, dy = y2 - y1;
      const v2d d2 = dx * dx + dy * dy;
      const v2d dist = lanes::sqrt(d2);
      const v2d inv = lanes::select(dist > zero, 1.0 / dist, zero);
      const v2d nx = dx * inv, ny = dy * inv;
      const v2d gap = dist - (r1 + r2);
      const v2d s = r1 + 0.5 * gap;
      const v2d xc = x1 + s * nx, yc = y1 + s * ny;
      const v2d r1x = xc - x1, r1y = yc - y1, r2x = xc - x2, r2y = yc - y2;
      const v2d w1 = lanes::load(pw, a0, a1), w2 = lanes::load(pw, b0, b1);
      const v2d thb = v2d{pthb[c], pthb[d]} + (w2 - w1) * dt;
      const v2d gs = gap - v2d{pgref[c], pgref[d]};
      const v2d rb{prb[c], prb[d]};
      const v2d w = 2.0 * rb * inv_nr;
      const v2d e0a = -rb + 0.0 * w, e0b = e0a + w; // update()'s a = -R̄ + e w, b = a + w
      const v2d e1a = -rb + w, e1b = e1a + w;
      v2m open = (thb * e0a - gs < zero) & (thb * e0b - gs < zero) & (thb * e1a - gs < zero) &
                 (thb * e1b - gs < zero);
      if (erase_gap_ratio >= 0.0) {
        const v2d reach = r1 + r2 + std::max(erase_gap_ratio, 0.5) * lanes::select(r1 < r2, r1, r2);
        open &= ~(d2 > reach * reach);
      }
      store(c, d, open, thb, zero, zero, zero, zero, zero, nx, ny, r1x, r1y, r2x, r2y);
    }
    for (std::size_t c = cb; c < ce; ++c)
      if (!done[c - cb])
        any_erase |= update_one_<track_energy, track_strain>(
            c, p, i1[c], i2[c], dt, erase_gap_ratio, erase, out, breaks, strain, dissipated);
  }
  if constexpr (track_strain)
    strain += strain_lanes[0] + strain_lanes[1];
  return any_erase;
}

template <bool track_energy, bool track_strain>
bool FlatJointModel::update_contacts(std::size_t begin, std::size_t end, const ParticleStore& p,
                                     const std::uint32_t* i1, const std::uint32_t* i2, double dt,
                                     double erase_gap_ratio, std::uint8_t* erase, double* out,
                                     std::vector<BondBreak>& breaks, double& strain,
                                     double& dissipated) {
  if (nr_ == 2)
    return update_two_lanes_<track_energy, track_strain>(begin, end, p, i1, i2, dt, erase_gap_ratio,
                                                         erase, out, breaks, strain, dissipated);
  bool any_erase = false;
  for (std::size_t c = begin; c < end; ++c)
    any_erase |= update_one_<track_energy, track_strain>(c, p, i1[c], i2[c], dt, erase_gap_ratio,
                                                         erase, out, breaks, strain, dissipated);
  return any_erase;
}

template bool FlatJointModel::update_contacts<false, false>(
    std::size_t, std::size_t, const ParticleStore&, const std::uint32_t*, const std::uint32_t*,
    double, double, std::uint8_t*, double*, std::vector<BondBreak>&, double&, double&);
template bool FlatJointModel::update_contacts<true, false>(
    std::size_t, std::size_t, const ParticleStore&, const std::uint32_t*, const std::uint32_t*,
    double, double, std::uint8_t*, double*, std::vector<BondBreak>&, double&, double&);
template bool FlatJointModel::update_contacts<true, true>(
    std::size_t, std::size_t, const ParticleStore&, const std::uint32_t*, const std::uint32_t*,
    double, double, std::uint8_t*, double*, std::vector<BondBreak>&, double&, double&);

void FlatJointBatch::update(const ParticleStore& p, double dt, const UpdateContext& ctx,
                            ForceSpan out, BatchEnergy& energy) {
  run_blocked_update(*this, p, dt, ctx, out, energy);
}

// Fixed blocks (independent of the thread count) with their own break lists and energy sums,
// combined in block order: the results and the crack log are the same for any thread count. The
// block size is even, so that the two-lane loop pairs the same contacts for any split, and it is
// the lanes' chunk, so each chunk pairs the contacts it paired in blocks of 1024. The blocks go
// to the threads by a measured split (thread_split.hpp): with an even split of 1024-contact
// blocks a 50 mm disc's 17 blocks went 9 / 8 to the two threads.
constexpr std::size_t flat_joint_block = 256;

std::size_t FlatJointBatch::begin_update(const ParticleStore& p, double dt,
                                         const UpdateContext& ctx, ForceSpan out) {
  pass_ = BlockedPass(p, dt, ctx, out);
  blocks_.prepare(pass_.n_blocks(flat_joint_block));
  return blocks_.n_blocks;
}

void FlatJointBatch::update_block(std::size_t blk) {
  const ParticleStore& p = *pass_.particles;
  const std::uint32_t* i1 = pairs.i1.data();
  const std::uint32_t* i2 = pairs.i2.data();
  std::uint8_t* erase = pairs.erase_flag.data();
  const double dt = pass_.dt, erase_ratio = erase_gap_ratio;
  std::vector<BondBreak>& br = blocks_.breaks[blk];
  br.clear();
  double strain = 0.0, dissipated = 0.0;
  const std::size_t begin = pass_.first(blk, flat_joint_block);
  const std::size_t end = pass_.last(blk, flat_joint_block);
  const bool erased =
      !pass_.track_energy
          ? model.update_contacts<false, false>(begin, end, p, i1, i2, dt, erase_ratio, erase,
                                                pass_.out.data, br, strain, dissipated)
      : pass_.energy_snapshot
          ? model.update_contacts<true, true>(begin, end, p, i1, i2, dt, erase_ratio, erase,
                                              pass_.out.data, br, strain, dissipated)
          : model.update_contacts<true, false>(begin, end, p, i1, i2, dt, erase_ratio, erase,
                                               pass_.out.data, br, strain, dissipated);
  if (erased)
    blocks_.erase[blk] = 1;
  blocks_.sums[2 * blk] = strain;
  blocks_.sums[2 * blk + 1] = dissipated;
}

void FlatJointBatch::end_update(const UpdateContext& ctx, BatchEnergy& energy) {
  blocks_.combine(energy, pairs, last_breaks_, crack_log, ctx);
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
