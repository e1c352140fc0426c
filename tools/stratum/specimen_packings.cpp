// Distributed genesis (see specimen_packings.hpp).
#include "specimen_packings.hpp"

#include "mpi_context.hpp"
#include "packing_cache.hpp"
#include "specimen_scheduler.hpp"

#include <cstdint>
#include <cstring>
#include <iostream>
#include <stdexcept>

namespace stratum::driver {

namespace {

template <class T> void put(std::string& out, T v) {
  char buf[sizeof(T)];
  std::memcpy(buf, &v, sizeof(T));
  out.append(buf, sizeof(T));
}

template <class T> T take(const std::string& in, std::size_t& pos) {
  if (pos + sizeof(T) > in.size())
    throw std::runtime_error("packing bytes: truncated");
  T v;
  std::memcpy(&v, in.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}

void put_vector(std::string& out, const std::vector<double>& v) {
  put<std::uint64_t>(out, v.size());
  out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
}

std::vector<double> take_vector(const std::string& in, std::size_t& pos) {
  const auto n = static_cast<std::size_t>(take<std::uint64_t>(in, pos));
  if (pos + n * sizeof(double) > in.size())
    throw std::runtime_error("packing bytes: truncated");
  std::vector<double> v(n);
  std::memcpy(v.data(), in.data() + pos, n * sizeof(double));
  pos += n * sizeof(double);
  return v;
}

} // namespace

std::string packing_to_bytes(const dem::Packing& p) {
  std::string out;
  const auto& r = p.report;
  for (std::size_t v : {r.n_particles, r.n_steps, r.n_flat_joints, r.n_bonded, r.n_gapped, r.n_slit,
                        r.n_smooth_joints, r.n_smooth_joints_gapped})
    put<std::uint64_t>(out, v);
  put<std::int64_t>(out, r.n_stress_iterations);
  for (double v : {r.porosity, r.mean_coordination, r.fabric_ratio, r.mean_stress,
                   r.floater_fraction, r.mean_stress_after_release, r.wall_seconds, r.cpu_seconds})
    put<double>(out, v);
  put_vector(out, p.x);
  put_vector(out, p.y);
  put_vector(out, p.radius);
  return out;
}

dem::Packing packing_from_bytes(const std::string& bytes,
                                const dem::GenesisParameters& parameters) {
  dem::Packing p;
  p.parameters = parameters;
  std::size_t pos = 0;
  auto& r = p.report;
  for (std::size_t* v : {&r.n_particles, &r.n_steps, &r.n_flat_joints, &r.n_bonded, &r.n_gapped,
                         &r.n_slit, &r.n_smooth_joints, &r.n_smooth_joints_gapped})
    *v = static_cast<std::size_t>(take<std::uint64_t>(bytes, pos));
  r.n_stress_iterations = static_cast<int>(take<std::int64_t>(bytes, pos));
  for (double* v :
       {&r.porosity, &r.mean_coordination, &r.fabric_ratio, &r.mean_stress, &r.floater_fraction,
        &r.mean_stress_after_release, &r.wall_seconds, &r.cpu_seconds})
    *v = take<double>(bytes, pos);
  p.x = take_vector(bytes, pos);
  p.y = take_vector(bytes, pos);
  p.radius = take_vector(bytes, pos);
  if (pos != bytes.size() || p.y.size() != p.x.size() || p.radius.size() != p.x.size())
    throw std::runtime_error("packing bytes: inconsistent sizes");
  return p;
}

PackingSet pack_specimens(const std::vector<PackingJob>& jobs, bool quiet,
                          const PackingCache& cache) {
  // Only the needed jobs are scheduled; `map` takes a schedule index to a job index.
  std::vector<std::size_t> map;
  for (std::size_t i = 0; i < jobs.size(); ++i)
    if (jobs[i].needed)
      map.push_back(i);
  SpecimenSchedule s;
  s.n_jobs = map.size();
  s.results_on_every_rank = true;
  s.label = [&](std::size_t k) { return jobs[map[k]].label; };
  // A result is one byte, 'C' (from the cache) or 'G' (a genesis), then the packing; a cached one
  // also carries the genesis time of the run that made it, for the log.
  s.run = [&](const SpecimenTask& t) -> std::optional<std::string> {
    dem::GenesisParameters g = jobs[map[t.index]].parameters;
    g.n_threads = t.dem_threads(jobs[map[t.index]].dem_threads);
    const CachedPacking c = pack_specimen_cached(g, cache, jobs[map[t.index]].keys);
    std::string out(1, c.from_cache ? 'C' : 'G');
    out.append(reinterpret_cast<const char*>(&c.original_wall_seconds), sizeof(double));
    return out + packing_to_bytes(c.packing);
  };
  auto unwrap = [&](std::size_t k, const std::string& bytes) {
    if (bytes.size() < 1 + sizeof(double))
      throw std::runtime_error("packing bytes: truncated");
    return packing_from_bytes(bytes.substr(1 + sizeof(double)), jobs[map[k]].parameters);
  };
  if (!quiet)
    s.on_result = [&](std::size_t k, const std::string& bytes, int rank) {
      const dem::Packing p = unwrap(k, bytes);
      std::cerr << "genesis " << jobs[map[k]].label << " (rank " << rank << "): ";
      if (bytes[0] == 'C') {
        double made = 0.0;
        std::memcpy(&made, bytes.data() + 1, sizeof made);
        std::cerr << "from the packing cache " << cache.file_for(jobs[map[k]].parameters).string()
                  << " (its genesis took " << made << " s; read in " << p.report.wall_seconds
                  << " s): ";
      }
      std::cerr << p.report.summary() << "\n";
    };
  const ScheduleOutcome o = run_specimens(s);
  PackingSet out;
  out.packings.resize(jobs.size());
  out.errors.assign(jobs.size(), std::string());
  out.interrupted = o.interrupted;
  for (std::size_t k = 0; k < map.size(); ++k)
    if (o.results[k])
      out.packings[map[k]] = unwrap(k, *o.results[k]);
  for (const auto& f : o.failures)
    out.errors[map[f.index]] = "genesis failed (rank " + std::to_string(f.rank) + "): " + f.message;
  return out;
}

} // namespace stratum::driver
