#pragma once
// Helpers shared by the DEM core tests (not a test file itself).
#include "stratum/dem/box_packing.hpp"
#include "stratum/dem/simulation.hpp"

#include <cstdint>
#include <memory>
#include <random>

namespace stratum::dem::test {

/// Uniform [0, 1) from raw engine bits (portable across standard libraries).
inline double uniform01(std::mt19937_64& rng) {
  return double(rng() >> 11) * 0x1.0p-53;
}

/// A relaxed packing of n disks (the benchmark's material: E* = 30 GPa, kappa* = 2.5, mu = 0.5,
/// alpha = 0.7, radii in [0.2, 0.332] mm) in a frictionless box.
inline std::unique_ptr<LinearSimulation> relaxed_packing(std::size_t n, std::uint64_t seed = 1,
                                                         double pressure = 7e6) {
  auto sim = std::make_unique<LinearSimulation>();
  sim->linear_model().effective_modulus = 30e9;
  sim->linear_model().stiffness_ratio = 2.5;
  sim->linear_model().friction = 0.5;
  BoxPackingOptions o;
  o.n_particles = n;
  o.seed = seed;
  o.pressure = pressure;
  make_box_packing(*sim, o);
  return sim;
}

} // namespace stratum::dem::test
