#include "stratum/dem/models/linear.hpp"

#include "stratum/dem/parameter_check.hpp"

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
/// The contacts [begin, end) of a linear batch. Track is a template parameter so that the loop
/// without energy bookkeeping carries none of its flops or branches, and the particle arrays are
/// restrict pointers hoisted out of the loop (the stores to forces and shear history cannot then
/// force reloads). The arithmetic is linear_contact_force's, so results are unchanged.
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

  template <bool Track>
  void run(std::size_t begin, std::size_t end, double& sum_strain, double& sum_friction) const {
    double s_strain = 0.0, s_friction = 0.0; // local sums: written back once
    for (std::size_t c = begin; c < end; ++c) {
      const std::uint32_t a = i1[c], b = i2[c];
      const double ra = r[a], rb = r[b];
      // k_n = E* 2 min(R) / (R1 + R2) (spec §2.1), computed here rather than stored: it saves
      // 8 bytes per contact, the radii are loaded anyway, and it follows radius changes. One
      // division gives both k_n and 1/k_s: q = 1 / (min(R) (R1 + R2)).
      const double rmin = std::min(ra, rb), rsum = ra + rb;
      const double q = 1.0 / (rmin * rsum);
      const double kn = two_estar * rmin * rmin * q;
      const double inv_ks = kappa_over_two_estar * rsum * rsum * q;
      double strain = 0.0, friction = 0.0;
      const PairKinematics k{x[a], y[a], vx[a], vy[a], w[a], ra,
                             x[b], y[b], vx[b], vy[b], w[b], rb};
      const ContactForce f = linear_contact_force(k, kn, kn * inv_kappa, inv_ks, mu, dt, fs[c],
                                                  Track, strain, friction);
      double* o = out + 4 * c;
      o[0] = f.fx, o[1] = f.fy, o[2] = f.m1, o[3] = f.m2;
      if constexpr (Track) {
        s_strain += strain;
        s_friction += friction;
      }
    }
    sum_strain += s_strain;
    sum_friction += s_friction;
  }
};
} // namespace

void LinearBatch::update(const ParticleStore& p, double dt, const UpdateContext& ctx, ForceSpan out,
                         BatchEnergy& energy) {
  const std::size_t n = pairs.size();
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
                        out.data,
                        two_estar,
                        1.0 / model.stiffness_ratio,
                        model.stiffness_ratio / two_estar,
                        model.friction,
                        dt};
  if (ctx.track_energy) {
    const auto sums =
        block_sum<2>(n, ctx.n_threads, [&](std::size_t b, std::size_t e, double* acc) {
          loop.run<true>(b, e, acc[0], acc[1]);
        });
    energy.strain = sums[0];
    energy.friction = sums[1];
  } else {
    constexpr std::size_t chunk = 256;
    const std::size_t n_chunks = (n + chunk - 1) / chunk;
#pragma omp parallel for num_threads(ctx.n_threads) schedule(static)
    for (std::size_t k = 0; k < n_chunks; ++k) {
      double s = 0.0, f = 0.0;
      loop.run<false>(k * chunk, std::min(n, (k + 1) * chunk), s, f);
    }
  }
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
