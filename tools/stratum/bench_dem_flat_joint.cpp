// `stratum bench dem --model flat_joint` (issue 3 "Performance"): the same 10k-disk packing as the
// linear benchmark (box_packing.hpp), with every touching contact installed as a bonded flat joint
// (N_r = 2, [P] Table 2 parameters, strengths high enough that nothing breaks), timed over S steps.
// Contact-steps/s counts the FJ contacts (each carries shear, bending and the breakage checks).
//     stratum bench dem --model flat_joint --particles 10000 --threads 1 --steps 2000
#include "bench_dem_flat_joint.hpp"

#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/box_packing.hpp"

#include <chrono>
#include <iostream>
#include <memory>
#include <sstream>

namespace stratum::driver {

int run_bench_dem_flat_joint(std::size_t particles, int threads, std::size_t steps,
                             std::size_t warmup, std::uint64_t seed, bool energy) {
  using namespace stratum::dem;
  SimulationSettings settings;
  settings.local_damping = 0.7;
  settings.safety_factor = 0.8;
  settings.n_threads = threads;
  settings.track_energy = energy;
  auto packing_sim = std::make_unique<LinearSimulation>(settings);
  BoxPackingOptions po;
  po.n_particles = particles;
  po.seed = seed;
  const BoxPacking pack = make_box_packing(*packing_sim, po);
  // The bonded specimen: same particles (stable-id order), no walls, FJ on every touching pair.
  RockSimulation sim(settings);
  const ParticleStore& pp = packing_sim->particles();
  for (std::uint32_t id = 0; id < pp.size(); ++id) {
    const std::uint32_t i = pp.index_of(id);
    sim.particles().add(pp.x[i], pp.y[i], pp.radius[i], pp.density[i]);
  }
  packing_sim.reset();
  FlatJointParameters fp; // N_r = 2, E* = 30 GPa, κ* = 2.5 ([P] Table 2)
  sim.batch<FlatJointBatch>().model = FlatJointModel(fp);
  FlatJointInstallation inst;
  inst.gap_ratio = 0.0;     // touching pairs only: "every contact a bonded FJ"
  inst.slit_fraction = 0.0; // all B
  inst.tensile_strength_mean = inst.cohesion_mean = 1e12; // elastic run: nothing breaks
  inst.tensile_strength_sd = inst.cohesion_sd = 0.0;
  const InstallationCounts c = install_flat_joints(sim, inst);
  std::cout << "flat-joint packing: " << particles << " disks, " << c.n_bonded
            << " bonded flat joints (N_r = " << fp.n_elements << "), packing pressure "
            << pack.mean_pressure / 1e6 << " MPa\n";
  sim.run(warmup);
  const std::size_t n_fj = sim.batch<FlatJointBatch>().pairs.size();
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(steps);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "timed " << steps << " steps on " << threads << " thread(s): " << wall_s << " s, "
            << sim.n_pairs()
            << " pairs in all batches (linear Verlet pairs included), dt = " << sim.timestep()
            << " s\n";
  std::ostringstream js;
  js.precision(6);
  js << "{\"benchmark\": \"dem\", \"model\": \"flat_joint\", \"particles\": " << particles
     << ", \"contacts\": " << n_fj << ", \"n_elements\": " << fp.n_elements
     << ", \"steps\": " << steps << ", \"threads\": " << threads << ", \"wall_s\": " << wall_s
     << ", \"contact_steps_per_s\": " << double(n_fj) * double(steps) / wall_s
     << ", \"energy_tracking\": " << (energy ? "true" : "false") << "}";
  std::cout << js.str() << std::endl;
  return 0;
}

} // namespace stratum::driver
