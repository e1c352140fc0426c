#pragma once
// The flat-joint variant of `stratum bench dem` (issue 3), called from bench_dem.cpp.
#include <cstddef>
#include <cstdint>

namespace stratum::driver {

/// Times `steps` steps of a box packing of `particles` disks with every touching contact a bonded
/// flat joint (N_r = 2); prints a JSON line like the linear benchmark.
int run_bench_dem_flat_joint(std::size_t particles, int threads, std::size_t steps,
                             std::size_t warmup, std::uint64_t seed, bool energy);

} // namespace stratum::driver
