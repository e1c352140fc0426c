// kind = "tunnel" (issue 6; spec continuum_coupling.md §4, §5; paper [P] §6).
//
//   stratum run cases/tunnel/theta45_lambda1.toml --out out/tunnel_theta45_lambda1
//
// Bonded particles (flat-joint matrix, smooth-joint layers at spacing L and angle θ from
// horizontal, or homogeneous) in a square DEM region (dem.region_shape = "square", default) or a
// disc ("ring", tunnel_region.hpp: the tunnel core is excavated from it, so the rock left is an
// annulus) at the centre of a TI elastic grid (Table 6, layers at the same θ), coupled through
// wall segments on the grid's inner boundary (coupling/coupled_system.hpp). Stages (spec §5.1):
//  1. genesis of the DEM region in a rectangular vessel, or for the ring in a circular one, by
//     the vessel genesis with floater elimination (pack_specimen, dem.packing = "genesis",
//     default), or for the square by the box packing ("box", the default before issue 6's
//     installation study);
//  2. in-situ stress by the interface segments acting as a servo-controlled box (BoxServo, targets
//     ramped together, spec §5.2), or for the ring as an affinely stretched circle (RingServo);
//     bonds installed in a calmed assembly: for layered rock (stress.bonding = "matrix_first",
//     its default) the flat joints at the mean in-situ stress, the layer contacts then unbonded
//     smooth joints while the deviator is loaded, the smooth joints bonded at the in-situ stress;
//     for homogeneous rock ("in_situ", its default) every bond once the stress is reached; or
//     every bond on the packing before loading ("seating"). At the bonding the flat joints take
//     over their contact's force and the smooth joints their contact's load (see `bond_in_situ`);
//     cracks of this stage are counted, by type and near the walls (must be ~0);
//  3. the grid built on the post-installation box or ellipse (spec §5.3, §4.5 item 5), with the
//     in-situ stress, outer boundary fixed; particles calmed once; coupled equilibrium;
//  4. excavation of a circular tunnel: the core particles' contacts are removed and the core
//     particles become inert (radius 1 um, velocity held at zero: the DEM store has no deletion);
//     by default the forces the core exerted on the remaining particles are applied to them and
//     reduced linearly to zero (gradual relaxation, spec §5.4), or removed at once (deletion);
//  5. cycling to the final equilibrium: combined ratio < target and no new crack over a window.
// Outputs: summary.json, damage_by_sector.csv (polar histogram), and .pvd series (vtk/*_NNNNNN)
// of particles, contacts, cracks, walls (servo stage), the grid .vtu and the coupling interface
// .vtp (grid_vtk.hpp): after installation, at the coupled equilibrium, every output.interval
// cycles of the excavation and at the end.
// Checkpoints (tunnel_checkpoint.hpp): at the start of any cycle of stages 2-5, every
// output.checkpoint_interval and on SIGINT/SIGTERM; `--restart DIR/checkpoint.h5` continues
// bitwise from the stage the checkpoint was taken in.
//
// Resolution (spec §5.7): the paper has 60,285 particles in a 40 m x 40 m region with a minimum
// diameter of 5.8 cm, and gives no tunnel diameter. The default keeps the paper's minimum
// diameter, 5.8 cm (R_max/R_min 1.66, uniform: mean diameter 7.7 cm, ≈ 7.8 particles per 0.6 m
// layer, inside spec §5.7's 6-10), in a 12 m x 12 m region around a 5 m tunnel: 25,361 particles
// (vessel genesis; 0.42 of the paper's count, in 1/11 of its area), 3.5 m of rock between the wall
// and the interface. The 5 m tunnel (it was 3 m in a 10 m region) puts 2.8 times the grains into
// the zone where Kirsch's hoop stress exceeds the rock's UCS (0.35 a deep at λ = 0.5 and 2): with
// 3 m, homogeneous rock broke 4-22 times and showed no σ_min axis (docs/tunnel_validation.md §7,
// §9). Genesis → final equilibrium ≈ 6 min of CPU at θ = 45°, λ = 1 (issue 6 target < 10 min on 2
// cores; §9). The resolution study of docs/tunnel_validation.md (16, 8 and 5.8 cm) found that the
// former 16 cm default (3 particles per layer) cannot resolve a layer. Set dem.region_size = "40 m"
// for the paper's region at its minimum size (≈ 2.8e5 particles at this uniform grading; the
// paper's count implies a graded region, spec §5.7).
#include "atomic_file.hpp"
#include "crack_table.hpp"
#include "dem_vtk.hpp"
#include "grid_vtk.hpp"
#include "json_writer.hpp"
#include "progress.hpp"
#include "rock_library.hpp"
#include "scenario.hpp"
#include "tunnel_checkpoint.hpp"
#include "tunnel_damage_axis.hpp"
#include "tunnel_region.hpp"
#include "vtk_output.hpp"

#include "stratum/continuum/closed_form.hpp"
#include "stratum/continuum/continuum_model.hpp"
#include "stratum/continuum/grid.hpp"
#include "stratum/coupling/box_servo.hpp"
#include "stratum/coupling/coupled_system.hpp"
#include "stratum/coupling/dem_wall_view.hpp"
#include "stratum/coupling/interface_stress.hpp"
#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/box_packing.hpp"
#include "stratum/dem/crack_log.hpp"
#include "stratum/dem/genesis.hpp"
#include "stratum/dem/parameter_check.hpp"
#include "stratum/dem/thread_governor.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <numbers>
#include <omp.h>
#include <sstream>
#include <utility>

namespace stratum::driver {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

struct TunnelInputs {
  RockDefinition rock;
  dem::GenesisParameters genesis;
  GenesisKeys genesis_keys;        ///< where the case sets the genesis targets (error messages)
  std::string packing = "genesis"; ///< "genesis" (pack_specimen) or "box" (make_box_packing)
  bool ring = false;               ///< dem.region_shape = "ring" (tunnel_region.hpp)
  bool layered = true;
  bool scale_joint_stiffness = false;
  double layer_angle = 45.0 / kDeg; ///< θ from horizontal [rad]
  double layer_spacing = 0.6;       ///< L [m]
  double sigma_x = 20e6, sigma_y = 20e6;
  std::int64_t install_ramp_steps = 4000, install_max_steps = 40000;
  /// bonds installed at "seating" stress, at the "in_situ" one, or "matrix_first": the flat
  /// joints at the mean in-situ stress, the smooth joints at the in-situ stress
  std::string bonding = "matrix_first"; ///< layered rock's default ("in_situ" homogeneous)
  /// stress.bond_forces (bonds installed at the in-situ stress): "transfer" (FJs take over their
  /// contact's force, SJs start stress-free and the force their contacts carried is applied to
  /// the particles and reduced to zero over bond_transfer_steps), "inherit" (SJs too take over
  /// the force), "zero" (FJ shear and SJs stress-free at once, the behaviour before)
  std::string bond_forces = "transfer";
  std::int64_t bond_transfer_steps = 5000; ///< stress.bond_transfer_steps ("transfer")
  bool bond_calm = true; ///< stress.bond_calm: velocities zeroed when the bonds go in
  /// stress.layer_contacts (bonds at the in-situ stress, layered rock): the law of the contacts
  /// across the layers until the smooth joints are bonded: "linear" (as the matrix; default with
  /// "in_situ") or "smooth_joint" (unbonded smooth joints, dem::install_unbonded_smooth_joints,
  /// from the start of the loading with "in_situ", from the flat joints' bonding with
  /// "matrix_first", its default; the bonded SJs take over their closure and shear)
  std::string layer_contacts = "smooth_joint";
  double install_tolerance = 0.01;
  double max_wall_velocity = 0.2;
  double grid_size = 80.0;
  double segment_length = 0.0; ///< interface segment length [m] (≈ 3.5 mean diameters)
  std::int64_t grid_radial_zones = 16;
  double grid_grading = 8.0;
  double tunnel_diameter = 5.0;
  std::string excavation = "relaxation";
  std::int64_t relaxation_steps = 5000;
  double target_ratio = 1e-5;
  double stationary_ratio_cap = 1e-3;
  std::int64_t crack_window = 5000, equilibrium_max_steps = 60000, final_max_steps = 120000;
  bool vtk = true;
  std::int64_t output_interval = 5000; ///< excavation cycles between VTK snapshots (0: stages only)
  int dem_threads = 1; ///< run.dem_threads resolved (0 in the case: the rank's threads)
  /// DEM timestep safety factor S of the installation and the coupled cycles (run.timestep_safety;
  /// dem.md §1.4: 0.8 PFC's value, 1.13 YADE's √2·0.8); the genesis and the grid keep theirs.
  double timestep_safety = 0.8;
  double checkpoint_interval = 1800.0; ///< output.checkpoint_interval [s] (checkpoint_state.hpp)
};

TunnelInputs read_inputs(Case& c) {
  TunnelInputs in;
  in.rock = read_rock(c);
  auto& g = in.genesis;
  g.shape = dem::VesselShape::rectangle;
  const double region = c.quantity("dem.region_size", Dim::length, 12.0, Range::positive());
  g.width = g.height = region;
  in.ring = c.string("dem.region_shape", "square", {"square", "ring"}) == "ring";
  if (in.ring) { // a disc of diameter dem.region_size, packed in a circular vessel
    g.shape = dem::VesselShape::circle;
    g.diameter = region;
  }
  g.center_x = g.center_y = 0.0;
  g.min_radius = c.quantity("dem.min_radius", Dim::length, 0.029, Range::positive());
  g.radius_ratio =
      c.quantity("dem.radius_ratio", Dim::dimensionless, 1.66, Range::closed(1.0, 10.0));
  g.porosity = c.quantity("dem.porosity", Dim::dimensionless, 0.16, Range::closed(0.1, 0.5));
  g.porosity_tolerance =
      c.quantity("dem.porosity_tolerance", Dim::dimensionless, 0.02, Range::positive());
  g.locked_in_stress = c.quantity("dem.locked_in_stress", Dim::stress, 0.1e6, Range::positive());
  in.genesis_keys = GenesisKeys::of(c, "dem");
  g.seed = static_cast<std::uint64_t>(c.integer("dem.seed", 1, 1, 1'000'000'000));
  g.density = in.rock.density;
  in.packing = c.string("dem.packing", "genesis", {"box", "genesis"});
  if (in.ring && in.packing == "box")
    c.fail("dem.packing", "the box packing is square; the ring region is packed in a circular "
                          "vessel (\"genesis\", its default)");
  g.effective_modulus = in.rock.particle_contact.effective_modulus;
  in.layered = c.boolean("layers.enabled", true);
  in.layer_angle = c.quantity("layers.angle", Dim::angle, 45.0 / kDeg,
                              Range::closed(-90.0 / kDeg, 180.0 / kDeg));
  in.layer_spacing = c.quantity("layers.spacing", Dim::length, 0.6, Range::positive());
  in.scale_joint_stiffness = c.boolean("layers.scale_joint_stiffness", false);
  in.sigma_x = c.quantity("stress.sigma_x", Dim::stress, 20e6, Range::positive());
  in.sigma_y = c.quantity("stress.sigma_y", Dim::stress, 20e6, Range::positive());
  in.install_ramp_steps = c.integer("stress.ramp_steps", 4000, 1, 100'000'000);
  // Layered rock bonds its matrix first (docs/tunnel_validation.md §17: 0 and 13-14 installation
  // cracks at λ = 1 and λ != 1 against 11-18 and 181-184 with "in_situ"); homogeneous rock has no
  // joint to protect and breaks nothing with "in_situ" (§9), which it keeps.
  in.bonding = c.string("stress.bonding", in.layered ? "matrix_first" : "in_situ",
                        {"in_situ", "seating", "matrix_first"});
  in.bond_forces = c.string("stress.bond_forces", "transfer", {"transfer", "inherit", "zero"});
  in.bond_transfer_steps = c.integer("stress.bond_transfer_steps", 5000, 1, 100'000'000);
  in.bond_calm = c.boolean("stress.bond_calm", true);
  in.layer_contacts =
      c.string("stress.layer_contacts", in.bonding == "matrix_first" ? "smooth_joint" : "linear",
               {"linear", "smooth_joint"});
  if (in.bonding == "seating")
    for (const char* k : {"stress.bond_forces", "stress.bond_transfer_steps", "stress.bond_calm",
                          "stress.layer_contacts"})
      if (c.has(k))
        c.fail(k, "applies to bonds installed at the in-situ stress (stress.bonding = "
                  "\"matrix_first\" or \"in_situ\"); the seating bonds are installed on the "
                  "packing at rest");
  // Step cap of each servo stage (with "matrix_first": to the mean stress, then the deviator) and
  // of the hold after the bonding.
  in.install_max_steps = c.integer("stress.max_steps", 40000, 1, 100'000'000);
  if (in.bonding != "seating" && in.bond_forces == "transfer" &&
      !(in.bond_transfer_steps < in.install_max_steps))
    c.fail("stress.bond_transfer_steps",
           "the transfer must end within the hold after the bonding (< stress.max_steps = " +
               std::to_string(in.install_max_steps) + ")");
  // Cap of the servo wall speed: a wall hitting the rock at u loads it dynamically by ~rho c u
  // (0.2 m/s: ~2 MPa, a tenth of the in-situ stress).
  in.max_wall_velocity =
      c.quantity("stress.max_wall_velocity", Dim::velocity, 0.2, Range::positive());
  in.install_tolerance =
      c.quantity("stress.tolerance", Dim::dimensionless, 0.01, Range::positive());
  in.grid_size = c.quantity("grid.size", Dim::length, 80.0, Range::positive());
  const double mean_d = g.min_radius * (1.0 + g.radius_ratio);
  in.segment_length =
      c.quantity("grid.segment_length", Dim::length, 3.5 * mean_d, Range::positive());
  in.grid_radial_zones = c.integer("grid.radial_zones", 16, 2, 10000);
  in.grid_grading = c.quantity("grid.grading", Dim::dimensionless, 8.0, Range::closed(1.0, 1e3));
  in.tunnel_diameter = c.quantity("tunnel.diameter", Dim::length, 5.0, Range::positive());
  in.excavation = c.string("tunnel.excavation", "relaxation", {"relaxation", "deletion"});
  in.relaxation_steps = c.integer("tunnel.relaxation_steps", 5000, 1, 100'000'000);
  in.target_ratio = c.quantity("solve.target_ratio", Dim::dimensionless, 1e-5, Range::positive());
  in.stationary_ratio_cap =
      c.quantity("solve.stationary_ratio_cap", Dim::dimensionless, 1e-3, Range::positive());
  in.crack_window = c.integer("solve.crack_window", 5000, 1, 100'000'000);
  in.equilibrium_max_steps = c.integer("solve.equilibrium_max_steps", 60000, 1, 1'000'000'000);
  in.final_max_steps = c.integer("solve.final_max_steps", 120000, 1, 1'000'000'000);
  in.vtk = c.boolean("output.vtk", true);
  in.output_interval = c.integer("output.interval", 5000, 0, 1'000'000'000);
  in.checkpoint_interval = read_checkpoint_interval(c);
  // 0 (default): the rank's threads. With more than one, the genesis and every DEM step (the
  // installation, the coupled cycles) are timed and run on one thread while that is faster
  // (dem::ThreadGovernor; the steps are bitwise the same for any count).
  const auto dem_threads = static_cast<int>(c.integer("run.dem_threads", 0, 0, 256));
  in.dem_threads = dem_threads > 0 ? dem_threads : std::max(1, omp_get_max_threads());
  in.timestep_safety = read_timestep_safety(c, in.timestep_safety);
  g.n_threads = in.dem_threads;
  // A region of a few grains can neither be packed nor hold a damaged zone.
  check_grains_fit(c, "dem.min_radius", region, g,
                   "the DEM region (dem.region_size = " + format_quantity(region, Dim::length) +
                       ")");
  try {
    g.validate();
  } catch (const dem::InvalidParameter& e) {
    c.fail("dem", e.what());
  }
  check_particle_count(c, g, "dem.region_size");
  // Bad input of issue 6: a tunnel larger than the DEM region (for the ring: a ring radius not
  // larger than the tunnel's, with room for the damaged zone), a DEM region outside the grid.
  if (!(in.tunnel_diameter < 0.8 * region))
    c.fail("tunnel.diameter",
           std::string(in.ring ? "the ring's outer diameter (dem.region_size) must exceed the "
                                 "tunnel's with room for the damaged zone"
                               : "the tunnel must fit in the DEM region with room for the "
                                 "damaged zone") +
               " (diameter < 0.8 x dem.region_size = " +
               format_quantity(0.8 * region, Dim::length) + ")");
  if (!(in.grid_size > 1.2 * region))
    c.fail("grid.size", std::string("the grid must surround the DEM region") +
                            (in.ring ? " (the ring's outer circle)" : "") +
                            " (grid.size > 1.2 x dem.region_size = " +
                            format_quantity(1.2 * region, Dim::length) + ")");
  if (!(in.segment_length <= 0.25 * region))
    c.fail("grid.segment_length",
           "at least 4 interface segments per side are needed: the segment length (default 3.5 "
           "mean grain diameters) must be <= 0.25 x dem.region_size = " +
               format_quantity(0.25 * region, Dim::length) + "; it is " +
               format_quantity(in.segment_length, Dim::length));
  // Inadmissible elastic constants are rejected by check_admissible when the grid is built; do it
  // here so `stratum check` reports them.
  continuum::check_admissible(continuum::TransverselyIsotropicConstants::table6(in.layer_angle),
                              "grid.material.");
  return in;
}

// Storage indices of the particles in each batch's contacts whose force acts on the particle.
template <class Sim, class F> void for_each_contact(const Sim& sim, F&& f) {
  std::size_t b = 0;
  auto visit = [&](const auto& batch) {
    for (std::size_t c = 0; c < batch.pairs.size(); ++c)
      f(b, c, batch.pairs.i1[c], batch.pairs.i2[c]);
    ++b;
  };
  visit(sim.linear());
  visit(sim.template batch<dem::FlatJointBatch>());
  visit(sim.template batch<dem::SmoothJointBatch>());
}

// The DEM stress next to the tunnel wall against the elastic (Kirsch) one: measurement circles of
// radius rc tangent to the wall (centres at r = a + rc) every 45 deg, Love's formula over the
// contacts whose contact point lies in the circle (SimulationCore::measure_stress, compression
// positive), resolved on the polar axes of the centre. The reference is Kirsch's isotropic field
// averaged over the same circle (a 16 x 32 polar quadrature; the circle lies outside the hole).
// It says how far the rock at the wall is loaded (the hoop stress at the wall is 3 sigma_1 -
// sigma_3 of the far field, at r = a), whatever the rock is.
struct NearWallStress {
  std::vector<double> angle_deg, hoop, radial, kirsch_hoop, kirsch_radial;
};

template <class Sim>
NearWallStress near_wall_stress(const Sim& sim, double a, double rc, double sigma_x,
                                double sigma_y) {
  NearWallStress out;
  // Kirsch in compression-positive far field: KirschHole is tension positive.
  const continuum::KirschHole k(a, -sigma_x, -sigma_y, 1e10, 0.3);
  for (int s = 0; s < 8; ++s) {
    const double phi = s * std::numbers::pi / 4.0;
    const double c = std::cos(phi), sn = std::sin(phi);
    // (radial, hoop) normal stresses of a Cartesian tensor on the polar axes at phi.
    const auto polar = [&](double sxx, double syy, double sxy) {
      return std::pair{sxx * c * c + syy * sn * sn + 2.0 * sxy * sn * c,
                       sxx * sn * sn + syy * c * c - 2.0 * sxy * sn * c};
    };
    const double cx = (a + rc) * c, cy = (a + rc) * sn;
    const dem::Stress2D m = sim.measure_stress(dem::StressRegion::circle(cx, cy, rc));
    const auto [m_radial, m_hoop] = polar(m.xx, m.yy, 0.5 * (m.xy + m.yx));
    out.angle_deg.push_back(phi * kDeg);
    out.radial.push_back(m_radial);
    out.hoop.push_back(m_hoop);
    double kxx = 0, kyy = 0, kxy = 0, w = 0;
    const int nr = 16, nt = 32;
    for (int i = 0; i < nr; ++i) {
      const double rr = rc * (i + 0.5) / nr;
      for (int j = 0; j < nt; ++j) {
        const double t = 2.0 * std::numbers::pi * (j + 0.5) / nt;
        const continuum::HoleFieldPoint f = k.at(cx + rr * std::cos(t), cy + rr * std::sin(t));
        kxx -= rr * f.sxx, kyy -= rr * f.syy, kxy -= rr * f.sxy, w += rr;
      }
    }
    const auto [k_radial, k_hoop] = polar(kxx / w, kyy / w, kxy / w);
    out.kirsch_radial.push_back(k_radial);
    out.kirsch_hoop.push_back(k_hoop);
  }
  return out;
}

int run(Case& c, const RunOptions& options) {
  const TunnelInputs in = read_inputs(c);
  c.finish();
  // Checkpoints (tunnel_checkpoint.hpp): the run index is checked and written before the output
  // directory is touched, so a refused restart leaves it as it was.
  TunnelCheckpoint ck(
      prepare_run_checkpoint(c, options, "tunnel", in.checkpoint_interval, {"tunnel"})
          .for_specimen("tunnel"),
      options.stop_at_step);
  prepare_output_dir(c, options);
  install_interrupt_handlers();
  const auto t_start = std::chrono::steady_clock::now();
  auto since = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };
  auto say = [&](const std::string& s) {
    if (!options.quiet)
      std::fprintf(stderr, "[%7.1f s] %s\n", since(), s.c_str());
  };
  const double mean_d = in.genesis.min_radius * (1.0 + in.genesis.radius_ratio);
  const double a = 0.5 * in.tunnel_diameter;

  // 1. Genesis and bonds.
  if (ck.resumed())
    say("restart from the checkpoint at DEM step " + std::to_string(ck.resumed_step()) + " (" +
        tunnel_phase_name(ck.phase()) + "): no genesis, the checkpoint's packing");
  else
    say("genesis of the DEM region (" + in.packing + ")");
  dem::Packing pk;
  if (ck.resumed()) {
    pk = ck.packing(in.genesis);
  } else if (in.packing == "genesis") {
    // A circular vessel for the ring (read_inputs); from the cache when an earlier run made it.
    CachedPacking cp = pack_specimen_cached(in.genesis, options.packing_cache, in.genesis_keys);
    pk = std::move(cp.packing);
    if (cp.from_cache)
      say("packing from the cache " + options.packing_cache.file_for(in.genesis).string() +
          " (its genesis took " + format_quantity(cp.original_wall_seconds, Dim::time) + ")");
  } else {
    // Box packing of the DEM core (box_packing.hpp): radius expansion in a square box of
    // frictionless walls, the locked-in stress installed by radius scaling. The count gives the
    // target porosity in a box of the requested size.
    const auto& g = in.genesis;
    const double r0 = g.min_radius, r1 = g.max_radius();
    const double mean_r2 = (r0 * r0 + r0 * r1 + r1 * r1) / 3.0;
    dem::BoxPackingOptions o;
    // A perfect square: box packing starts from a ceil(sqrt(N))^2 grid, and a partly filled top
    // row leaves a loose strip along one side that the servo walls cannot close.
    const double n_target = (1.0 - g.porosity) * g.width * g.height / (std::numbers::pi * mean_r2);
    const auto n_row = static_cast<std::size_t>(std::max(2.0, std::round(std::sqrt(n_target))));
    o.n_particles = n_row * n_row;
    o.radius_min = r0, o.radius_max = r1, o.density = g.density;
    o.pressure = g.locked_in_stress, o.seed = g.seed, o.wall_modulus = g.effective_modulus;
    dem::LinearSimulation ps;
    ps.linear_model().effective_modulus = g.effective_modulus;
    ps.linear_model().stiffness_ratio = in.rock.particle_contact.stiffness_ratio;
    ps.linear_model().friction = in.rock.particle_contact.friction;
    const auto t0 = std::chrono::steady_clock::now();
    const dem::BoxPacking bp = dem::make_box_packing(ps, o);
    pk.parameters = g;
    pk.parameters.width = pk.parameters.height = bp.side;
    const auto& q = ps.particles();
    for (std::uint32_t id = 0; id < q.size(); ++id) {
      const std::uint32_t i = q.index_of(id);
      pk.x.push_back(q.x[i] - 0.5 * bp.side);
      pk.y.push_back(q.y[i] - 0.5 * bp.side);
      pk.radius.push_back(q.radius[i]);
    }
    pk.report.n_particles = q.size();
    pk.report.porosity = 1.0 - bp.area_fraction;
    pk.report.mean_stress = bp.mean_pressure;
    pk.report.n_steps = ps.step_count();
    pk.report.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double region = in.ring ? pk.parameters.diameter : pk.parameters.width;
  dem::RockSpecimenParameters rp;
  rp.particle_contact = in.rock.particle_contact;
  rp.flat_joint = in.rock.flat_joint;
  rp.installation = in.rock.installation;
  rp.smooth_joint = in.rock.smooth_joint;
  // Joint stiffness: the paper's Table 5 value as it stands (default), or scaled by k_n s / L
  // (layers.scale_joint_stiffness = true): the rock's SJ stiffness per unit area was calibrated
  // with joints every s = 5 mm ([P] Table 2), and k_n s / L keeps the compliance 1/(k_n s) the
  // joints add to the rock mass with layers every L. Measured (docs/tunnel_validation.md §5-6):
  // scaled, the λ = 1 damage at θ = 0° and 90° is a few tens of scattered cracks 25-61° off the
  // layer normal; unscaled, it lies normal to the layers (the paper's Fig. 18) for θ = 0, 45 and
  // 90°. Unscaled joints broke in their hundreds (27-30 %) during the installation only while
  // their contacts' forces were dropped at bonding and the box packing's rattlers moved; with the
  // installation below (calm, transfer, vessel genesis) 0.4 % break.
  double joint_stiffness_factor = 1.0;
  if (in.layered && in.scale_joint_stiffness) {
    joint_stiffness_factor = in.rock.joint_spacing / in.layer_spacing;
    rp.smooth_joint.normal_stiffness *= joint_stiffness_factor;
    rp.smooth_joint.shear_stiffness *= joint_stiffness_factor;
  }
  if (in.layered) {
    dem::JointSet js;
    js.angle = 0.5 * std::numbers::pi - in.layer_angle; // β from the y axis (joint_set.hpp)
    js.spacing = in.layer_spacing;
    rp.joint_sets.push_back(js);
  }
  rp.n_threads = in.dem_threads;
  dem::GenesisReport rep = pk.report;
  // Bonding order (spec §5.2 "state the choice"). "seating": bonds on the packing at its seating
  // stress, then loaded to the in-situ stress by the servo (spec §5.2 [INFERRED] order). Measured
  // (issue 6, θ = 45°, λ = 1, scaled joints, box packing): 98-177 smooth-joint breaks whatever
  // the loading rate (a 10x slower servo breaks as many): the load a random packing's force chains
  // put on the weak layer bonds (σ_c = 5 MPa, [P] Table 5) under 20 MPa, not dynamic overshoot.
  // "in_situ" (homogeneous rock's default, PFC practice for excavation models): the unbonded
  // packing (linear contacts) is servoed to the in-situ stress, calmed (stress.bond_calm: the box
  // packing's rattlers moved at up to 0.4 m/s, and a gapped joint bonded to one opened its 0.83 µm
  // in one step) and bonded there. What the bonds start with (stress.bond_forces):
  //  - "zero": FJs the overlap force (reference gap option A, spec dem.md §3.2) but no shear, SJs
  //    stress-free (δ_n = 0): every layer contact's force and all the contact shear vanish at
  //    once, and the stiff unscaled joints break in the ~50 steps that follow (27-30 % of them at
  //    5.8 cm; the behaviour before issue 6's installation study);
  //  - "inherit": FJs and SJs take over their contact's force exactly
  //  (dem::inherit_contact_forces),
  //    so the assembly stays in equilibrium; SJs whose contact force, resolved on the layer plane,
  //    exceeds the joint's strength break at the first step (the oblique, strongly loaded
  //    contacts: shear above c_b = 30 MPa) and shed their load to their neighbours;
  //  - "transfer" (default): FJs inherit; SJs start stress-free while the force their contacts
  //    carried is applied to the particles and reduced linearly to zero over
  //    stress.bond_transfer_steps (as the excavation's core forces, spec §5.4), so the joints pick
  //    up their load quasi-statically in their own frame. The servo holds the stress meanwhile.
  // The joints are breakable throughout, and the breaks of this stage are the installation
  // cracks. Measured (5.8 cm, θ = 0°, unscaled, vessel genesis): 14 (transfer), 53 (inherit)
  // of 3,815 SJs; box packing, transfer: 176 (docs/tunnel_validation.md §6).
  // "matrix_first" (layered rock's default): the unbonded packing is servoed to the mean in-situ
  // stress p = (σx + σy) / 2 in both directions, where the flat joints are bonded (they take over
  // their contacts' forces) and the contacts across the layers become unbonded smooth joints
  // (stress.layer_contacts = "smooth_joint", its default here; "linear" keeps them linear
  // contacts); the servo then ramps the targets to (σx, σy) with the bonded matrix carrying the
  // deviator, and the smooth joints are bonded there (they take over the unbonded joints' closure
  // and shear; linear layer contacts hand over as stress.bond_forces says). Why: with "in_situ",
  // the layer contacts of the unbonded packing carry forces along their branch vectors, which,
  // resolved on the layer plane, exceed the bonded joint's shear strength (c_b = 30 MPa, φ_b = 0)
  // at the oblique contacts of the force chains: 335 of 3,959 loaded joints at θ = 45°, λ = 0.5,
  // and they break (docs/tunnel_validation.md §8.2). Here the layer contacts obey the joint's own
  // residual law while the deviator is loaded (Coulomb sliding along the plane at μ_sj, no
  // tension), so each joint starts bonded in a state its law admits, and the bonded matrix keeps
  // the slabs from creeping along the sliding layers (which made "in_situ" with unbonded layer
  // joints worse, §8.2). Strengths and stiffnesses are the paper's, every bond is breakable from
  // its installation on, and every break of these stages is an installation crack. Measured
  // (θ = 45°, 5.8 cm; §17): 0 installation cracks at λ = 1 (18 with "in_situ"), 14 and 13 at λ =
  // 0.5 and 2 (184, 181); with linear layer contacts 146 at λ = 0.5.
  const bool bond_in_situ = in.bonding != "seating";
  const bool matrix_first = in.bonding == "matrix_first";
  std::unique_ptr<dem::RockSimulation> sim_ptr;
  if (bond_in_situ) {
    dem::SimulationSettings st;
    st.n_threads = rp.n_threads;
    st.track_energy = false;
    sim_ptr = std::make_unique<dem::RockSimulation>(st);
    sim_ptr->linear_model() = rp.particle_contact;
    sim_ptr->batch<dem::FlatJointBatch>().model = dem::FlatJointModel(rp.flat_joint);
    sim_ptr->batch<dem::SmoothJointBatch>().model = dem::SmoothJointModel(rp.smooth_joint);
    for (std::size_t i = 0; i < pk.x.size(); ++i)
      sim_ptr->particles().add(pk.x[i], pk.y[i], pk.radius[i], pk.parameters.density);
  } else {
    sim_ptr = dem::build_rock_specimen(pk, rp, rep);
  }
  dem::RockSimulation& sim = *sim_ptr;
  sim.settings().safety_factor = in.timestep_safety;
  // Every DEM step of the run, governed (run.dem_threads above).
  dem::ThreadGovernor dem_governor(in.dem_threads);
  auto dem_step = [&sim, &dem_governor] {
    dem_governor.timed_step(sim.settings().n_threads, [&sim] { sim.step(); });
  };
  const std::uint64_t genesis_steps = rep.n_steps;
  say("genesis done: " + std::to_string(sim.particles().size()) + " particles" +
      (bond_in_situ ? std::string(" (bonds at the in-situ stress)")
                    : ", " + std::to_string(rep.n_flat_joints) + " FJ, " +
                          std::to_string(rep.n_smooth_joints) + " SJ"));
  dem::CrackLog log;
  sim.batch<dem::FlatJointBatch>().crack_log = &log;
  sim.batch<dem::SmoothJointBatch>().crack_log = &log;

  // 2. Interface segments as a servo box; in-situ stress.
  const int n_side = std::max(4, static_cast<int>(std::lround(region / in.segment_length)));
  continuum::RingGridSpec rs;
  rs.hole_shape = continuum::HoleShape::rectangle;
  // The box starts at the envelope of the particles (the packing does not fill its vessel to the
  // last radius; walls that must travel to the rock would hit it dynamically).
  double ex0 = 1e300, ex1 = -1e300, ey0 = 1e300, ey1 = -1e300;
  {
    const auto& q = sim.particles();
    for (std::size_t i = 0; i < q.size(); ++i) {
      ex0 = std::min(ex0, q.x[i] - q.radius[i]), ex1 = std::max(ex1, q.x[i] + q.radius[i]);
      ey0 = std::min(ey0, q.y[i] - q.radius[i]), ey1 = std::max(ey1, q.y[i] + q.radius[i]);
    }
  }
  rs.center_x = 0.5 * (ex0 + ex1), rs.center_y = 0.5 * (ey0 + ey1);
  rs.hole_half_width = 0.5 * (ex1 - ex0), rs.hole_half_height = 0.5 * (ey1 - ey0);
  rs.x_min = rs.y_min = -0.5 * in.grid_size;
  rs.x_max = rs.y_max = 0.5 * in.grid_size;
  rs.n_around = 4 * n_side;
  const RingNodes rn = ring_nodes(0.5 * region, in.segment_length);
  if (in.ring) { // the polygon tangent to the vessel circle (tunnel_region.hpp)
    rs.hole_shape = continuum::HoleShape::circle;
    rs.center_x = pk.parameters.center_x, rs.center_y = pk.parameters.center_y;
    rs.hole_radius = rn.radius;
    rs.n_around = rn.n_around;
  }
  rs.n_radial = static_cast<int>(in.grid_radial_zones);
  rs.grading = in.grid_grading;
  std::vector<coupling::Vec2> nodes;
  {
    const continuum::Grid g0 = continuum::make_ring_grid(rs);
    for (int n : g0.inner_nodes)
      nodes.push_back({g0.x[n], g0.y[n]});
  }
  // Frictionless during the stress installation (servo walls, like the platens of spec dem.md
  // §2.3: friction would lock a shear imbalance into the box); the rock's friction from the switch
  // on, so the interface transfers shear (spec §4.3: the ball-ball contact model for ball-wall).
  // The ring's segments keep the rock's friction: for σx != σy a circle must carry the shear part
  // (σx - σy) sin φ cos φ of the in-situ traction, at most |σx - σy| / (σx + σy) = 1/3 of the
  // normal traction for λ = 0.5 or 2, below the friction 0.5 (ring_servo.hpp; measured in
  // tests/coupling/test_ring_servo.cpp: frictionless segments concentrate the load along σ_max).
  dem::LinearModel servo_contact = in.rock.particle_contact;
  if (!in.ring)
    servo_contact.friction = 0.0;
  const std::vector<std::size_t> walls =
      coupling::DemWallView::add_interface_walls(sim, nodes, servo_contact);
  TunnelServo servo = [&] {
    if (in.ring) {
      coupling::RingServoSettings ss;
      ss.max_velocity = in.max_wall_velocity;
      return TunnelServo(std::make_unique<coupling::RingServo>(sim, walls, nodes, rs.center_x,
                                                               rs.center_y, rn.radius, ss));
    }
    coupling::BoxServoSettings ss;
    ss.max_velocity = in.max_wall_velocity;
    return TunnelServo(
        std::make_unique<coupling::BoxServo>(sim, walls, nodes, ex0, ey0, ex1, ey1, ss));
  }();

  // VTK series (issue 7): one .pvd per kind beside vtk/. Particle displacement is measured from
  // the post-genesis positions until the excavation, from the pre-excavation positions after it
  // (the excavation-induced displacement, spec §3.1).
  const std::filesystem::path vdir = options.out_dir / "vtk";
  PvdSeries pvd_particles(options.out_dir / "particles.pvd"),
      pvd_contacts(options.out_dir / "contacts.pvd"), pvd_cracks(options.out_dir / "cracks.pvd"),
      pvd_walls(options.out_dir / "walls.pvd"), pvd_grid(options.out_dir / "grid.pvd"),
      pvd_interface(options.out_dir / "interface.pvd");
  std::int64_t n_snapshots = 0;
  const ReferencePositions genesis_ref = ReferencePositions::capture(sim.particles());
  ReferencePositions excavation_ref;
  const ReferencePositions* disp_ref = &genesis_ref;
  const continuum::ContinuumModel* grid_out = nullptr;
  coupling::CoupledSystem* system_out = nullptr;
  double vtk_seconds = 0.0;
  auto snapshot = [&] {
    if (!in.vtk)
      return;
    const auto t0 = std::chrono::steady_clock::now();
    std::filesystem::create_directories(vdir);
    const double t = sim.time();
    const std::int64_t k = n_snapshots++;
    const ContactSnapshot contacts = snapshot_contacts(sim);
    const auto fp = vdir / numbered_file_name("particles", k, "vtp");
    write_particles_vtp(fp, sim.particles(), t, &contacts, disp_ref);
    pvd_particles.add(t, fp);
    const auto fc = vdir / numbered_file_name("contacts", k, "vtp");
    write_contacts_vtp(fc, sim.particles(), contacts, t);
    pvd_contacts.add(t, fc);
    const auto fk = vdir / numbered_file_name("cracks", k, "vtp");
    write_cracks_vtp(fk, log, mean_d, t);
    pvd_cracks.add(t, fk);
    const auto fw = vdir / numbered_file_name("walls", k, "vtp");
    write_walls_vtp(fw, sim.walls(), t);
    pvd_walls.add(t, fw);
    if (grid_out && system_out) {
      const auto fg = vdir / numbered_file_name("grid", k, "vtu");
      write_grid_vtu(fg, *grid_out, t);
      pvd_grid.add(t, fg);
      const auto fi = vdir / numbered_file_name("interface", k, "vtp");
      write_interface_vtp(fi, system_out->nodes(), system_out->walls(), t,
                          system_out->nodes().grid_nodes());
      pvd_interface.add(t, fi);
    }
    vtk_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::uint64_t install_steps = 0;
  // Checkpoints: what the run has built so far; a restart loads the checkpoint's states here and
  // restores each registered variable where it is registered (tunnel_checkpoint.hpp).
  ck.set_packing(pk);
  // stress.bonding = "matrix_first": the installation step at which the flat joints went in (-1:
  // not yet). The touching pairs when the flat joints went in (at the in-situ stress, or with
  // "matrix_first" at the mean stress).
  std::int64_t matrix_bond_step = -1;
  ck.track("installation/matrix_bond_step", matrix_bond_step);
  std::size_t n_touching_at_bonding = 0;
  ck.track("bonds/n_touching", n_touching_at_bonding);
  if (bond_in_situ && (ck.phase() > TunnelPhase::installation || matrix_bond_step >= 0)) {
    // A restart past the bonding: bonds installed on the rebuilt packing give the batches their
    // settings (gap ratios, default strengths, joint sets) and the new-pair policy, which are not
    // state; the checkpoint's contacts then replace these (as a specimen restart does). Between
    // "matrix_first"'s two bondings only the flat joints are in, and new pairs are linear.
    dem::InstallationCounts ic = dem::install_flat_joints(sim, rp.installation);
    if (ck.phase() > TunnelPhase::installation) {
      dem::install_smooth_joints(sim, rp.joint_sets, rp.installation.gap_ratio, ic,
                                 rp.installation.smooth_joint_bond_gapped_pairs);
      dem::use_rock_new_pair_policy(sim);
    }
  }
  // stress.layer_contacts = "smooth_joint": the layer contacts of the unbonded packing obey the
  // joint's residual law while it is loaded (a restart in the installation restores the joints
  // from the checkpoint; their batch settings and the new-pair policy are not state). Measured
  // (θ = 45°, λ = 0.5, 5.8 cm, docs/tunnel_validation.md §8.2): worse than the default "linear",
  // 614 installation cracks against 137 (the layers creep, the servo ends at stress.max_steps,
  // and 547 of the breaks follow the bonding within 100 steps); kept as a documented variant.
  const bool layer_sj = bond_in_situ && in.layered && in.layer_contacts == "smooth_joint";
  std::size_t n_unbonded_layer_joints = 0;
  ck.track("installation/unbonded_layer_joints", n_unbonded_layer_joints);
  // With "matrix_first" they become unbonded smooth joints when the flat joints go in (p, p).
  if (layer_sj && ck.phase() == TunnelPhase::installation &&
      (!matrix_first || matrix_bond_step >= 0)) {
    if (ck.resumed()) {
      auto& sjb = sim.batch<dem::SmoothJointBatch>();
      sjb.joint_sets = rp.joint_sets;
      sjb.erase_gap_ratio = rp.installation.gap_ratio;
      dem::use_rock_new_pair_policy(sim);
    } else {
      n_unbonded_layer_joints =
          dem::install_unbonded_smooth_joints(sim, rp.joint_sets, rp.installation.gap_ratio);
      say("layer contacts as unbonded smooth joints during the loading: " +
          std::to_string(n_unbonded_layer_joints));
    }
  }
  ck.attach(sim, log, TunnelCheckpoint::Servo{servo.box(), servo.ring()});
  ck.track("installation/steps", install_steps);
  ck.track("bonds/n_flat_joints", rep.n_flat_joints);
  ck.track("bonds/n_bonded", rep.n_bonded);
  ck.track("bonds/n_gapped", rep.n_gapped);
  ck.track("bonds/n_slit", rep.n_slit);
  ck.track("bonds/n_smooth_joints", rep.n_smooth_joints);
  ck.track("bonds/n_smooth_joints_gapped", rep.n_smooth_joints_gapped);
  ck.track("vtk/snapshots", n_snapshots);
  ck.track("vtk/seconds", vtk_seconds);
  if (ck.resumed()) // the snapshots written after the checkpoint are written again
    for (PvdSeries* s :
         {&pvd_particles, &pvd_contacts, &pvd_cracks, &pvd_walls, &pvd_grid, &pvd_interface})
      *s = PvdSeries::resume(s->path(), sim.time());
  const double p_mean = 0.5 * (in.sigma_x + in.sigma_y);
  // stress.bond_calm: the bonds join particles at rest (the box packing's rattlers moved at up to
  // 0.4 m/s).
  auto calm_for_bonding = [&] {
    if (!in.bond_calm)
      return;
    auto& q = sim.particles();
    std::fill(q.vx.begin(), q.vx.end(), 0.0);
    std::fill(q.vy.begin(), q.vy.end(), 0.0);
    std::fill(q.omega.begin(), q.omega.end(), 0.0);
  };
  // The bond counts of the summary (and the checkpoint) after a bonding.
  auto record_counts = [&](const dem::InstallationCounts& ic) {
    n_touching_at_bonding = ic.n_touching;
    rep.n_flat_joints = ic.n_flat_joints, rep.n_bonded = ic.n_bonded;
    rep.n_gapped = ic.n_gapped, rep.n_slit = ic.n_slit;
    rep.n_smooth_joints = ic.n_smooth_joints;
    rep.n_smooth_joints_gapped = ic.n_smooth_joints_gapped;
  };
  // stress.max_steps caps each servo stage ("matrix_first" has two).
  auto install_limit = [&] {
    return static_cast<std::uint64_t>(in.install_max_steps +
                                      std::max<std::int64_t>(matrix_bond_step, 0));
  };
  for (; ck.phase() == TunnelPhase::installation && install_steps < install_limit();
       ++install_steps) {
    if (ck.point())
      return report_interrupted(options);
    // The stage's ramp: from 0 to (σx, σy) ("in_situ", "seating"); with "matrix_first" from 0 to
    // (p, p), then, the flat joints bonded, from (p, p) to (σx, σy).
    const bool first_stage = matrix_first && matrix_bond_step < 0;
    const bool deviator_stage = matrix_first && matrix_bond_step >= 0;
    const std::int64_t stage_steps =
        static_cast<std::int64_t>(install_steps) + 1 - (deviator_stage ? matrix_bond_step : 0);
    const double from = deviator_stage ? p_mean : 0.0;
    const double to_x = first_stage ? p_mean : in.sigma_x, to_y = first_stage ? p_mean : in.sigma_y;
    const double f = std::min(1.0, static_cast<double>(stage_steps) /
                                       static_cast<double>(in.install_ramp_steps));
    servo.set_targets(from + f * (to_x - from), from + f * (to_y - from));
    servo.update();
    dem_step();
    if (!options.quiet && install_steps % 5000 == 0) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "stress installation: step %llu, %s, ratio %.2e, cracks %zu",
                    static_cast<unsigned long long>(install_steps), servo.status().c_str(),
                    sim.unbalanced_force_ratio(), log.n_events());
      say(buf);
    }
    const bool settled = stage_steps >= in.install_ramp_steps && install_steps % 100 == 0 &&
                         servo.max_stress_error() < in.install_tolerance &&
                         sim.unbalanced_force_ratio() < 1e-3;
    // The first stage ends settled or at its step cap (as "in_situ" bonds at its cap): the
    // matrix is bonded either way (install_stress_error reports the servo's final error).
    if (settled || (first_stage && install_steps + 1 >= install_limit())) {
      if (!first_stage)
        break;
      // "matrix_first": the flat joints at (p, p); the layer pairs are left out (linear contacts,
      // or unbonded smooth joints with stress.layer_contacts = "smooth_joint").
      calm_for_bonding();
      const dem::LinearContactForces before = dem::record_linear_contact_forces(sim);
      const dem::InstallationCounts ic =
          dem::install_flat_joints(sim, rp.installation, rp.joint_sets);
      if (in.bond_forces != "zero")
        dem::inherit_contact_forces(sim, before, false); // no smooth joint yet
      if (layer_sj) {
        n_unbonded_layer_joints =
            dem::install_unbonded_smooth_joints(sim, rp.joint_sets, rp.installation.gap_ratio);
        say("layer contacts as unbonded smooth joints during the deviator: " +
            std::to_string(n_unbonded_layer_joints));
      }
      matrix_bond_step = static_cast<std::int64_t>(install_steps) + 1;
      record_counts(ic);
      say("flat joints installed at the mean in-situ stress " +
          format_quantity(p_mean, Dim::stress) + ": " + std::to_string(ic.n_flat_joints) +
          " FJ; the deviator is loaded next");
    }
  }
  std::uint64_t bond_hold_steps = 0;
  ck.track("bonds/hold_steps", bond_hold_steps);
  // When the bonds went in and how many cracks there were then (the installation cracks' stage:
  // servo loading before, the hold after; cracks.csv has each crack's step).
  std::uint64_t bond_step = sim.step_count();
  std::size_t cracks_before_bonding = log.n_events();
  ck.track("bonds/step", bond_step);
  ck.track("bonds/cracks_before", cracks_before_bonding);
  // The joints that would be over their strength with the force of the contact they replace
  // (dem::count_overstressed_smooth_joints; docs/tunnel_validation.md §8.2).
  dem::OverstressedJoints overstressed;
  std::array<std::int64_t, 3> overstressed_saved{};
  ck.track("bonds/overstressed", overstressed_saved);
  std::vector<double> released_fx, released_fy, released_m;
  ck.track("bonds/released_fx", released_fx);
  ck.track("bonds/released_fy", released_fy);
  ck.track("bonds/released_m", released_m);
  if (bond_in_situ && ck.phase() == TunnelPhase::installation) {
    calm_for_bonding();
    dem::LinearContactForces before = dem::record_linear_contact_forces(sim);
    const dem::SmoothJointHistory sj_before =
        layer_sj ? dem::record_unbonded_smooth_joints(sim) : dem::SmoothJointHistory{};
    dem::InstallationCounts ic;
    if (matrix_first) { // the flat joints went in at (p, p)
      ic.n_flat_joints = rep.n_flat_joints, ic.n_bonded = rep.n_bonded;
      ic.n_gapped = rep.n_gapped, ic.n_slit = rep.n_slit;
      ic.n_touching = n_touching_at_bonding;
    } else {
      ic = dem::install_flat_joints(sim, rp.installation);
    }
    dem::install_smooth_joints(sim, rp.joint_sets, rp.installation.gap_ratio, ic,
                               rp.installation.smooth_joint_bond_gapped_pairs);
    dem::use_rock_new_pair_policy(sim);
    {
      // The load each joint's pair carried: its linear contact's, or its unbonded joint's.
      dem::LinearContactForces carried = before;
      for (const auto& [key, e] : sj_before.by_pair)
        carried.by_pair[key] = e.contact_frame;
      overstressed = dem::count_overstressed_smooth_joints(sim, carried);
    }
    say("smooth joints over their strength with their contact's force: " +
        std::to_string(overstressed.n_tension) + " in tension, " +
        std::to_string(overstressed.n_shear) + " in shear, of " +
        std::to_string(overstressed.n_loaded) + " loaded");
    if (layer_sj) // the bonded joints carry what the unbonded ones did
      say("bonded layer joints take over the unbonded joints' load: " +
          std::to_string(dem::restore_smooth_joint_history(sim, sj_before, before)) + " of " +
          std::to_string(sj_before.by_pair.size()) + " closed");
    if (in.bond_forces != "zero") {
      dem::InheritedForceCounts h =
          dem::inherit_contact_forces(sim, before, in.bond_forces == "inherit");
      say("bonds inherit the contact forces: " + std::to_string(h.n_flat_joints) + " FJ, " +
          std::to_string(h.n_smooth_joints) + " SJ (" +
          std::to_string(h.n_smooth_joints_in_tension) + " starting in tension)");
      if (in.bond_forces == "transfer") {
        released_fx = std::move(h.released_fx), released_fy = std::move(h.released_fy);
        released_m = std::move(h.released_moment);
      }
    }
    overstressed_saved = {static_cast<std::int64_t>(overstressed.n_loaded),
                          static_cast<std::int64_t>(overstressed.n_tension),
                          static_cast<std::int64_t>(overstressed.n_shear)};
    record_counts(ic);
    say("bonds installed at the in-situ stress: " + std::to_string(rep.n_flat_joints) + " FJ, " +
        std::to_string(rep.n_smooth_joints) + " SJ");
  }
  if (bond_in_situ) {
    ck.advance(TunnelPhase::bond_hold);
    // The servo holds the in-situ stress while the smooth joints take up their load.
    for (; ck.phase() == TunnelPhase::bond_hold &&
           bond_hold_steps < static_cast<std::uint64_t>(in.install_max_steps);
         ++bond_hold_steps) {
      if (ck.point())
        return report_interrupted(options);
      servo.update();
      const auto nt = static_cast<std::uint64_t>(in.bond_transfer_steps);
      if (!released_fx.empty() && bond_hold_steps <= nt) {
        // The forces the replaced contacts carried that the new bonds did not take over, applied
        // to the particles and reduced linearly to zero (as the excavation's core forces).
        const double f = 1.0 - static_cast<double>(bond_hold_steps) / static_cast<double>(nt);
        auto& q = sim.particles();
        for (std::uint32_t id = 0; id < released_fx.size(); ++id) {
          const std::uint32_t i = q.index_of(id);
          q.fx_applied[i] = f * released_fx[id], q.fy_applied[i] = f * released_fy[id];
          q.moment_applied[i] = f * released_m[id];
        }
      }
      dem_step();
      if (bond_hold_steps > 200 && bond_hold_steps % 100 == 0 &&
          (released_fx.empty() || bond_hold_steps > nt) &&
          servo.max_stress_error() < in.install_tolerance && sim.unbalanced_force_ratio() < 1e-3)
        break;
    }
    if (ck.phase() == TunnelPhase::bond_hold) // a restart past the hold restored the sum
      install_steps += bond_hold_steps;
  }
  std::size_t install_cracks = log.n_events();
  // The packing and the bonds' locked-in load after the installation (docs/tunnel_validation.md
  // §7: what makes the rock break at the wall): the porosity of the packing, the touching pairs per
  // particle when the bonds went in, and the normal and shear stress of the flat joints (contact
  // force over the interface width 2 min(R); compression positive) at the end of the stage.
  std::array<double, 6>
      installed_fj_stress{}; // median, 90 %, 99 % sigma_n; median, 99 % tau; tension share
  ck.track("installation/fj_stress", installed_fj_stress);
  if (ck.phase() < TunnelPhase::coupled_equilibrium) {
    const auto& q = sim.particles();
    const auto& fjb = sim.batch<dem::FlatJointBatch>();
    const std::size_t bfj = dem::RockSimulation::batch_index<dem::FlatJointBatch>();
    std::vector<double> sn, ts;
    for (std::size_t k = 0; k < fjb.pairs.size(); ++k) {
      const std::uint32_t i1 = fjb.pairs.i1[k], i2 = fjb.pairs.i2[k];
      const dem::ContactForce f = sim.contact_force(bfj, k);
      if (f.fx == 0.0 && f.fy == 0.0)
        continue;
      const double lx = q.x[i2] - q.x[i1], ly = q.y[i2] - q.y[i1], d = std::hypot(lx, ly);
      const double w = 2.0 * std::min(q.radius[i1], q.radius[i2]);
      sn.push_back((f.fx * lx + f.fy * ly) / (d * w));
      ts.push_back(std::abs(-f.fx * ly + f.fy * lx) / (d * w));
    }
    auto pct = [](std::vector<double> v, double f) {
      if (v.empty())
        return 0.0;
      const auto k = static_cast<std::size_t>(f * static_cast<double>(v.size() - 1));
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
      return v[k];
    };
    const auto n_tension = std::count_if(sn.begin(), sn.end(), [](double x) { return x < 0.0; });
    installed_fj_stress = {
        pct(sn, 0.5),
        pct(sn, 0.9),
        pct(sn, 0.99),
        pct(ts, 0.5),
        pct(ts, 0.99),
        sn.empty() ? 0.0 : static_cast<double>(n_tension) / static_cast<double>(sn.size())};
  }
  // Where and of which type the installation cracks are (issue 6 step 3: they must be ~0; a
  // concentration at the box sides points at the walls, one in the interior at the loading).
  std::array<std::int64_t, dem::n_crack_modes> install_by_type{};
  std::size_t install_near_walls = 0;
  {
    const std::vector<coupling::Vec2> b = servo.node_positions();
    for (const auto& e : log.events()) {
      ++install_by_type[static_cast<std::size_t>(e.mode)];
      if (distance_to_polyline(b, e.x, e.y) < 2.0 * mean_d)
        ++install_near_walls;
    }
  }
  double install_error = servo.max_stress_error();
  // A restart past the installation: its records as the straight run made them.
  ck.track("installation/cracks", install_cracks);
  ck.track("installation/cracks_by_type", install_by_type);
  ck.track("installation/cracks_near_walls", install_near_walls);
  ck.track("installation/stress_error", install_error);
  say("in-situ stress installed: " + std::to_string(install_steps) + " steps, stress error " +
      format_quantity(install_error, Dim::dimensionless) + ", cracks " +
      std::to_string(install_cracks));
  if (ck.phase() < TunnelPhase::coupled_equilibrium)
    snapshot();

  // 3. The grid on the post-installation box, or the ring's stretched circle (an ellipse through
  // the segments' ends, ring_servo.hpp).
  auto box = servo.hole();
  ck.track("grid/box", box);
  if (in.ring) {
    rs.hole_shape = continuum::HoleShape::ellipse;
    rs.hole_half_width = box[0], rs.hole_half_height = box[1], rs.hole_shear = box[2];
  } else {
    rs.center_x = 0.5 * (box[0] + box[1]), rs.center_y = 0.5 * (box[2] + box[3]);
    rs.hole_half_width = 0.5 * (box[1] - box[0]), rs.hole_half_height = 0.5 * (box[3] - box[2]);
  }
  continuum::TransverselyIsotropicConstants mat =
      in.layered ? continuum::TransverselyIsotropicConstants::table6(in.layer_angle)
                 : continuum::TransverselyIsotropicConstants::isotropic(28.6e9, 0.31, 2600.0);
  continuum::ContinuumModel grid(continuum::make_ring_grid(rs), {mat});
  // The interface where the grid was built (cracks near it are its artefacts, step 5).
  std::vector<coupling::Vec2> interface0;
  for (int n : grid.grid().inner_nodes)
    interface0.push_back({grid.grid().x[n], grid.grid().y[n]});
  grid.set_mass_mode(continuum::MassMode::dynamic);
  // Tension positive in the grid; s_zz of plane strain from the isotropic estimate nu (sx + sy).
  grid.set_in_situ_stress(-in.sigma_x, -in.sigma_y,
                          -mat.poisson_in_plane * (in.sigma_x + in.sigma_y));
  for (int n : grid.grid().outer_nodes)
    grid.fix(n, true, true);
  for (std::size_t w : walls)
    sim.walls()[w].contact.friction = in.rock.particle_contact.friction;
  auto& p = sim.particles();
  if (ck.phase() < TunnelPhase::coupled_equilibrium)
    for (std::size_t i = 0; i < p.size(); ++i)
      p.vx[i] = p.vy[i] = p.omega[i] = 0.0; // calm once (spec §5.3)
  ck.attach_grid(grid); // a restart in the coupled stages: the grid's state, then the coupling's
  const coupling::CouplingState* restored = ck.coupling_state();
  coupling::CoupledSystem system(sim, dem_step, grid, walls, coupling::CoupledSettings{}, restored);
  ck.attach_system(system);
  ck.advance(TunnelPhase::coupled_equilibrium);
  grid_out = &grid, system_out = &system;
  std::uint64_t coupled_start = system.n_cycles();
  ck.track("coupled/start", coupled_start);
  // system.solve(target, max, 500) with a checkpoint point before every cycle: the same cycles
  // (solve runs cycle(500) between its ratio checks, and cycle(n) is n single cycles).
  coupling::CoupledSolveReport eq;
  ck.track("coupled/cycles", eq.steps);
  ck.track("coupled/converged", eq.converged);
  ck.track("coupled/ratio", eq.ratio);
  const auto eq_max = static_cast<std::uint64_t>(in.equilibrium_max_steps);
  while (ck.phase() == TunnelPhase::coupled_equilibrium && eq.steps < eq_max) {
    if (ck.point())
      return report_interrupted(options);
    system.cycle(1);
    if (++eq.steps % 500 == 0 || eq.steps == eq_max) {
      eq.ratio = system.combined_ratio();
      if (eq.ratio <= in.target_ratio) {
        eq.converged = true;
        break;
      }
    }
  }
  std::size_t pre_cracks = log.n_events();
  std::array<double, 3> interface_stress = coupling::interface_mean_stress(system);
  ck.track("coupled/interface_stress", interface_stress);
  ck.track("coupled/cracks", pre_cracks);
  {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "coupled equilibrium: %llu cycles, ratio %.2e (DEM %.2e, grid %.2e), dt %.3g s, "
                  "cracks so far %zu",
                  static_cast<unsigned long long>(eq.steps), eq.ratio, system.dem_ratio(),
                  system.grid_ratio(), system.timestep(), pre_cracks);
    say(buf);
  }
  if (ck.phase() < TunnelPhase::excavation)
    snapshot();

  // 4. Excavation.
  excavation_ref = ReferencePositions::capture(p);
  const ReferencePositions& ref = excavation_ref;
  disp_ref = &excavation_ref;
  std::vector<char> core(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    core[i] = std::hypot(p.x[i], p.y[i]) < a ? 1 : 0;
  std::vector<double> f0x(p.size(), 0.0), f0y(p.size(), 0.0), m0(p.size(), 0.0);
  std::size_t n_core = 0;
  for (char k : core)
    n_core += static_cast<std::size_t>(k);
  for_each_contact(sim, [&](std::size_t b, std::size_t slot, std::uint32_t i1, std::uint32_t i2) {
    if (core[i1] == core[i2])
      return;
    const dem::ContactForce f = sim.contact_force(b, slot);
    if (core[i1]) { // piece 2 remains: force on piece 2
      f0x[i2] += f.fx, f0y[i2] += f.fy, m0[i2] += f.m2;
    } else {
      f0x[i1] -= f.fx, f0y[i1] -= f.fy, m0[i1] += f.m1;
    }
  });
  // A restart in the excavation: the core, its forces and the reference as the straight run
  // computed them before removing the core (the removal below is then already in the state).
  ck.track("excavation/ref_x", excavation_ref.x);
  ck.track("excavation/ref_y", excavation_ref.y);
  ck.track("excavation/core", core);
  ck.track("excavation/f0x", f0x);
  ck.track("excavation/f0y", f0y);
  ck.track("excavation/m0", m0);
  ck.track("excavation/n_core", n_core);
  auto erase_core = [&](auto& batch) {
    for (std::size_t k = 0; k < batch.pairs.size(); ++k)
      if (core[batch.pairs.i1[k]] || core[batch.pairs.i2[k]]) {
        batch.pairs.erase_flag[k] = 1;
        batch.pairs.any_erase = true;
      }
  };
  if (ck.phase() < TunnelPhase::excavation) {
    erase_core(sim.linear());
    erase_core(sim.batch<dem::FlatJointBatch>());
    erase_core(sim.batch<dem::SmoothJointBatch>());
    for (std::size_t i = 0; i < p.size(); ++i)
      if (core[i]) {
        p.set_radius(i, 1e-6); // inert: touches nothing, held at rest
        p.fixed[i] = 1;
        p.vx[i] = p.vy[i] = p.omega[i] = 0.0;
      }
    sim.request_rebuild();
  }
  const bool relax = in.excavation == "relaxation";
  std::uint64_t exc_step = sim.step_count();
  std::uint64_t final_cycles = 0;
  std::size_t cracks_at_window = log.n_events();
  std::uint64_t window_start = 0;
  bool converged = false;
  std::string criterion = "none";
  double ratio = 0.0, ratio_at_window = 0.0;
  ck.track("excavation/start_step", exc_step);
  ck.track("excavation/cycles", final_cycles);
  ck.track("excavation/window_cracks", cracks_at_window);
  ck.track("excavation/window_start", window_start);
  ck.track("excavation/ratio", ratio);
  ck.track("excavation/window_ratio", ratio_at_window);
  ck.advance(TunnelPhase::excavation);
  while (final_cycles < static_cast<std::uint64_t>(in.final_max_steps)) {
    // Not before the first cycle: the core's contacts are flagged but not yet removed, and the
    // set-up above, which a restart runs again (read-only), reads the contact forces' layout.
    if (final_cycles > 0 && ck.point())
      return report_interrupted(options);
    if (relax && final_cycles <= static_cast<std::uint64_t>(in.relaxation_steps)) {
      const double f =
          1.0 - static_cast<double>(final_cycles) / static_cast<double>(in.relaxation_steps);
      for (std::size_t i = 0; i < p.size(); ++i)
        if (f0x[i] != 0.0 || f0y[i] != 0.0 || m0[i] != 0.0) {
          p.fx_applied[i] = f * f0x[i], p.fy_applied[i] = f * f0y[i];
          p.moment_applied[i] = f * m0[i];
        }
    }
    system.cycle(1);
    ++final_cycles;
    if (in.output_interval > 0 &&
        final_cycles % static_cast<std::uint64_t>(in.output_interval) == 0)
      snapshot();
    if (final_cycles % 500 != 0)
      continue;
    ratio = system.combined_ratio();
    const bool relaxing = relax && final_cycles <= static_cast<std::uint64_t>(in.relaxation_steps);
    if (log.n_events() != cracks_at_window || relaxing) {
      cracks_at_window = log.n_events();
      window_start = final_cycles;
      ratio_at_window = ratio;
    }
    if (!options.quiet && final_cycles % 5000 == 0) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "excavation: %llu cycles, ratio %.2e (DEM %.2e, grid %.2e), "
                    "cracks %zu",
                    static_cast<unsigned long long>(final_cycles), ratio, system.dem_ratio(),
                    system.grid_ratio(), log.n_events());
      say(buf);
    }
    // Spec §5.5: ratio below target and no new crack over the window; a bonded assembly's ratio
    // has a noise floor (1e-5 - 1e-4), so a ratio that stopped falling (by less than 20 % over
    // a crack-free window) with zero new cracks is accepted too, and reported as such.
    if (!relaxing && final_cycles - window_start >= static_cast<std::uint64_t>(in.crack_window)) {
      if (ratio <= in.target_ratio) {
        converged = true, criterion = "ratio";
        break;
      }
      if (ratio > 0.8 * ratio_at_window && ratio < in.stationary_ratio_cap) {
        converged = true, criterion = "stationary_ratio_no_new_cracks";
        break;
      }
      window_start = final_cycles, ratio_at_window = ratio;
    }
  }
  say("final equilibrium " + std::string(converged ? "reached" : "NOT reached") + ": " +
      std::to_string(final_cycles) + " cycles, ratio " +
      format_quantity(ratio, Dim::dimensionless));

  // 5. Damage metrics (cracks after the excavation started). Cracks within 3 mean diameters of
  // the coupling interface are the interface's artefacts (the wall skin, spec §4.5 item 2; issue
  // 6 step 7 warns about them), not the tunnel's damaged zone: they are counted and reported but
  // left out of the depth and orientation (a far crack weighs r^2 in the second moment, so a few
  // of them at the interface 3.5 tunnel radii out turned the axis by up to 30 deg, measured at
  // θ = 0). damage_orientation_all_deg keeps them.
  const int n_sectors = 36;
  std::vector<double> depth(n_sectors, 0.0);
  std::array<std::int64_t, dem::n_crack_modes> n_by_type{};
  std::vector<std::array<double, 2>> zone_points, all_points; // about the tunnel centre
  std::size_t n_exc = 0, n_near_interface = 0;
  const double margin = 3.0 * mean_d;
  for (const auto& e : log.events()) {
    ++n_by_type[static_cast<std::size_t>(e.mode)];
    if (e.step < static_cast<std::int64_t>(exc_step))
      continue;
    ++n_exc;
    const double dx = e.x, dy = e.y; // tunnel centre at the origin
    all_points.push_back({dx, dy});
    const double dist_edge = distance_to_polyline(interface0, e.x, e.y);
    if (dist_edge < margin) {
      ++n_near_interface;
      continue;
    }
    zone_points.push_back({dx, dy});
    double ang = std::atan2(dy, dx) * kDeg;
    if (ang < 0)
      ang += 360.0;
    const int s = std::min(n_sectors - 1, static_cast<int>(ang / 10.0));
    depth[static_cast<std::size_t>(s)] =
        std::max(depth[static_cast<std::size_t>(s)], std::hypot(dx, dy) - a);
  }
  // Principal (major) axis of the second moment of the crack positions about the tunnel centre
  // (spec §5.6), excavation cracks only, each crack weighted equally. About the centre, not the
  // crack centroid: the damaged zone of a circular tunnel under a uniform far field is symmetric
  // about the tunnel axis (two lobes), so the centre is known and the centroid is not an estimate
  // of it; a one-sided crack set's centroid moves off the tunnel and its axis would measure the
  // lobe's own elongation instead of its direction from the tunnel. Compared on the resolution
  // study (docs/tunnel_validation.md): the centroid variant and a direction-only variant (unit
  // vectors, no r^2 leverage of far cracks) agree with this one within ~5 deg where the cracks
  // form a zone (100-200 cracks, lambda != 1); none of them recovers an axis from the 10-50
  // scattered cracks of the layered lambda = 1 cases. The spread (tunnel_damage_axis.hpp,
  // bootstrap) says how well the crack set defines the axis.
  const double orientation = principal_axis_deg(zone_points);
  const double orientation_spread = axis_spread_deg(zone_points);
  const double orientation_all = principal_axis_deg(all_points);
  // Tunnel-wall displacement: mean inward radial displacement of the particles within one mean
  // diameter of the wall.
  double ur_sum = 0.0, ur_max = 0.0;
  std::size_t n_wall = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (core[i])
      continue;
    const std::size_t k = p.id[i];
    const double r0 = std::hypot(ref.x[k], ref.y[k]);
    if (r0 > a + mean_d)
      continue;
    const double ur = -((p.x[i] - ref.x[k]) * ref.x[k] + (p.y[i] - ref.y[k]) * ref.y[k]) / r0;
    ur_sum += ur, ur_max = std::max(ur_max, ur);
    ++n_wall;
  }
  const double wall_disp = n_wall > 0 ? ur_sum / static_cast<double>(n_wall) : 0.0;
  const bool interface_warning = n_near_interface > 0;
  if (interface_warning && !options.quiet)
    std::fprintf(stderr,
                 "warning: %zu cracks within 3 particle diameters (%.3f m) of the coupling "
                 "interface: the DEM region is too small for this scene\n",
                 n_near_interface, margin);

  // Circles of 3 mean diameters (a tenth of the radius at least), kept inside the DEM region.
  const double wall_rc = std::min(std::max(3.0 * mean_d, 0.1 * a), 0.25 * (0.5 * region - a));
  const NearWallStress nws = near_wall_stress(sim, a, wall_rc, in.sigma_x, in.sigma_y);

  // Outputs.
  const auto& out = options.out_dir;
  {
    std::ostringstream f;
    f << "# damaged-zone depth per 10 deg sector (crack radius - tunnel radius), from +x CCW\n"
         "sector_start_deg,depth_m\n";
    for (int s = 0; s < n_sectors; ++s)
      f << 10 * s << "," << depth[static_cast<std::size_t>(s)] << "\n";
    write_file_atomically(out / "damage_by_sector.csv", f.str());
  }
  {
    // Every crack of the run (the Brazilian specimens' cracks.csv, crack_table.hpp); step >=
    // excavation_start_step (summary.json) are the excavation's. Lets the damage metrics be
    // recomputed, e.g. with another estimator.
    write_file_atomically(out / "cracks.csv", crack_table_csv(log));
  }
  if (in.output_interval == 0 || final_cycles % static_cast<std::uint64_t>(in.output_interval) != 0)
    snapshot(); // the final state (unless the loop just wrote it)
  const auto& cost = system.cost();
  JsonWriter j;
  j.begin_object()
      .field("kind", "tunnel")
      .field("rock", in.rock.name)
      .field("layered", in.layered)
      .field("layer_angle_deg", in.layer_angle * kDeg)
      .field("joint_stiffness_factor", joint_stiffness_factor)
      .field("sigma_x_Pa", in.sigma_x)
      .field("sigma_y_Pa", in.sigma_y)
      .field("lambda", in.sigma_x / in.sigma_y)
      .field("tunnel_diameter_m", in.tunnel_diameter)
      .field("excavation", in.excavation)
      .field("n_particles", p.size())
      .field("n_core_particles", n_core)
      .field("mean_diameter_m", mean_d)
      .field("dem_region_m", region)
      .field("region_shape", in.ring ? "ring" : "square")
      .field("grid_zones", grid.n_zones())
      .field("interface_segments", walls.size())
      .field("install_steps", install_steps)
      .field("install_stress_error", install_error)
      .field("install_cracks", install_cracks)
      .field("bonding", in.bonding)
      .field("bond_forces", bond_in_situ ? in.bond_forces : std::string("none"))
      .field("layer_contacts", layer_sj ? in.layer_contacts : std::string("linear"))
      .field("unbonded_layer_joints", n_unbonded_layer_joints)
      .field("overstressed_joints_at_bonding",
             std::span<const std::int64_t>(overstressed_saved.data(), overstressed_saved.size()))
      .field("bond_transfer_steps", bond_in_situ && in.bond_forces == "transfer"
                                        ? in.bond_transfer_steps
                                        : std::int64_t{0})
      .field("bond_step", bond_step)
      .field("matrix_bond_install_step", matrix_bond_step)
      .field("install_cracks_before_bonding", cracks_before_bonding)
      .field("bond_hold_steps", bond_hold_steps)
      .field("n_flat_joints", rep.n_flat_joints)
      .field("n_smooth_joints", rep.n_smooth_joints)
      .field("install_cracks_near_walls", install_near_walls)
      .field("packing_porosity", pk.report.porosity)
      .field("n_touching_pairs_at_bonding", n_touching_at_bonding)
      .field("installed_fj_stress_Pa",
             std::vector<double>(installed_fj_stress.begin(), installed_fj_stress.begin() + 5))
      .field("installed_fj_tension_share", installed_fj_stress[5]);
  j.key("install_cracks_by_type").begin_object();
  for (std::size_t m = 0; m < dem::n_crack_modes; ++m)
    j.field(std::string(dem::crack_mode_name(static_cast<dem::CrackMode>(m))), install_by_type[m]);
  j.end_object();
  j.field("coupled_equilibrium_cycles", eq.steps)
      .field("coupled_equilibrium_ratio", eq.ratio)
      .field("coupled_interface_stress_Pa",
             std::vector<double>(interface_stress.begin(), interface_stress.end()))
      .field("cracks_before_excavation", pre_cracks)
      .field("excavation_start_step", exc_step)
      .field("excavation_cycles", final_cycles)
      .field("converged", converged)
      .field("equilibrium_criterion", criterion)
      .field("final_ratio", ratio)
      .field("final_dem_ratio", system.dem_ratio())
      .field("final_grid_ratio", system.grid_ratio());
  // null where fewer than 3 cracks give no principal axis (tunnel_damage_axis.hpp returns NaN).
  auto axis_field = [&j](const char* name, double v) {
    if (std::isfinite(v))
      j.field(name, v);
    else
      j.key(name).null();
  };
  axis_field("damage_orientation_deg", orientation);
  axis_field("damage_orientation_spread_deg", orientation_spread);
  axis_field("damage_orientation_all_deg", orientation_all);
  j.field("damage_depth_m_by_sector", depth);
  j.key("n_cracks_by_type").begin_object();
  for (std::size_t m = 0; m < dem::n_crack_modes; ++m)
    j.field(std::string(dem::crack_mode_name(static_cast<dem::CrackMode>(m))), n_by_type[m]);
  j.end_object();
  j.key("near_wall_stress")
      .begin_object()
      .field("circle_radius_m", wall_rc)
      .field("centre_radius_m", a + wall_rc)
      .field("angle_deg", nws.angle_deg)
      .field("hoop_Pa", nws.hoop)
      .field("radial_Pa", nws.radial)
      .field("kirsch_hoop_Pa", nws.kirsch_hoop)
      .field("kirsch_radial_Pa", nws.kirsch_radial)
      .end_object();
  j.field("n_cracks_after_excavation", n_exc)
      .field("wall_displacement_m", wall_disp)
      .field("wall_displacement_max_m", ur_max)
      .field("interface_warning", interface_warning)
      .field("cracks_near_interface", n_near_interface)
      .field("steps", static_cast<std::uint64_t>(genesis_steps + install_steps) +
                          system.n_cycles() - coupled_start)
      .field("coupled_steps", system.n_cycles())
      .field("timestep_s", system.timestep())
      .field("vtk_snapshots", n_snapshots)
      .field("dem_threads", static_cast<std::int64_t>(in.dem_threads))
      .field("timestep_safety", in.timestep_safety)
      .field("wall_s", ck.wall_before() + since());
  j.key("cost_s")
      .begin_object()
      .field("genesis", pk.report.wall_seconds)
      .field("dem", cost.dem)
      .field("grid", cost.grid)
      .field("coupling", cost.coupling)
      .field("vtk_output", vtk_seconds)
      .end_object();
  j.end_object();
  j.save(out / "summary.json");
  ck.finish();
  say("wrote " + (out / "summary.json").string());
  return converged ? 0 : 3;
}

} // namespace

Scenario make_tunnel_scenario() {
  Scenario s;
  s.kind = "tunnel";
  s.description = "coupled DEM/FD tunnel excavation in layered rock (paper §6)";
  s.validate = [](Case& c) { read_inputs(c); };
  s.run = run;
  s.restartable = true;
  return s;
}

} // namespace stratum::driver
