// The packing cache (see packing_cache.hpp).
#include "packing_cache.hpp"

#include "atomic_file.hpp"
#include "code_version.hpp"
#include "specimen_packings.hpp"
#include "specimen_scheduler.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>

namespace stratum::driver {

namespace {

// A new GenesisParameters field changes this size: add the field to packing_parameters_text (or
// say there why it does not decide the packing), then update the figure.
static_assert(sizeof(dem::GenesisParameters) == 232,
              "GenesisParameters changed: update packing_parameters_text");

constexpr char kMagic[] = "stratum-packing-cache 1\n";

void put_u64(std::string& out, std::uint64_t v) {
  char buf[sizeof v];
  std::memcpy(buf, &v, sizeof v);
  out.append(buf, sizeof v);
}

std::uint64_t take_u64(const std::string& in, std::size_t& pos) {
  std::uint64_t v = 0;
  if (pos + sizeof v > in.size())
    throw std::runtime_error("truncated");
  std::memcpy(&v, in.data() + pos, sizeof v);
  pos += sizeof v;
  return v;
}

std::string take_bytes(const std::string& in, std::size_t& pos) {
  const std::uint64_t n = take_u64(in, pos);
  if (n > in.size() - pos)
    throw std::runtime_error("truncated");
  std::string s = in.substr(pos, n);
  pos += n;
  return s;
}

// The build: its code version and a hash of the executable's bytes. The version alone cannot
// tell builds apart: two builds of one commit with different uncommitted changes share it, and so
// do a default and a -march=native build (FMA contraction changes the packing's last bits).
std::string build_identity() {
  std::ifstream in("/proc/self/exe", std::ios::binary);
  const std::string exe((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in || exe.empty())
    throw std::invalid_argument("--packing-cache: cannot read this executable (/proc/self/exe), "
                                "so a packing made by another build could not be told apart");
  return code_version() + " executable " + text_fingerprint(exe);
}

void line(std::string& out, const char* name, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v); // exact: two keys are equal only for equal doubles
  out += name;
  out += " = ";
  out += buf;
  out += '\n';
}

void line(std::string& out, const char* name, std::int64_t v) {
  out += name;
  out += " = ";
  out += std::to_string(v);
  out += '\n';
}

} // namespace

std::string packing_parameters_text(const dem::GenesisParameters& g) {
  std::string k = g.shape == dem::VesselShape::circle ? "shape = circle\n" : "shape = rectangle\n";
  line(k, "diameter", g.diameter);
  line(k, "width", g.width);
  line(k, "height", g.height);
  line(k, "center_x", g.center_x);
  line(k, "center_y", g.center_y);
  line(k, "min_radius", g.min_radius);
  line(k, "radius_ratio", g.radius_ratio);
  line(k, "porosity", g.porosity);
  line(k, "porosity_tolerance", g.porosity_tolerance);
  line(k, "locked_in_stress", g.locked_in_stress);
  line(k, "stress_tolerance", g.stress_tolerance);
  line(k, "density", g.density);
  line(k, "effective_modulus", g.effective_modulus);
  line(k, "stiffness_ratio", g.stiffness_ratio);
  line(k, "local_damping", g.local_damping);
  line(k, "initial_radius_factor", g.initial_radius_factor);
  line(k, "n_expansion_stages", std::int64_t{g.n_expansion_stages});
  line(k, "steps_per_stage", std::int64_t{g.steps_per_stage});
  line(k, "expansion_ratio_tolerance", g.expansion_ratio_tolerance);
  line(k, "equilibrium_ratio_tolerance", g.equilibrium_ratio_tolerance);
  line(k, "final_ratio_tolerance", g.final_ratio_tolerance);
  line(k, "check_interval", std::int64_t{g.check_interval});
  line(k, "max_relax_steps", std::int64_t{g.max_relax_steps});
  line(k, "max_growth_step", g.max_growth_step);
  line(k, "max_stress_iterations", std::int64_t{g.max_stress_iterations});
  line(k, "floater_fraction", g.floater_fraction);
  line(k, "max_floater_iterations", std::int64_t{g.max_floater_iterations});
  line(k, "max_floater_growth", g.max_floater_growth);
  line(k, "seed", static_cast<std::int64_t>(g.seed));
  // Not keyed: n_threads (results do not depend on it, genesis.hpp), adaptive_threads (which
  // thread count runs a step) and verbose (logging).
  return k;
}

std::string packing_cache_key(const dem::GenesisParameters& g) {
  static const std::string build = build_identity(); // ~10 ms, once per process
  return "build = " + build + "\n" + packing_parameters_text(g);
}

PackingCache::PackingCache(const std::filesystem::path& directory) : directory_(directory) {
  if (directory_.empty())
    throw std::invalid_argument("--packing-cache: the directory is empty");
  std::error_code ec;
  if (std::filesystem::exists(directory_, ec) && !std::filesystem::is_directory(directory_, ec))
    throw std::invalid_argument("--packing-cache " + directory_.string() +
                                ": exists and is not a directory");
  // The directory is made by the first store(), so a run refused for bad input creates nothing.
  (void)packing_cache_key(dem::GenesisParameters{}); // an unreadable executable fails here
}

std::filesystem::path PackingCache::file_for(const dem::GenesisParameters& g) const {
  return directory_ / ("packing_" + text_fingerprint(packing_cache_key(g)) + ".bin");
}

std::optional<dem::Packing> PackingCache::load(const dem::GenesisParameters& g) const {
  if (!enabled())
    return std::nullopt;
  const std::filesystem::path file = file_for(g);
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return std::nullopt; // not cached yet
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    const std::size_t n_magic = sizeof kMagic - 1;
    if (bytes.compare(0, n_magic, kMagic) != 0)
      throw std::runtime_error("not a Stratum packing-cache file of format 1");
    if (bytes.size() < n_magic + 8)
      throw std::runtime_error("truncated");
    std::size_t hash_pos = bytes.size() - 8;
    std::size_t pos = hash_pos;
    if (take_u64(bytes, pos) != fnv1a64(std::string_view(bytes).substr(0, hash_pos)))
      throw std::runtime_error("damaged: the content hash does not match");
    pos = n_magic;
    const std::string key = take_bytes(bytes, pos);
    if (key != packing_cache_key(g))
      throw std::runtime_error("it holds another packing (the key differs)");
    const std::string payload = take_bytes(bytes, pos);
    if (pos != hash_pos)
      throw std::runtime_error("inconsistent sizes");
    dem::Packing p = packing_from_bytes(payload, g);
    if (p.x.size() != p.report.n_particles)
      throw std::runtime_error("inconsistent particle count");
    return p;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warning: packing cache %s is not used (%s); the genesis runs again\n",
                 file.string().c_str(), e.what());
    return std::nullopt;
  }
}

void PackingCache::store(const dem::Packing& p) const {
  if (!enabled())
    return;
  std::string bytes(kMagic);
  const std::string key = packing_cache_key(p.parameters);
  put_u64(bytes, key.size());
  bytes += key;
  const std::string payload = packing_to_bytes(p);
  put_u64(bytes, payload.size());
  bytes += payload;
  put_u64(bytes, fnv1a64(bytes));
  try {
    std::error_code ec;
    std::filesystem::create_directories(directory_, ec);
    if (ec)
      throw std::runtime_error("cannot create " + directory_.string() + ": " + ec.message());
    write_file_atomically(file_for(p.parameters), bytes);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warning: packing cache: %s (the run goes on without it)\n", e.what());
  }
}

CachedPacking pack_specimen_cached(const dem::GenesisParameters& g, const PackingCache& cache,
                                   const GenesisKeys& keys) {
  CachedPacking out;
  const auto t0 = std::chrono::steady_clock::now();
  if (std::optional<dem::Packing> p = cache.load(g)) {
    out.packing = std::move(*p);
    out.from_cache = true;
    out.original_wall_seconds = out.packing.report.wall_seconds;
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.packing.report.wall_seconds = w;
    out.packing.report.cpu_seconds = w; // one thread read it
    return out;
  }
  try {
    out.packing = dem::pack_specimen(g);
  } catch (const dem::GenesisError& e) {
    if (keys.table.empty())
      throw;
    throw CaseError(keys.describe(e));
  }
  out.original_wall_seconds = out.packing.report.wall_seconds;
  cache.store(out.packing);
  return out;
}

} // namespace stratum::driver
