// `stratum bench dem --model flat_joint` (issue 3 "Performance"): the same 10k-disk packing as the
// linear benchmark (box_packing.hpp), with every touching contact installed as a bonded flat joint
// (N_r = 2, [P] Table 2 parameters, strengths high enough that nothing breaks), timed over S steps.
// Contact-steps/s counts the FJ contacts (each carries shear, bending and the breakage checks).
//     stratum bench dem --model flat_joint --particles 10000 --threads 1 --steps 2000
// With --data (and --tile) the disks of the peer's packing are bonded instead (stress-free), the
// packing of the peer's bonded run (../shared/bench/in.bench2d_bonded: a bond on every contact).
#include "bench_dem_flat_joint.hpp"

#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/box_packing.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <iostream>
#include <memory>
#include <sstream>

namespace stratum::driver {

namespace {
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
} // namespace

int run_bench_dem_flat_joint(const BenchFlatJointOptions& o) {
  using namespace stratum::dem;
  SimulationSettings settings;
  settings.local_damping = 0.7;
  settings.safety_factor = 0.8;
  settings.n_threads = o.threads;
  settings.track_energy = o.energy;
  std::unique_ptr<LinearSimulation> packing_sim;
  double pressure = 0.0;
  if (o.packing == nullptr) {
    packing_sim = std::make_unique<LinearSimulation>(settings);
    BoxPackingOptions po;
    po.n_particles = o.particles;
    po.seed = o.seed;
    pressure = make_box_packing(*packing_sim, po).mean_pressure;
  }
  const ParticleStore& pp = o.packing ? *o.packing : packing_sim->particles();
  // The bonded specimen: same particles (stable-id order), no walls, FJ on every touching pair.
  RockSimulation sim(settings);
  for (std::uint32_t id = 0; id < pp.size(); ++id) {
    const std::uint32_t i = pp.index_of(id);
    sim.particles().add(pp.x[i], pp.y[i], pp.radius[i], pp.density[i]);
  }
  packing_sim.reset();
  FlatJointParameters fp; // N_r = 2, E* = 30 GPa, κ* = 2.5 ([P] Table 2)
  fp.stress_free_installation = o.packing ? 1.0 : 0.0;
  sim.batch<FlatJointBatch>().model = FlatJointModel(fp);
  FlatJointInstallation inst;
  inst.gap_ratio = 0.0;     // touching pairs only: "every contact a bonded FJ"
  inst.slit_fraction = 0.0; // all B
  inst.tensile_strength_mean = inst.cohesion_mean = 1e12; // elastic run: nothing breaks
  inst.tensile_strength_sd = inst.cohesion_sd = 0.0;
  const InstallationCounts c = install_flat_joints(sim, inst);
  const std::size_t n_particles = sim.particles().size();
  std::cout << "flat-joint packing (" << o.packing_name << "): " << n_particles << " disks, "
            << c.n_bonded << " bonded flat joints (N_r = " << fp.n_elements << ")";
  if (!o.packing)
    std::cout << ", packing pressure " << pressure / 1e6 << " MPa";
  std::cout << "\n";
  sim.run(o.warmup);
  const std::size_t n_fj = sim.batch<FlatJointBatch>().pairs.size();
  // As the linear benchmark: --repeats R times the S steps R times, the fastest is reported.
  double wall_s = 0.0, cpu_s = 0.0;
  for (int rep = 0; rep < std::max(1, o.repeats); ++rep) {
    const double cpu0 = process_cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    sim.run(o.steps);
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = process_cpu_seconds() - cpu0;
    std::cout << "  repeat " << rep << ": wall " << w << " s, cpu " << cpu << " s\n";
    if (rep == 0 || w < wall_s)
      wall_s = w, cpu_s = cpu;
  }
  std::cout << "timed " << o.steps << " steps on " << o.threads << " thread(s): " << wall_s
            << " s, " << sim.n_pairs()
            << " pairs in all batches (linear Verlet pairs included), dt = " << sim.timestep()
            << " s\n";
  std::ostringstream js;
  js.precision(6);
  js << "{\"benchmark\": \"dem\", \"model\": \"flat_joint\", \"packing\": \"" << o.packing_name
     << "\", \"particles\": " << n_particles << ", \"contacts\": " << n_fj
     << ", \"n_elements\": " << fp.n_elements << ", \"steps\": " << o.steps
     << ", \"repeats\": " << std::max(1, o.repeats) << ", \"threads\": " << o.threads
     << ", \"wall_s\": " << wall_s
     << ", \"contact_steps_per_s\": " << double(n_fj) * double(o.steps) / wall_s
     << ", \"cpu_s\": " << cpu_s << ", \"energy_tracking\": " << (o.energy ? "true" : "false")
     << "}";
  std::cout << js.str() << std::endl;
  return 0;
}

} // namespace stratum::driver
