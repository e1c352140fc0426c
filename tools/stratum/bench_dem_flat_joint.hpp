#pragma once
// The flat-joint variant of `stratum bench dem` (issue 3), called from bench_dem.cpp.
#include "stratum/dem/particles.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

namespace stratum::driver {

struct BenchFlatJointOptions {
  std::size_t particles = 10000;
  int threads = 1;
  std::size_t steps = 2000;
  std::size_t warmup = 200;
  std::uint64_t seed = 1;
  bool energy = true;
  int repeats = 1;
  /// The disks to bond (the peer's packing read by bench_dem.cpp); nullptr = a box packing of
  /// `particles` disks. A given packing is bonded stress-free (spec §3.2 option B): its contacts
  /// were at rest under another stiffness, so bonds with the reference gap 0 would launch it.
  const dem::ParticleStore* packing = nullptr;
  std::string packing_name = "box";
};

/// Times `steps` steps of a packing with every touching contact a bonded flat joint (N_r = 2);
/// prints a JSON line like the linear benchmark.
int run_bench_dem_flat_joint(const BenchFlatJointOptions& options);

} // namespace stratum::driver
