#pragma once
// Elastic coupled tunnel (issue 6 verification item 3; spec continuum_coupling.md §3.1, §4.3,
// §5.3): a circular tunnel of radius a cut into an unbreakable, isotropic bonded DEM region that
// is coupled to an isotropic grid with the DEM's own moduli, under hydrostatic in-situ stress p.
//
// DEM: a hexagonal lattice of equal disks (radius R) with bonded flat joints on every nearest-
// neighbour contact and strengths of 1e15 Pa (never break). A hex lattice is isotropic in 2D and,
// under a uniform strain, every disk is a centre of symmetry (no relative rotation, no moments), so
// its moduli are exact functions of the contact stiffnesses (derivation: sigma = (1/A) sum over the
// 3 contacts per disk of f (x) 2R n, A = 2 sqrt(3) R^2, with f_n = k_n 2R n.eps.n and
// f_s = k_s 2R t.eps.n):
//     lambda_2D = sqrt(3)/4 (k_n - k_s),  mu_2D = sqrt(3)/4 (k_n + k_s),
// with the flat joint's k_n = E* (R1 + R2)^-1 x 2R (interface width 2 lambda R, lambda = 1) = E*,
// k_s = k_n / kappa*. The plane-strain grid gets the same in-plane moduli: G = mu_2D and
// nu = nu_2D / (1 + nu_2D), nu_2D = lambda_2D / (lambda_2D + 2 mu_2D).
//
// Procedure: lattice built already compressed to p (overlap 2Rp/(sqrt(3) k_n), bonds installed
// there with the reference gap option A, so they carry the in-situ force), a BoxServo settles the
// boundary at p, the ring grid is built on the box (spec §5.3), coupled equilibrium, then the
// tunnel is cut (instant deletion of the disks with centres inside r < a; the material is elastic
// so the end state does not depend on the path) and the system is cycled to equilibrium.
//
// Measured (excavation-induced, λ = 1 so the Kirsch field is radial):
//  - wall displacement: the wall disks' mean u_r r / a_eq (Kirsch: u_r = -p a^2/(2 G r), so u_r r
//    is constant and the disks' centres, a fraction of R inside the rock, give the wall value
//    exactly in the continuum limit);
//  - wall hoop stress: per-disk stress (1/A) sum r (x) f of the disks within 3 rows of the wall,
//    its hoop component's excess over p scaled by (r/a_eq)^2 (Kirsch: s_tt - p ∝ a^2/r^2), plus p.
// The hole radius of the discrete medium is the equivalent radius of the removed material,
// a_eq = sqrt(n_removed A / pi) (each disk stands for its lattice cell).
// References: Kirsch (spec §3.1) and the grid-only model of the same geometry (circular hole a_eq
// in the same outer box, same fixed outer boundary, same moduli), solved directly (CHOLMOD).
#include "coupled_block_fixture.hpp"

#include "stratum/continuum/hole_wall.hpp"
#include "stratum/continuum/static_solve.hpp"
#include "stratum/dem/bond_installation.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

namespace coupling_test {

struct TunnelElasticSetup {
  double radius = 0.1;          ///< disk radius R [m]
  double tunnel_radius = 1.0;   ///< a (cut radius) [m]
  double region = 5.0;          ///< DEM region side [m]
  double grid_size = 30.0;      ///< outer box side [m]
  double pressure = 20e6;       ///< in-situ compression p [Pa]
  double modulus = 46e9;        ///< flat-joint E* (phyllite, [P] Table 5) [Pa]
  double stiffness_ratio = 2.5; ///< kappa* ([P] Table 2)
  double density = 2600.0;      ///< [kg/m3]
  double segments_per_side = 8; ///< interface segments per side
  int n_radial = 12;            ///< coupled grid radial zones
  std::uint64_t max_cycles = 200000;
};

struct TunnelElasticResult {
  std::size_t n_particles = 0, n_removed = 0;
  double a_eq = 0;
  double shear_modulus = 0, poisson = 0;
  double u_wall = 0, u_kirsch = 0, u_grid = 0;     ///< wall u_r [m] (outward +)
  double hoop = 0, hoop_kirsch = 0, hoop_grid = 0; ///< wall hoop stress [Pa], tension +
  std::uint64_t install_steps = 0, eq_cycles = 0, exc_cycles = 0;
  double eq_ratio = 0, exc_ratio = 0, wall_s = 0;
  bool converged = false;
};

/// A pre-stressed, bonded, unbreakable hex-lattice block (width x height, centred at the origin)
/// coupled to a ring grid (outer box grid_x x grid_y) with the lattice's own moduli, at
/// equilibrium under hydrostatic p. grid_density_factor scales the grid's density relative to the
/// lattice's smeared density rho pi R^2 / A (1 = matched impedance).
struct CoupledLattice {
  std::unique_ptr<stratum::dem::RockSimulation> sim;
  std::unique_ptr<stratum::continuum::ContinuumModel> grid;
  std::unique_ptr<stratum::coupling::CoupledSystem> system;
  std::vector<std::size_t> walls;
  double shear_modulus = 0, poisson = 0, young = 0, p_wave_modulus = 0, smeared_density = 0;
  std::uint64_t install_steps = 0, eq_cycles = 0;
  double eq_ratio = 0;
  bool converged = false;
};

struct LatticeSetup {
  double radius = 0.1, width = 5.0, height = 5.0, grid_x = 30.0, grid_y = 30.0;
  double pressure = 20e6, modulus = 46e9, stiffness_ratio = 2.5, density = 2600.0;
  int n_around = 32, n_radial = 12;
  double grading = 6.0;
  double grid_density_factor = 1.0;
  double target_ratio = 1e-6; ///< coupled equilibrium before the experiment
  std::uint64_t max_cycles = 200000;
};

inline CoupledLattice make_coupled_lattice(const LatticeSetup& s) {
  using namespace stratum;
  CoupledLattice out;
  const double R = s.radius, p = s.pressure;
  const double kn = s.modulus, ks = kn / s.stiffness_ratio;
  const double lam2 = std::sqrt(3.0) / 4.0 * (kn - ks), mu2 = std::sqrt(3.0) / 4.0 * (kn + ks);
  const double nu2 = lam2 / (lam2 + 2.0 * mu2);
  out.shear_modulus = mu2;
  out.poisson = nu2 / (1.0 + nu2);
  out.young = 2.0 * mu2 * (1.0 + out.poisson);
  out.p_wave_modulus = lam2 + 2.0 * mu2;
  out.smeared_density = s.density * std::numbers::pi / (2.0 * std::sqrt(3.0));

  // Lattice compressed to p: f_n = 2 R p / sqrt(3) per contact, spacing 2R - f_n / k_n.
  const double spacing = 2.0 * R - 2.0 * R * p / (std::sqrt(3.0) * kn);
  const double row = 0.5 * std::sqrt(3.0) * spacing;
  const int n_half_x = static_cast<int>(std::floor((0.5 * s.width - R) / spacing));
  const int n_half_y = static_cast<int>(std::floor((0.5 * s.height - R) / row));
  dem::Packing pk;
  pk.parameters.density = s.density;
  pk.parameters.width = s.width, pk.parameters.height = s.height;
  for (int j = -n_half_y; j <= n_half_y; ++j) {
    const bool odd = (j % 2) != 0;
    for (int i = -n_half_x; i <= n_half_x - (odd ? 1 : 0); ++i) {
      pk.x.push_back((i + (odd ? 0.5 : 0.0)) * spacing);
      pk.y.push_back(j * row);
      pk.radius.push_back(R);
    }
  }
  dem::RockSpecimenParameters rp;
  rp.flat_joint.effective_modulus = s.modulus;
  rp.flat_joint.stiffness_ratio = s.stiffness_ratio;
  rp.particle_contact.effective_modulus = s.modulus;
  rp.particle_contact.stiffness_ratio = s.stiffness_ratio;
  rp.installation.gap_ratio = 0.1;
  rp.installation.slit_fraction = 0.0;
  rp.installation.tensile_strength_mean = rp.installation.cohesion_mean = 1e15; // unbreakable
  rp.installation.tensile_strength_sd = rp.installation.cohesion_sd = 0.0;
  rp.max_release_steps = 0; // keep the in-situ compression (no release without walls)
  dem::GenesisReport rep;
  out.sim = dem::build_rock_specimen(pk, rp, rep);
  dem::RockSimulation& sim = *out.sim;
  auto& q = sim.particles();

  // Interface segments on the lattice's envelope; the servo settles the boundary at p.
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (std::size_t i = 0; i < q.size(); ++i) {
    x0 = std::min(x0, q.x[i] - R), x1 = std::max(x1, q.x[i] + R);
    y0 = std::min(y0, q.y[i] - R), y1 = std::max(y1, q.y[i] + R);
  }
  continuum::RingGridSpec rs;
  rs.hole_shape = continuum::HoleShape::rectangle;
  rs.n_around = s.n_around;
  rs.n_radial = s.n_radial;
  rs.grading = s.grading;
  rs.x_min = -0.5 * s.grid_x, rs.x_max = 0.5 * s.grid_x;
  rs.y_min = -0.5 * s.grid_y, rs.y_max = 0.5 * s.grid_y;
  auto set_box = [&](double a0, double a1, double b0, double b1) {
    rs.center_x = 0.5 * (a0 + a1), rs.center_y = 0.5 * (b0 + b1);
    rs.hole_half_width = 0.5 * (a1 - a0), rs.hole_half_height = 0.5 * (b1 - b0);
  };
  set_box(x0, x1, y0, y1);
  std::vector<coupling::Vec2> nodes;
  {
    const continuum::Grid g0 = continuum::make_ring_grid(rs);
    for (int n : g0.inner_nodes)
      nodes.push_back({g0.x[n], g0.y[n]});
  }
  dem::LinearModel wall_contact;
  wall_contact.effective_modulus = s.modulus;
  wall_contact.stiffness_ratio = s.stiffness_ratio;
  wall_contact.friction = 0.0; // the servo box is frictionless (as in the tunnel scenario)
  out.walls = coupling::DemWallView::add_interface_walls(sim, nodes, wall_contact);
  coupling::BoxServoSettings ss;
  ss.sigma_x = ss.sigma_y = p;
  ss.max_velocity = 0.05;
  coupling::BoxServo servo(sim, out.walls, nodes, x0, y0, x1, y1, ss);
  for (out.install_steps = 0; out.install_steps < 40000; ++out.install_steps) {
    servo.update();
    sim.step();
    if (out.install_steps > 200 && out.install_steps % 50 == 0 && servo.max_stress_error() < 2e-3 &&
        sim.unbalanced_force_ratio() < 1e-5)
      break;
  }
  const auto box = servo.box();
  set_box(box[0], box[1], box[2], box[3]);
  out.grid = std::make_unique<continuum::ContinuumModel>(
      continuum::make_ring_grid(rs),
      std::vector<continuum::TransverselyIsotropicConstants>{
          continuum::TransverselyIsotropicConstants::isotropic(
              out.young, out.poisson, s.grid_density_factor * out.smeared_density)});
  continuum::ContinuumModel& grid = *out.grid;
  grid.set_mass_mode(continuum::MassMode::dynamic);
  grid.set_in_situ_stress(-p, -p, -2.0 * out.poisson * p);
  for (int n : grid.grid().outer_nodes)
    grid.fix(n, true, true);
  for (std::size_t w : out.walls)
    sim.walls()[w].contact.friction = 0.5;
  for (std::size_t i = 0; i < q.size(); ++i)
    q.vx[i] = q.vy[i] = q.omega[i] = 0.0;
  out.system = std::make_unique<coupling::CoupledSystem>(sim, grid, out.walls);
  const auto eq = out.system->solve(s.target_ratio, s.max_cycles, 500);
  out.eq_cycles = eq.steps, out.eq_ratio = eq.ratio, out.converged = eq.converged;
  return out;
}

inline TunnelElasticResult run_elastic_tunnel(const TunnelElasticSetup& s) {
  using namespace stratum;
  const auto t_start = std::chrono::steady_clock::now();
  TunnelElasticResult out;
  const double R = s.radius, p = s.pressure;
  LatticeSetup ls;
  ls.radius = R, ls.width = ls.height = s.region, ls.grid_x = ls.grid_y = s.grid_size;
  ls.pressure = p, ls.modulus = s.modulus, ls.stiffness_ratio = s.stiffness_ratio;
  ls.density = s.density, ls.n_around = static_cast<int>(4 * s.segments_per_side);
  ls.n_radial = s.n_radial, ls.max_cycles = s.max_cycles;
  CoupledLattice cl = make_coupled_lattice(ls);
  dem::RockSimulation& sim = *cl.sim;
  auto& q = sim.particles();
  coupling::CoupledSystem& system = *cl.system;
  out.n_particles = q.size();
  out.shear_modulus = cl.shear_modulus, out.poisson = cl.poisson;
  const double young = cl.young;
  out.install_steps = cl.install_steps;
  out.eq_cycles = cl.eq_cycles, out.eq_ratio = cl.eq_ratio;
  const bool eq_converged = cl.converged;

  // Excavation: the disks with centres inside r < a lose their contacts and become inert.
  std::vector<double> rx(q.size()), ry(q.size());
  std::vector<char> core(q.size(), 0);
  for (std::size_t i = 0; i < q.size(); ++i) {
    rx[q.id[i]] = q.x[i], ry[q.id[i]] = q.y[i];
    core[i] = std::hypot(q.x[i], q.y[i]) < s.tunnel_radius ? 1 : 0;
    out.n_removed += static_cast<std::size_t>(core[i]);
  }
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
  for (std::size_t i = 0; i < q.size(); ++i)
    if (core[i]) {
      q.set_radius(i, 1e-6);
      q.fixed[i] = 1;
      q.vx[i] = q.vy[i] = q.omega[i] = 0.0;
    }
  sim.request_rebuild();
  const auto fin = system.solve(1e-6, s.max_cycles, 500);
  out.exc_cycles = fin.steps, out.exc_ratio = fin.ratio,
  out.converged = eq_converged && fin.converged;

  const double cell = 2.0 * std::sqrt(3.0) * R * R;
  out.a_eq = std::sqrt(static_cast<double>(out.n_removed) * cell / std::numbers::pi);
  const double a = out.a_eq;

  // Per-disk stress (1/A) sum r (x) f, tension positive, from the last step's FJ forces (the only
  // ball-ball contacts near the tunnel).
  std::vector<double> sxx(q.size(), 0.0), syy(q.size(), 0.0), sxy(q.size(), 0.0);
  {
    const auto& b = sim.batch<dem::FlatJointBatch>();
    const std::size_t bi = dem::RockSimulation::batch_index<dem::FlatJointBatch>();
    for (std::size_t c = 0; c < b.pairs.size(); ++c) {
      const std::uint32_t i1 = b.pairs.i1[c], i2 = b.pairs.i2[c];
      const dem::ContactForce f = sim.contact_force(bi, c);
      const double dx = q.x[i2] - q.x[i1], dy = q.y[i2] - q.y[i1];
      // Contact point mid-way (equal disks): disk 2 has r = -d/2 and force F, disk 1 r = d/2 and
      // -F, both give -(d (x) F)/2.
      const double xx = -0.5 * dx * f.fx, yy = -0.5 * dy * f.fy;
      const double xy = -0.25 * (dx * f.fy + dy * f.fx);
      for (std::uint32_t i : {i1, i2})
        sxx[i] += xx / cell, syy[i] += yy / cell, sxy[i] += xy / cell;
    }
  }
  double ur_sum = 0.0, hoop_sum = 0.0;
  std::size_t n_wall = 0, n_band = 0;
  const double row_h = 0.5 * std::sqrt(3.0) * 2.0 * R;
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (core[i])
      continue;
    const std::size_t id = q.id[i];
    const double r0 = std::hypot(rx[id], ry[id]);
    const double c = rx[id] / r0, sn = ry[id] / r0;
    if (r0 < s.tunnel_radius + row_h) { // the first row of disks at the wall
      const double ur = (q.x[i] - rx[id]) * c + (q.y[i] - ry[id]) * sn;
      ur_sum += ur * r0 / a;
      ++n_wall;
    }
    if (r0 >= s.tunnel_radius + row_h && r0 < s.tunnel_radius + 3.0 * row_h) {
      // Hoop stress of disks of rows 2-3: the wall row has no cell of its own on the free side.
      const double stt = sxx[i] * sn * sn + syy[i] * c * c - 2.0 * sxy[i] * sn * c;
      hoop_sum += (stt + p) * (r0 / a) * (r0 / a) - p;
      ++n_band;
    }
  }
  out.u_wall = ur_sum / static_cast<double>(n_wall);
  out.hoop = hoop_sum / static_cast<double>(n_band);
  out.u_kirsch = -p * a / (2.0 * out.shear_modulus);
  out.hoop_kirsch = -2.0 * p;

  // Grid-only model: circular hole a_eq in the same outer box, same fixed boundary, same moduli.
  continuum::RingGridSpec hs;
  hs.hole_shape = continuum::HoleShape::circle;
  hs.hole_radius = a;
  hs.x_min = hs.y_min = -0.5 * s.grid_size;
  hs.x_max = hs.y_max = 0.5 * s.grid_size;
  hs.n_around = 144, hs.n_radial = 64, hs.grading = 12.0;
  continuum::ContinuumModel only(
      continuum::make_ring_grid(hs),
      {continuum::TransverselyIsotropicConstants::isotropic(young, out.poisson, s.density)});
  only.set_in_situ_stress(-p, -p, -2.0 * out.poisson * p);
  for (int n : only.grid().outer_nodes)
    only.fix(n, true, true);
  continuum::solve_static(only);
  const auto wall = continuum::circular_hole_wall_response(only, 0.0, 0.0);
  double ug = 0.0, hg = 0.0;
  for (std::size_t k = 0; k < wall.radial_displacement.size(); ++k)
    ug += wall.radial_displacement[k], hg += wall.hoop_stress[k];
  out.u_grid = ug / static_cast<double>(wall.radial_displacement.size());
  out.hoop_grid = hg / static_cast<double>(wall.hoop_stress.size());
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::cout << "elastic tunnel: " << out.n_particles << " disks (R = " << R << " m), "
            << out.n_removed << " removed, a_eq = " << a << " m (cut at " << s.tunnel_radius
            << "), G = " << out.shear_modulus / 1e9 << " GPa, nu = " << out.poisson << "\n  servo "
            << out.install_steps << " steps, coupled equilibrium " << out.eq_cycles
            << " cycles (ratio " << out.eq_ratio << "), excavation " << out.exc_cycles
            << " cycles (ratio " << out.exc_ratio << "), " << out.wall_s << " s"
            << "\n  wall u_r: DEM " << out.u_wall * 1e3 << " mm, Kirsch " << out.u_kirsch * 1e3
            << " mm, grid-only " << out.u_grid * 1e3 << " mm"
            << "\n  wall hoop stress: DEM " << out.hoop / 1e6 << " MPa, Kirsch "
            << out.hoop_kirsch / 1e6 << " MPa, grid-only " << out.hoop_grid / 1e6 << " MPa\n";
  return out;
}

} // namespace coupling_test
