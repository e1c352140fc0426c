// `stratum bench grid` and `stratum bench cholmod` (issue 5 "Performance"): explicit zone-steps per
// second of the TI grid, and CHOLMOD factor + solve time and memory of the same operator.
//
//   stratum bench grid --zones 100000 --threads 1 --steps 200
//   stratum bench cholmod --unknowns 100000
//
// The grid is the elastic_hole ring grid (Table 6 at 30 deg, so C16, C26 != 0), in static mode with
// the default local damping, i.e. exactly the loop a quasi-static run executes. Each prints
// human-readable lines and one JSON object on its last line.
#include "bench_command.hpp"
#include "json_writer.hpp"

#include "stratum/continuum/elastic_hole.hpp"
#include "stratum/continuum/static_solve.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <memory>
#include <numbers>
#include <stdexcept>

namespace stratum::driver {

namespace {

struct GridBenchOptions {
  long zones = 100000;
  int threads = 1;
  long steps = 200;
};

struct CholmodBenchOptions {
  long unknowns = 100000;
  int threads = 1;
};

// A ring grid with about n zones, n_around = 3 n_radial (zones roughly square with grading 4).
continuum::ElasticHoleSpec bench_spec(long n_zones) {
  continuum::ElasticHoleSpec s;
  s.material = continuum::TransverselyIsotropicConstants::table6(30.0 * std::numbers::pi / 180.0);
  const int n_radial = std::max(2, static_cast<int>(std::lround(std::sqrt(n_zones / 3.0))));
  int n_around = static_cast<int>(std::lround(static_cast<double>(n_zones) / n_radial / 8.0)) * 8;
  s.n_around = std::max(8, n_around);
  s.n_radial = n_radial;
  s.grading = 4.0;
  s.outer = continuum::HoleOuterBoundary::exact_displacement;
  return s;
}

int run_grid_bench(const GridBenchOptions& o) {
  if (o.zones < 64)
    throw std::invalid_argument("bench grid --zones must be >= 64");
  if (o.threads < 1)
    throw std::invalid_argument("bench grid --threads must be >= 1");
  if (o.steps < 1)
    throw std::invalid_argument("bench grid --steps must be >= 1");
  omp_set_num_threads(o.threads);
  const auto spec = bench_spec(o.zones);
  auto model = continuum::make_elastic_hole_model(spec);
  model.cycle(std::max<long>(1, o.steps / 10)); // warm-up: first touch, timestep
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  model.cycle(o.steps);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Process CPU time (all threads): on a shared machine the wall time includes time the process
  // was not running; CPU time per zone-step is the per-core throughput.
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double work = static_cast<double>(model.n_zones()) * static_cast<double>(o.steps);
  const double zs = work / secs;
  std::cout << "bench grid: " << model.n_zones() << " zones (" << spec.n_around << " x "
            << spec.n_radial << "), " << model.n_nodes() << " nodes, " << o.threads
            << " thread(s), " << o.steps << " steps in " << secs << " s: " << zs
            << " zone-steps/s (wall), " << work / cpu
            << " zone-steps per CPU second (target >= 2e7 on 1 thread)\n";
  JsonWriter j;
  j.begin_object()
      .field("benchmark", "grid")
      .field("zones", static_cast<std::int64_t>(model.n_zones()))
      .field("nodes", static_cast<std::int64_t>(model.n_nodes()))
      .field("threads", o.threads)
      .field("steps", static_cast<std::int64_t>(o.steps))
      .field("wall_time_s", secs)
      .field("zone_steps_per_s", zs)
      .field("ns_per_zone_step", 1e9 / zs)
      .field("cpu_time_s", cpu)
      .field("zone_steps_per_cpu_s", work / cpu)
      .field("final_ratio", model.ratio().mean)
      .end_object();
  std::cout << one_line(j.str()) << "\n";
  return 0;
}

int run_cholmod_bench(const CholmodBenchOptions& o) {
  if (o.unknowns < 100)
    throw std::invalid_argument("bench cholmod --unknowns must be >= 100");
  omp_set_num_threads(o.threads);
  // Free DOFs ~ 2 x nodes ~ 2 x zones for a ring grid.
  const auto spec = bench_spec(o.unknowns / 2);
  auto model = continuum::make_elastic_hole_model(spec);
  const auto t0 = std::chrono::steady_clock::now();
  const auto sol = continuum::solve_static_cholmod(model);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& st = sol.stats;
  std::cout << "bench cholmod: " << st.n_unknowns << " unknowns, nnz(K lower) " << st.nnz_matrix
            << ", nnz(L) " << st.nnz_factor << (st.supernodal ? " (supernodal)" : " (simplicial)")
            << "\n  assemble " << st.assemble_s << " s, analyse " << st.analyse_s << " s, factor "
            << st.factor_s << " s, solve " << st.solve_s << " s, peak CHOLMOD memory "
            << st.peak_memory_bytes / 1048576.0 << " MiB, residual " << st.relative_residual
            << "\n";
  JsonWriter j;
  j.begin_object()
      .field("benchmark", "cholmod")
      .field("unknowns", static_cast<std::int64_t>(st.n_unknowns))
      .field("nnz_matrix", static_cast<std::int64_t>(st.nnz_matrix))
      .field("nnz_factor", st.nnz_factor)
      .field("supernodal", st.supernodal)
      .field("assemble_s", st.assemble_s)
      .field("analyse_s", st.analyse_s)
      .field("factor_s", st.factor_s)
      .field("solve_s", st.solve_s)
      .field("factor_plus_solve_s", st.analyse_s + st.factor_s + st.solve_s)
      .field("total_s", total)
      .field("peak_memory_bytes", st.peak_memory_bytes)
      .field("relative_residual", st.relative_residual)
      .end_object();
  std::cout << one_line(j.str()) << "\n";
  return 0;
}

} // namespace

void register_bench_grid_command(CLI::App& app) {
  CLI::App* bench = bench_command(app);
  auto go = std::make_shared<GridBenchOptions>();
  CLI::App* grid = bench->add_subcommand("grid", "explicit TI grid: zone-steps per second");
  grid->add_option("--zones", go->zones, "approximate number of zones")->capture_default_str();
  grid->add_option("--threads", go->threads, "OpenMP threads")->capture_default_str();
  grid->add_option("--steps", go->steps, "timed steps")->capture_default_str();
  add_benchmark(grid, [go] { return run_grid_bench(*go); });
  auto co = std::make_shared<CholmodBenchOptions>();
  CLI::App* chol = bench->add_subcommand("cholmod", "CHOLMOD factor + solve of the grid operator");
  chol->add_option("--unknowns", co->unknowns, "approximate number of unknowns")
      ->capture_default_str();
  chol->add_option("--threads", co->threads, "OpenMP threads (assembly; BLAS may use its own)")
      ->capture_default_str();
  add_benchmark(chol, [co] { return run_cholmod_bench(*co); });
}

} // namespace stratum::driver
