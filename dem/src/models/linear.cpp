#include "stratum/dem/models/linear.hpp"

#include "stratum/dem/parameter_check.hpp"

#include "../lanes.hpp"

#include <algorithm>
#include <string>

namespace stratum::dem {

void LinearModel::validate(std::string_view prefix) const {
  const std::string p(prefix);
  require_positive(p + ".effective_modulus [Pa]", effective_modulus);
  require_positive(p + ".stiffness_ratio [-]", stiffness_ratio);
  require_non_negative(p + ".friction [-]", friction);
}

namespace {
/// The contacts [begin, end) of a linear batch, two at a time (lanes.hpp). Track is a template
/// parameter so that the loop without energy bookkeeping carries none of its flops or branches,
/// and the particle arrays are restrict pointers hoisted out of the loop (the stores to forces and
/// shear history cannot then force reloads). Each lane does linear_contact_force's arithmetic
/// (linear.hpp), so forces and shear history are bitwise the scalar ones. Strain: the stored
/// energy of this update (UpdateContext::energy_snapshot).
struct LinearLoop {
  const std::uint32_t* __restrict i1;
  const std::uint32_t* __restrict i2;
  const double* __restrict x;
  const double* __restrict y;
  const double* __restrict vx;
  const double* __restrict vy;
  const double* __restrict w;
  const double* __restrict r;
  double* __restrict fs;
  double* __restrict out;
  double two_estar, inv_kappa, kappa_over_two_estar, mu, dt;

  /// A pair with one open contact computes both and writes zeros for the open one (the formulas
  /// are finite there: dist >= R1 + R2 > 0); a pair with both open skips the arithmetic (a
  /// branch-free loop was measured 12 % slower in a packing at rest, where it is well predicted).
  /// An odd last contact fills both lanes and stores one.
  ///
  /// Frictionless (mu = 0, no energy tracking: the genesis, spec §6.1(4)) skips the shear
  /// update: with a zero cap every shear force is a signed zero (copysign(0, trial)), so the
  /// forces are fn n and the moments zero, bitwise the full update's non-zero values.
  template <bool Track, bool Strain, bool Frictionless = false>
  void run(std::size_t begin, std::size_t end, double& sum_strain, double& sum_friction) const {
    static_assert(!(Frictionless && Track), "the frictionless pass books no energy");
    using lanes::v2d;
    using lanes::v2m;
    // Local copies of the pointers: restrict on struct members does not stop the compiler from
    // reloading them from *this after every store through out/fs (measured in the profile).
    const std::uint32_t* __restrict ia = i1;
    const std::uint32_t* __restrict ib = i2;
    const double* __restrict px = x;
    const double* __restrict py = y;
    const double* __restrict pvx = vx;
    const double* __restrict pvy = vy;
    const double* __restrict pw = w;
    const double* __restrict pr = r;
    double* __restrict pfs = fs;
    double* __restrict po = out;
    const double c_two_estar = two_estar, c_inv_kappa = inv_kappa;
    const double c_k_over = kappa_over_two_estar, c_mu = mu, c_dt = dt;
    const v2d zero{0.0, 0.0};
    v2d s_strain = zero, s_friction = zero; // per-lane sums: added at the end
    for (std::size_t c = begin; c < end; c += 2) {
      const bool two = c + 1 < end;
      const std::size_t c1 = two ? c + 1 : c;
      const v2m counted{-1, two ? -1 : 0}; // lanes that belong to this call's sums
      const std::uint32_t a0 = ia[c], a1 = ia[c1], b0 = ib[c], b1 = ib[c1];
      const v2d ra = lanes::load(pr, a0, a1), rb = lanes::load(pr, b0, b1);
      const v2d rmin = lanes::select(rb < ra, rb, ra); // std::min(ra, rb)
      const v2d rsum = ra + rb;
      // k_n = E* 2 min(R) / (R1 + R2) (spec §2.1), computed here rather than stored: it saves
      // 8 bytes per contact, the radii are loaded anyway, and it follows radius changes. One
      // division gives both k_n and 1/k_s: q = 1 / (min(R) (R1 + R2)).
      const v2d q = 1.0 / (rmin * rsum);
      const v2d dx = lanes::load(px, b0, b1) - lanes::load(px, a0, a1);
      const v2d dy = lanes::load(py, b0, b1) - lanes::load(py, a0, a1);
      const v2d dist2 = dx * dx + dy * dy;
      const v2m touch = dist2 < rsum * rsum; // false for NaN positions, which then stay visible
      if constexpr (Frictionless) {
        v2d fx = zero, fy = zero;
        if (lanes::any(touch)) {
          const v2d kn = c_two_estar * rmin * rmin * q;
          const v2d dist = lanes::sqrt(dist2), inv = 1.0 / dist;
          const v2d fn = -kn * (dist - rsum);
          fx = lanes::select(touch, fn * (dx * inv), zero);
          fy = lanes::select(touch, fn * (dy * inv), zero);
        }
        double* o = po + 4 * c;
        pfs[c] = 0.0;
        o[0] = fx[0], o[1] = fy[0], o[2] = 0.0, o[3] = 0.0;
        if (two) {
          pfs[c + 1] = 0.0;
          o[4] = fx[1], o[5] = fy[1], o[6] = 0.0, o[7] = 0.0;
        }
        continue;
      }
      const v2d inv_ks = c_k_over * rsum * rsum * q;
      const v2d fs_old{pfs[c], pfs[c1]};
      // An open contact releases its shear spring's energy (F_s is forgotten).
      const v2d release = 0.5 * fs_old * fs_old * inv_ks;
      v2d fs_out = zero, fx = zero, fy = zero, m1 = zero, m2 = zero;
      if (!lanes::any(touch)) {
        if constexpr (Track)
          s_friction += lanes::select(counted, release, zero);
      } else {
        const v2d kn = c_two_estar * rmin * rmin * q;
        const v2d ks = kn * c_inv_kappa;
        const v2d dist = lanes::sqrt(dist2), inv = 1.0 / dist;
        const v2d nx = dx * inv, ny = dy * inv; // t = (-ny, nx)
        const v2d gap = dist - rsum;
        const v2d d1 = ra + 0.5 * gap, d2 = rb + 0.5 * gap;
        const v2d ut = -(lanes::load(pvx, b0, b1) - lanes::load(pvx, a0, a1)) * ny +
                       (lanes::load(pvy, b0, b1) - lanes::load(pvy, a0, a1)) * nx -
                       (lanes::load(pw, a0, a1) * d1 + lanes::load(pw, b0, b1) * d2);
        const v2d fn = -kn * gap;
        const v2d trial = fs_old - ks * ut * c_dt;
        const v2d cap = c_mu * fn;
        const v2m slip = lanes::abs(trial) > cap;
        const v2d fs_new = lanes::select(slip, lanes::copysign(cap, trial), trial);
        if constexpr (Track) {
          // Slip work = |capped force| x slip.
          const v2d slip_work = cap * (lanes::abs(trial) - cap) * inv_ks;
          s_friction += lanes::select(
              counted, lanes::select(touch, lanes::select(slip, slip_work, zero), release), zero);
          if constexpr (Strain)
            s_strain += lanes::select(touch & counted,
                                      0.5 * (fn * (-gap) + fs_new * fs_new * inv_ks), zero);
        }
        fs_out = lanes::select(touch, fs_new, zero);
        fx = lanes::select(touch, fn * nx - fs_new * ny, zero);
        fy = lanes::select(touch, fn * ny + fs_new * nx, zero);
        m1 = lanes::select(touch, -d1 * fs_new, zero);
        m2 = lanes::select(touch, -d2 * fs_new, zero);
      }
      double* o = po + 4 * c;
      pfs[c] = fs_out[0];
      o[0] = fx[0], o[1] = fy[0], o[2] = m1[0], o[3] = m2[0];
      if (two) {
        pfs[c + 1] = fs_out[1];
        o[4] = fx[1], o[5] = fy[1], o[6] = m1[1], o[7] = m2[1];
      }
    }
    sum_strain += s_strain[0] + s_strain[1];
    sum_friction += s_friction[0] + s_friction[1];
  }
};
} // namespace

void LinearBatch::update(const ParticleStore& p, double dt, const UpdateContext& ctx, ForceSpan out,
                         BatchEnergy& energy) {
  run_blocked_update(*this, p, dt, ctx, out, energy);
}

// Fixed blocks; with energy tracking their partial sums are added in block order, as block_sum
// does (contact_store.hpp): the same for any thread count.
constexpr std::size_t linear_block = 256;

std::size_t LinearBatch::begin_update(const ParticleStore& p, double dt, const UpdateContext& ctx,
                                      ForceSpan out) {
  pass_ = BlockedPass(p, dt, ctx, out);
  const std::size_t n_blocks = pass_.n_blocks(linear_block);
  if (ctx.track_energy)
    block_sums_.assign(2 * n_blocks, 0.0);
  return n_blocks;
}

void LinearBatch::update_block(std::size_t blk) {
  const ParticleStore& p = *pass_.particles;
  const double two_estar = 2.0 * model.effective_modulus;
  const LinearLoop loop{pairs.i1.data(),
                        pairs.i2.data(),
                        p.x.data(),
                        p.y.data(),
                        p.vx.data(),
                        p.vy.data(),
                        p.omega.data(),
                        p.radius.data(),
                        shear_force.data(),
                        pass_.out.data,
                        two_estar,
                        1.0 / model.stiffness_ratio,
                        model.stiffness_ratio / two_estar,
                        model.friction,
                        pass_.dt};
  const std::size_t b = pass_.first(blk, linear_block), e = pass_.last(blk, linear_block);
  if (pass_.track_energy) {
    double acc[2] = {0.0, 0.0};
    if (pass_.energy_snapshot)
      loop.run<true, true>(b, e, acc[0], acc[1]);
    else
      loop.run<true, false>(b, e, acc[0], acc[1]);
    block_sums_[2 * blk] = acc[0];
    block_sums_[2 * blk + 1] = acc[1];
    return;
  }
  double s = 0.0, f = 0.0;
  if (frictionless_pass(pass_.track_energy))
    loop.run<false, false, true>(b, e, s, f);
  else
    loop.run<false, false>(b, e, s, f);
}

void LinearBatch::end_update(const UpdateContext&, BatchEnergy& energy) {
  if (!pass_.track_energy)
    return;
  double strain = 0.0, friction = 0.0;
  for (std::size_t k = 0; k + 1 < block_sums_.size(); k += 2) {
    strain += block_sums_[k];
    friction += block_sums_[k + 1];
  }
  energy.strain = strain;
  energy.friction = friction;
}

void LinearBatch::stiffness(const ParticleStore& p, StiffnessSpan out) const {
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const double kn = model.normal_stiffness(p.radius[pairs.i1[c]], p.radius[pairs.i2[c]]);
    out.kn[c] = kn;
    out.ks[c] = kn / model.stiffness_ratio;
    out.kb[c] = 0.0;
  }
}

void LinearBatch::add_contact(const NewPair& np, const ParticleStore&) {
  pairs.push_back(np.id1, np.id2, np.i1, np.i2);
  shear_force.push_back(0.0);
}

void LinearBatch::keep_only(std::span<const std::uint32_t> keep) {
  stratum::dem::keep_only(pairs, keep);
  stratum::dem::keep_only(shear_force, keep);
}

std::size_t LinearBatch::n_touching(const ParticleStore& p) const {
  std::size_t n = 0;
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const std::uint32_t a = pairs.i1[c], b = pairs.i2[c];
    const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a], r = p.radius[a] + p.radius[b];
    if (dx * dx + dy * dy < r * r)
      ++n;
  }
  return n;
}

} // namespace stratum::dem
