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
inline PairKinematics kinematics(const ParticleStore& p, std::uint32_t a, std::uint32_t b) {
  return PairKinematics{p.x[a], p.y[a], p.vx[a], p.vy[a], p.omega[a], p.radius[a],
                        p.x[b], p.y[b], p.vx[b], p.vy[b], p.omega[b], p.radius[b]};
}
} // namespace

void LinearBatch::update(const ParticleStore& p, double dt, const UpdateContext& ctx, ForceSpan out,
                         BatchEnergy& energy) {
  const std::size_t n = pairs.size();
  const std::uint32_t* i1 = pairs.i1.data();
  const std::uint32_t* i2 = pairs.i2.data();
  double* fs = shear_force.data();
  const double two_estar = 2.0 * model.effective_modulus, inv_kappa = 1.0 / model.stiffness_ratio;
  const double kappa_over_two_estar = model.stiffness_ratio / two_estar;
  const double mu = model.friction;
  const bool track = ctx.track_energy;
  auto body = [&](std::size_t begin, std::size_t end, double* acc) {
    // Local sums: acc may alias the output arrays as far as the compiler knows, and updating it in
    // memory every iteration would serialise the loop.
    double sum_strain = 0.0, sum_friction = 0.0;
    for (std::size_t c = begin; c < end; ++c) {
      const std::uint32_t a = i1[c], b = i2[c];
      const double ra = p.radius[a], rb = p.radius[b];
      // k_n = E* 2 min(R) / (R1 + R2) (spec §2.1), computed here rather than stored: it saves
      // 8 bytes per contact, the radii are loaded anyway, and it follows radius changes. One
      // division gives both k_n and 1/k_s: q = 1 / (min(R) (R1 + R2)).
      const double rmin = std::min(ra, rb), rsum = ra + rb;
      const double q = 1.0 / (rmin * rsum);
      const double kn = two_estar * rmin * rmin * q;
      const double inv_ks = kappa_over_two_estar * rsum * rsum * q;
      double strain = 0.0, friction = 0.0;
      const ContactForce f = linear_contact_force(kinematics(p, a, b), kn, kn * inv_kappa, inv_ks,
                                                  mu, dt, fs[c], track, strain, friction);
      out.store(c, f);
      sum_strain += strain;
      sum_friction += friction;
    }
    acc[0] += sum_strain;
    acc[1] += sum_friction;
  };
  if (track) {
    const auto sums = block_sum<2>(n, ctx.n_threads, body);
    energy.strain = sums[0];
    energy.friction = sums[1];
  } else {
    constexpr std::size_t chunk = 256;
    const std::size_t n_chunks = (n + chunk - 1) / chunk;
#pragma omp parallel for num_threads(ctx.n_threads) schedule(static)
    for (std::size_t k = 0; k < n_chunks; ++k) {
      double acc[2] = {0.0, 0.0};
      body(k * chunk, std::min(n, (k + 1) * chunk), acc);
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
