// `stratum bench dem --particles N --threads T --steps S [--model linear]` (issue 2 "Benchmark"):
// builds a dense relaxed packing (radii uniform in [0.2, 0.332] mm, rho = 2800 kg/m^3, E* = 30 GPa,
// kappa* = 2.5, mu = 0.5, alpha = 0.7) by radius expansion in a box, times S steps and prints one
// JSON object on its last line. Compare with the LAMMPS reference measured back to back:
//     stratum bench dem --particles 10000 --threads 1 --steps 2000
//     bash ../shared/bench/run_lammps_reference.sh 2000
#include "bench_command.hpp"
#include "bench_dem_flat_joint.hpp"

#include "stratum/dem/box_packing.hpp"
#include "stratum/dem/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace stratum::driver {

namespace {
struct BenchDemOptions {
  std::size_t particles = 10000;
  int threads = 1;
  std::size_t steps = 2000;
  std::size_t warmup = 200;
  std::string model = "linear";
  std::uint64_t seed = 1;
  bool energy = true;
  int repeats = 1;
  double pressure = 7e6;
  double skin = 0.0;
};

// Peak resident set size of this process (VmHWM) [bytes]; 0 if /proc is unavailable.
std::size_t peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0)
      return std::stoull(line.substr(6)) * 1024;
  return 0;
}
std::size_t current_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0)
      return std::stoull(line.substr(6)) * 1024;
  return 0;
}

// CPU time of the whole process (all threads) [s]: on a shared, loaded machine wall_s / cpu_s
// shows how much of the wall time was spent waiting for a core.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

int run_bench_dem(const BenchDemOptions& o) {
  using namespace stratum::dem;
  if (o.model == "flat_joint")
    return run_bench_dem_flat_joint(o.particles, o.threads, o.steps, o.warmup, o.seed, o.energy);
  if (o.model != "linear")
    throw std::invalid_argument("bench dem --model = " + o.model +
                                ": known models: linear, flat_joint");
  if (o.threads < 1)
    throw std::invalid_argument("bench dem --threads must be >= 1");
  const std::size_t rss_before = current_rss_bytes();
  SimulationSettings settings;
  settings.local_damping = 0.7;
  settings.safety_factor = 0.8;
  // The packing is built on one thread (it is the same for any thread count, and a shared
  // machine makes multi-threaded set-up slow); the timed steps use --threads.
  settings.n_threads = 1;
  settings.track_energy = o.energy;
  settings.skin = o.skin;
  auto sim = std::make_unique<LinearSimulation>(settings);
  sim->linear_model().effective_modulus = 30e9;
  sim->linear_model().stiffness_ratio = 2.5;
  sim->linear_model().friction = 0.5;
  BoxPackingOptions po;
  po.n_particles = o.particles;
  po.seed = o.seed;
  po.pressure = o.pressure;
  const auto t_pack = std::chrono::steady_clock::now();
  const BoxPacking pack = make_box_packing(*sim, po);
  const double pack_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_pack).count();
  std::cout << "packing: " << o.particles << " disks in a " << pack.side * 1e3 << " mm box, "
            << pack.n_touching << " contacts, mean pressure " << pack.mean_pressure / 1e6
            << " MPa (" << pack.contraction_steps << " stress-installation steps), solid fraction "
            << pack.area_fraction << ", unbalanced force ratio " << pack.unbalanced_force_ratio
            << " (" << pack_s << " s)\n";
  sim->settings().n_threads = o.threads;
  sim->run(o.warmup);
  const std::size_t c0 = sim->linear().n_touching(sim->particles());
  const std::size_t rebuilds0 = sim->n_rebuilds();
  // The machine may be shared: with --repeats R the S steps are timed R times in a row and the
  // fastest is reported (all are printed).
  double wall_s = 0.0, cpu_s = 0.0, wall_sum = 0.0;
  for (int rep = 0; rep < std::max(1, o.repeats); ++rep) {
    const double cpu0 = process_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    sim->run(o.steps);
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double c = process_cpu_s() - cpu0;
    std::cout << "  repeat " << rep << ": wall " << w << " s, cpu " << c << " s\n";
    wall_sum += w;
    if (rep == 0 || w < wall_s)
      wall_s = w, cpu_s = c;
  }
  const std::size_t c1 = sim->linear().n_touching(sim->particles());
  const double contacts = 0.5 * double(c0 + c1);
  const std::size_t rss = peak_rss_bytes();
  const double per_item = double(rss) / (double(o.particles) + contacts);
  const double per_item_net = double(rss - rss_before) / (double(o.particles) + contacts);
  std::cout << "timed " << o.steps << " steps on " << o.threads << " thread(s): " << wall_s
            << " s, " << sim->n_rebuilds() - rebuilds0 << " neighbour rebuilds, " << sim->n_pairs()
            << " Verlet pairs, dt = " << sim->timestep() << " s\n";
  std::ostringstream js;
  js.precision(6);
  js << "{\"benchmark\": \"dem\", \"model\": \"" << o.model << "\", \"particles\": " << o.particles
     << ", \"contacts\": " << std::llround(contacts) << ", \"verlet_pairs\": " << sim->n_pairs()
     << ", \"steps\": " << o.steps << ", \"repeats\": " << std::max(1, o.repeats)
     << ", \"mean_wall_s\": " << wall_sum / std::max(1, o.repeats) << ", \"threads\": " << o.threads
     << ", \"wall_s\": " << wall_s
     << ", \"contact_steps_per_s\": " << contacts * double(o.steps) / wall_s
     << ", \"cpu_s\": " << cpu_s << ", \"peak_rss_bytes\": " << rss
     << ", \"bytes_per_particle_plus_contact\": " << per_item
     << ", \"bytes_per_particle_plus_contact_above_startup\": " << per_item_net
     << ", \"energy_tracking\": " << (o.energy ? "true" : "false") << "}";
  std::cout << js.str() << std::endl;
  return 0;
}
} // namespace

void register_bench_dem_command(CLI::App& app) {
  auto opts = std::make_shared<BenchDemOptions>();
  CLI::App* sub = bench_command(app)->add_subcommand(
      "dem", "time S DEM steps of a dense relaxed packing of N disks (issue 2 benchmark)");
  sub->add_option("--particles", opts->particles, "number of disks")->capture_default_str();
  sub->add_option("--threads", opts->threads, "OpenMP threads")->capture_default_str();
  sub->add_option("--steps", opts->steps, "timed steps")->capture_default_str();
  sub->add_option("--warmup", opts->warmup, "untimed steps after the packing")
      ->capture_default_str();
  sub->add_option("--model", opts->model, "contact model of the grain contacts: linear, flat_joint")
      ->capture_default_str();
  sub->add_option("--seed", opts->seed, "packing seed")->capture_default_str();
  sub->add_option("--skin", opts->skin, "Verlet skin [m] (0 = 0.15 mean radius)")
      ->capture_default_str();
  sub->add_option("--pressure", opts->pressure, "mean stress installed in the packing [Pa]")
      ->capture_default_str();
  sub->add_option("--repeats", opts->repeats,
                  "time the S steps this many times, report the fastest")
      ->capture_default_str();
  sub->add_flag("!--no-energy", opts->energy, "skip the per-step energy bookkeeping");
  add_benchmark(sub, [opts] { return run_bench_dem(*opts); });
}

} // namespace stratum::driver
