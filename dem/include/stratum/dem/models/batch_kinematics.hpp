#pragma once
// Gathering one contact's PairKinematics from the particle store (used by the FJ and SJ batches).
#include "stratum/dem/contact_kernel.hpp"
#include "stratum/dem/particles.hpp"

#include <cstdint>

namespace stratum::dem {

/// Kinematics of the pair (a, b), storage indices, piece 1 = a (contact_kernel.hpp conventions).
inline PairKinematics pair_kinematics(const ParticleStore& p, std::uint32_t a, std::uint32_t b) {
  return PairKinematics{p.x[a], p.y[a], p.vx[a], p.vy[a], p.omega[a], p.radius[a],
                        p.x[b], p.y[b], p.vx[b], p.vy[b], p.omega[b], p.radius[b]};
}

} // namespace stratum::dem
