#pragma once
// Genesis of the packings a run's specimens share (spec dem.md §7.1: one packing per seed serves
// every angle), spread over the MPI ranks like the specimens (specimen_scheduler.hpp) and then
// broadcast, so every rank holds every packing.
//
// Why broadcast rather than each rank packing the seeds it needs (issue 10 asks to decide): with
// dynamic scheduling every rank gets discs of every seed, so recomputing would cost each rank the
// whole genesis (n_seeds packings) instead of n_seeds / n_ranks; a broadcast packing is 3 doubles
// per particle (~28 kB for a 50 mm disc of 1200 particles ... 0.2 MB for 8000), sent once, and is
// bitwise the packing rank 0 would have computed (genesis is deterministic, so either choice gives
// the same numbers; docs/mpi.md has the measured costs).
#include "genesis_keys.hpp"

#include "stratum/dem/genesis.hpp"

#include <optional>
#include <string>
#include <vector>

namespace stratum::driver {

struct PackingJob {
  dem::GenesisParameters parameters; ///< with its seed
  GenesisKeys keys;                  ///< where the case sets its targets (genesis error messages)
  std::string label;                 ///< for messages, e.g. "point_01/seed_2"
  int dem_threads = 1; ///< threads of the genesis when it runs alone in its process (0: all)
  bool needed = true;  ///< false: no specimen of it is left to run (resume)
};

struct PackingSet {
  std::vector<std::optional<dem::Packing>> packings; ///< per job; nullopt: not needed or failed
  std::vector<std::string> errors;                   ///< per job: the genesis error, or ""
  bool interrupted = false;
};

class PackingCache;

/// Packs every needed job (collective over the ranks), taking a packing from `cache` when it holds
/// it (packing_cache.hpp); rank 0 logs each packing's report unless quiet.
PackingSet pack_specimens(const std::vector<PackingJob>& jobs, bool quiet,
                          const PackingCache& cache);

/// A packing as bytes (positions, radii, report; bitwise) and back. The parameters are not
/// stored: from_bytes takes them from the job.
std::string packing_to_bytes(const dem::Packing& p);
dem::Packing packing_from_bytes(const std::string& bytes, const dem::GenesisParameters& parameters);

} // namespace stratum::driver
