#pragma once
// Helpers shared by the hard-case tests of issue 9 (ctest label `stability`); not a test file.
// Small specimens only: the whole label must run in a few minutes on a busy 2-core machine.
#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/genesis.hpp"
#include "stratum/dem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace stability_test {

using namespace stratum;

/// Uniform [0, 1) from raw engine bits (portable across standard libraries).
inline double uniform01(std::mt19937_64& rng) {
  return double(rng() >> 11) * 0x1.0p-53;
}

/// A small packed disc (genesis of spec dem.md §6.1). The hard cases test the dynamics on top of
/// it, not genesis itself (test_genesis), so the porosity and σ0 tolerances are loose.
inline dem::GenesisParameters small_disc_parameters(double diameter, double min_radius,
                                                    double radius_ratio, std::uint64_t seed = 1) {
  dem::GenesisParameters gp;
  gp.diameter = diameter;
  gp.min_radius = min_radius;
  gp.radius_ratio = radius_ratio;
  gp.seed = seed;
  gp.porosity_tolerance = 0.05;
  gp.stress_tolerance = 0.3;
  return gp;
}

/// Random velocities of magnitude up to v0 per component and spins up to v0/R (an elastic shake).
inline void shake(dem::ParticleStore& p, double v0, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = v0 * (2.0 * uniform01(rng) - 1.0);
    p.vy[i] = v0 * (2.0 * uniform01(rng) - 1.0);
    p.omega[i] = v0 / p.radius[i] * (2.0 * uniform01(rng) - 1.0);
  }
}

/// max_i ½ m_i |v_i|² (translation) [J/m], with the real mass.
inline double max_particle_kinetic(const dem::ParticleStore& p) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e = std::max(e, 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]));
  return e;
}

/// True if every particle's position and velocity is finite.
inline bool all_finite(const dem::ParticleStore& p) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.vx[i]) ||
        !std::isfinite(p.vy[i]) || !std::isfinite(p.omega[i]))
      return false;
  return true;
}

} // namespace stability_test
