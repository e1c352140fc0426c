#pragma once
// A directory of finished packings, keyed by everything that decides a packing (`stratum run
// --packing-cache DIR`, `stratum calibrate --packing-cache DIR`). PFC users make a specimen once
// and restore it for every test of a calibration; here the genesis (spec dem.md §6.1, 40-50 % of a
// 50 mm disc's run) is skipped whenever a run asks for a packing an earlier run already made.
//
// Why the result cannot differ from a fresh genesis: the genesis is deterministic (any thread
// count), the cache stores its output bitwise (packing_to_bytes), and the key holds every
// GenesisParameters field that the packing depends on plus the build that made it (code_version
// and a hash of the executable's bytes: a packing of another build is never used). A file whose
// content hash, format or key does not match is not used (a warning says why) and the genesis
// runs and rewrites it.
#include "genesis_keys.hpp"

#include "stratum/dem/genesis.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace stratum::driver {

/// Each packing-deciding field of `g` in exact (hexadecimal floating-point) form: two parameter
/// sets with the same text give the same packing. The thread count and the logging flags are not
/// part of it: they do not change the packing.
std::string packing_parameters_text(const dem::GenesisParameters& g);

/// The text every cached packing is keyed by: the build identity (code version and a hash of the
/// executable; throws std::invalid_argument if the executable cannot be read), then
/// packing_parameters_text.
std::string packing_cache_key(const dem::GenesisParameters& g);

class PackingCache {
public:
  PackingCache() = default; ///< disabled: load() misses, store() does nothing
  /// Uses `directory` (made by the first store). Throws std::invalid_argument naming the path and
  /// the reason when it exists and is not a directory (or this executable cannot be read for the
  /// key), before the run writes anything.
  explicit PackingCache(const std::filesystem::path& directory);

  bool enabled() const { return !directory_.empty(); }
  const std::filesystem::path& directory() const { return directory_; }
  /// The file of the packing `g` asks for: DIR/packing_<FNV-1a 64 of the key>.bin.
  std::filesystem::path file_for(const dem::GenesisParameters& g) const;

  /// The cached packing of `g`, or nullopt when there is none or the file is unusable (then a
  /// warning on stderr names the file and the reason). The packing's parameters are `g`.
  std::optional<dem::Packing> load(const dem::GenesisParameters& g) const;
  /// Writes `p` (its own parameters are the key) atomically, creating the directory if missing; a
  /// failure is a warning on stderr, not an error, since the run's results do not depend on it.
  void store(const dem::Packing& p) const;

private:
  std::filesystem::path directory_;
};

/// Where a packing came from, for the run's log and its genesis_wall_s.
struct CachedPacking {
  dem::Packing packing;
  bool from_cache = false;
  double original_wall_seconds = 0.0; ///< genesis time of the run that made it
};

/// The packing of `g`: from the cache when it holds it, else by dem::pack_specimen (then stored).
/// A cached packing's report keeps its genesis figures except wall_seconds and cpu_seconds, which
/// become the load time (what this run spent on it). A genesis that cannot reach its porosity or
/// locked-in stress throws CaseError naming the case's key when `keys` has a table
/// (GenesisKeys::describe), else dem::GenesisError.
CachedPacking pack_specimen_cached(const dem::GenesisParameters& g, const PackingCache& cache,
                                   const GenesisKeys& keys = {});

} // namespace stratum::driver
