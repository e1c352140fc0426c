// ctest-labels: stability
// Issue 9 hard case 7 (spec continuum_coupling.md §5.4, §7 item 7): instant excavation vs gradual
// relaxation of the core. Both must be stable; the crack count must converge as the relaxation
// time grows (the spurious inertial damage of a sudden excavation is what Itasca's `zone relax`
// exists to avoid).
//
// A small coupled tunnel built from the tunnel scenario's public pieces (scenario_tunnel.cpp
// stages 1–4, which keep them in an anonymous namespace): genesis of ≈ 240 particles (R_min = 8 cm,
// R_max/R_min = 1.66, a 3.2 m square region), bonded flat joints of a weak matrix (σ_c = c =
// 12 ± 2.4 MPa: ~2 cracks during the stress installation, ~20 at the excavation), the interface
// segments as a servo box to an isotropic 20 MPa, a Table-6-like isotropic grid ring, coupled
// equilibrium; then a 1.2 m tunnel: the core's contacts are removed, the core particles made inert,
// and the forces the core exerted on the remaining particles applied and reduced linearly to zero
// over T steps (T = 0: instant deletion). Every run starts from the same state (same seeds,
// deterministic core) and cycles the same total number of steps after the start of the excavation.
#include "coupled_util.hpp"
#include "stability_util.hpp"

#include "stratum/coupling/box_servo.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

using namespace stratum;
using namespace stability_test;

namespace {

constexpr double kRegion = 3.2, kRmin = 0.08, kRatio = 1.66, kTunnel = 1.2, kSigma = 20e6;

const dem::Packing& region_packing() {
  // Genesis in a rectangular vessel (the tunnel scenario's dem.packing = "genesis"; spec §6.1).
  // Its default box packing cannot install σ0 = 0.1 MPa on this few particles (measured: ~1 kPa,
  // almost no touching pair, so no bonded flat joint); see the issue-9 report.
  static const dem::Packing pk = [] {
    dem::GenesisParameters gp = small_disc_parameters(kRegion, kRmin, kRatio, 3);
    gp.shape = dem::VesselShape::rectangle;
    gp.width = gp.height = kRegion;
    gp.density = 2600.0;
    return dem::pack_specimen(gp);
  }();
  return pk;
}

struct Excavation {
  std::size_t n_particles = 0, n_core = 0;
  std::size_t install_cracks = 0, cracks = 0; ///< before and after the start of the excavation
  double max_speed = 0.0;                     ///< max particle speed after the excavation [m/s]
  double final_ratio = 0.0;
  double dt = 0.0;
};

Excavation excavate(std::int64_t relaxation_steps, std::int64_t total_steps) {
  dem::RockSpecimenParameters rp;
  rp.installation.tensile_strength_mean = rp.installation.cohesion_mean = 12e6;
  rp.installation.tensile_strength_sd = rp.installation.cohesion_sd = 2.4e6;
  dem::GenesisReport rep;
  auto sim_ptr = dem::build_rock_specimen(region_packing(), rp, rep);
  dem::RockSimulation& sim = *sim_ptr;
  dem::CrackLog log;
  sim.batch<dem::FlatJointBatch>().crack_log = &log;
  sim.batch<dem::SmoothJointBatch>().crack_log = &log;
  Excavation out;
  auto& p = sim.particles();
  out.n_particles = p.size();

  // Stage 2: the interface segments as a servo box on the particles' envelope (scenario_tunnel).
  double ex0 = 1e300, ex1 = -1e300, ey0 = 1e300, ey1 = -1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    ex0 = std::min(ex0, p.x[i] - p.radius[i]), ex1 = std::max(ex1, p.x[i] + p.radius[i]);
    ey0 = std::min(ey0, p.y[i] - p.radius[i]), ey1 = std::max(ey1, p.y[i] + p.radius[i]);
  }
  continuum::RingGridSpec rs;
  rs.hole_shape = continuum::HoleShape::rectangle;
  rs.center_x = 0.5 * (ex0 + ex1), rs.center_y = 0.5 * (ey0 + ey1);
  rs.hole_half_width = 0.5 * (ex1 - ex0), rs.hole_half_height = 0.5 * (ey1 - ey0);
  rs.x_min = rs.y_min = -3.0 * kRegion, rs.x_max = rs.y_max = 3.0 * kRegion;
  rs.n_around = 4 * 4; // segments ≈ 0.8 m ≈ 3.7 mean diameters (scenario default 3.5)
  rs.n_radial = 8, rs.grading = 8.0;
  std::vector<coupling::Vec2> nodes;
  {
    const continuum::Grid g0 = continuum::make_ring_grid(rs);
    for (int n : g0.inner_nodes)
      nodes.push_back({g0.x[static_cast<std::size_t>(n)], g0.y[static_cast<std::size_t>(n)]});
  }
  dem::LinearModel servo_contact = rp.particle_contact;
  servo_contact.friction = 0.0; // frictionless servo walls (scenario_tunnel.cpp)
  const auto walls = coupling::DemWallView::add_interface_walls(sim, nodes, servo_contact);
  coupling::BoxServoSettings ss;
  ss.max_velocity = 0.2;
  coupling::BoxServo servo(sim, walls, nodes, ex0, ey0, ex1, ey1, ss);
  const std::int64_t ramp = 3000;
  for (std::int64_t s = 0; s < 30000; ++s) {
    const double f = std::min(1.0, double(s + 1) / double(ramp));
    servo.settings().sigma_x = servo.settings().sigma_y = f * kSigma;
    servo.update();
    sim.step();
    if (f == 1.0 && s % 100 == 0 && servo.max_stress_error() < 0.01 &&
        sim.unbalanced_force_ratio() < 1e-3)
      break;
  }
  REQUIRE(servo.max_stress_error() < 0.01); // spec §5.2: installation within 1 %

  // Stage 3: the grid on the post-installation box, coupled equilibrium.
  const auto box = servo.box();
  rs.center_x = 0.5 * (box[0] + box[1]), rs.center_y = 0.5 * (box[2] + box[3]);
  rs.hole_half_width = 0.5 * (box[1] - box[0]), rs.hole_half_height = 0.5 * (box[3] - box[2]);
  const auto mat = continuum::TransverselyIsotropicConstants::isotropic(28.6e9, 0.31, 2600.0);
  continuum::ContinuumModel grid(continuum::make_ring_grid(rs), {mat});
  grid.set_mass_mode(continuum::MassMode::dynamic);
  grid.set_in_situ_stress(-kSigma, -kSigma, -mat.poisson_in_plane * 2.0 * kSigma);
  for (int n : grid.grid().outer_nodes)
    grid.fix(n, true, true);
  for (std::size_t w : walls)
    sim.walls()[w].contact.friction = rp.particle_contact.friction;
  for (std::size_t i = 0; i < p.size(); ++i)
    p.vx[i] = p.vy[i] = p.omega[i] = 0.0;
  coupling::CoupledSystem system(sim, grid, walls);
  system.solve(1e-4, 20000, 500);
  out.install_cracks = log.n_events();

  // Stage 4: excavation (scenario_tunnel.cpp step 4).
  const double a = 0.5 * kTunnel;
  std::vector<char> core(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    core[i] = std::hypot(p.x[i] - rs.center_x, p.y[i] - rs.center_y) < a ? 1 : 0;
  std::vector<double> f0x(p.size(), 0.0), f0y(p.size(), 0.0), m0(p.size(), 0.0);
  std::size_t b = 0;
  auto gather = [&](const auto& batch) {
    for (std::size_t c = 0; c < batch.pairs.size(); ++c) {
      const std::uint32_t i1 = batch.pairs.i1[c], i2 = batch.pairs.i2[c];
      if (core[i1] == core[i2])
        continue;
      const dem::ContactForce f = sim.contact_force(b, c);
      if (core[i1])
        f0x[i2] += f.fx, f0y[i2] += f.fy, m0[i2] += f.m2;
      else
        f0x[i1] -= f.fx, f0y[i1] -= f.fy, m0[i1] += f.m1;
    }
    ++b;
  };
  gather(sim.linear());
  gather(sim.batch<dem::FlatJointBatch>());
  gather(sim.batch<dem::SmoothJointBatch>());
  auto erase_core = [&](auto& batch) {
    for (std::size_t k = 0; k < batch.pairs.size(); ++k)
      if (core[batch.pairs.i1[k]] || core[batch.pairs.i2[k]]) {
        batch.pairs.erase_flag[k] = 1;
        batch.pairs.any_erase = true;
      }
  };
  erase_core(sim.linear());
  erase_core(sim.batch<dem::FlatJointBatch>());
  erase_core(sim.batch<dem::SmoothJointBatch>());
  for (std::size_t i = 0; i < p.size(); ++i)
    if (core[i]) {
      p.set_radius(i, 1e-6 * kRmin); // inert: touches nothing, held at rest
      p.fixed[i] = 1;
      p.vx[i] = p.vy[i] = p.omega[i] = 0.0;
      ++out.n_core;
    }
  sim.request_rebuild();
  for (std::int64_t s = 0; s < total_steps; ++s) {
    const double f =
        relaxation_steps > 0 ? std::max(0.0, 1.0 - double(s) / double(relaxation_steps)) : 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (f0x[i] != 0.0 || f0y[i] != 0.0 || m0[i] != 0.0) {
        p.fx_applied[i] = f * f0x[i], p.fy_applied[i] = f * f0y[i];
        p.moment_applied[i] = f * m0[i];
      }
    system.cycle(1);
    for (std::size_t i = 0; i < p.size(); ++i)
      out.max_speed = std::max(out.max_speed, std::hypot(p.vx[i], p.vy[i]));
  }
  out.cracks = log.n_events() - out.install_cracks;
  out.final_ratio = system.combined_ratio();
  out.dt = system.timestep();
  CHECK(all_finite(p));
  return out;
}

} // namespace

TEST_CASE("excavation: instant vs gradual relaxation, crack count converges with the time") {
  const std::int64_t times[] = {0, 300, 1200, 4800};
  const std::int64_t settle = 3000; // cycles after the relaxation of the slowest run
  std::vector<double> cracks, speeds;
  for (std::int64_t T : times) {
    const Excavation e = excavate(T, 4800 + settle);
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "relaxation over %5lld steps (%s): %zu particles, %zu in the core, cracks before "
                  "%zu, after %zu; max speed %.3g m/s, final ratio %.2e, dt %.3g s",
                  static_cast<long long>(T), T == 0 ? "instant deletion" : "gradual", e.n_particles,
                  e.n_core, e.install_cracks, e.cracks, e.max_speed, e.final_ratio, e.dt);
    MESSAGE(buf);
    cracks.push_back(double(e.cracks));
    speeds.push_back(e.max_speed);
    // Stable: the elastic release of 20 MPa over the tunnel moves the wall at ~σ/(ρ c) ≈ 3 m/s
    // for a sudden excavation (ρ c ≈ 2600 · 3000); 20 m/s would be a numerical, not a physical,
    // speed. Settled: back near equilibrium after the settling cycles (ratio < 1e-2, the loading
    // criterion of spec dem.md §1.6; the equilibrium target 1e-5 needs far more cycles).
    CHECK(e.max_speed < 20.0);
    CHECK(e.final_ratio < 1e-2);
  }
  // Convergence: the last 4x longer relaxation changes the count by at most 10 % (or 2 cracks, the
  // granularity of ~20 cracks). With the local damping of spec §1.3 (α = 0.7) the inertial
  // overshoot of the sudden excavation is small here (measured: 19 cracks instant, 19 after
  // the slowest relaxation); the count is reported, not required to fall.
  const double d_last = std::abs(cracks[3] - cracks[2]);
  MESSAGE("crack count vs relaxation steps 0/300/1200/4800: "
          << cracks[0] << " / " << cracks[1] << " / " << cracks[2] << " / " << cracks[3]);
  CHECK(cracks[3] > 0.0); // the excavation did crack the rock (else nothing is tested)
  // The relaxation does remove the inertial response: unloading over 4800 steps (≈ 150 P-wave
  // transits of the tunnel, 1.2 m at ~3 km/s over dt ≈ 1.3e-5 s) instead of one step must at
  // least halve the peak particle speed of the sudden release (measured: 4.4x lower).
  CHECK(speeds[3] < 0.5 * speeds[0]);
  CHECK(d_last <= std::max(2.0, 0.1 * cracks[3]));
}
