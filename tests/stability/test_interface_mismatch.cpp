// ctest-labels: stability
// Issue 9 hard case 6 (spec continuum_coupling.md §4.4, §4.5 item 1, §7 item 5): interface mass
// and stiffness mismatch of 100x between particles and grid nodes: stable, with the reflection
// measured.
//
// Model: the coupling tests' hex-lattice block (here R = 5 cm, 27 x 26 rows ≈ 690 disks, linear
// contacts E* = 10 GPa, κ* = 2.5) pre-stressed to 1 MPa and coupled to a ring grid. The grid is
// "matched" when its plane-strain P modulus and density equal the lattice's (spec dem.md §10.4:
// λ = (√3/4)(K_n − K_s), μ = (√3/4)(K_n + K_s), ρ_A = ρ π/(2√3); isotropic grid with the same λ,
// μ: ν = λ/(2(λ + μ)) = 0.15, E = 2μ(1 + ν) = 13.9 GPa, ρ = 2358 kg/m³). The mismatched grids
// have 100x or 1/100 the density (node mass / particle mass ≈ 100 or 0.01) or 100x or 1/100 the
// modulus (node stiffness / contact stiffness ≈ 100 or 0.01).
//
// Reflection: after the damped coupled equilibrium, both sides undamped (α = 0), a plane P pulse
// is launched: v_x = v0 exp(−((x − x_c)/w)²) through the block's centre (w = 6R: three
// particle diameters, long enough that the lattice's dispersion leaves little wake). It splits into
// two pulses that run to the left and right sides. The kinetic energy of the particles averaged
// over a window while both pulses travel freely (before either reaches a side) is the incident
// measure K_inc; averaged over a window after the pulses have met the interface and before the
// transmitted waves can return from the grid's outer boundary, it is R_E K_inc. A plane wave meets
// an impedance jump Z_DEM → Z_grid with the energy reflection R_E = ((Z_DEM − Z_grid)/(Z_DEM +
// Z_grid))² (1D elastic waves); Z = sqrt(M ρ). 100x in mass or stiffness is a factor 10 in Z,
// R_E = (9/11)² = 0.67 in both directions.
#include "coupled_util.hpp"
#include "stability_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

using namespace stratum;
using namespace stability_test;

namespace {

constexpr double kRadius = 0.05, kModulus = 10e9, kKappa = 2.5, kRho = 2600.0;

struct Lattice {
  double lambda, mu, rho_a;
  double p_modulus() const { return lambda + 2.0 * mu; }
  double impedance() const { return std::sqrt(p_modulus() * rho_a); }
};

Lattice lattice() {
  const double kn = kModulus, ks = kModulus / kKappa; // equal disks: K_n = E* (§2.1)
  return {std::sqrt(3.0) / 4.0 * (kn - ks), std::sqrt(3.0) / 4.0 * (kn + ks),
          kRho * std::numbers::pi / (2.0 * std::sqrt(3.0))};
}

struct Reflection {
  double r_measured = 0.0, r_theory = 0.0;
  double node_to_particle_mass = 0.0, node_to_contact_stiffness = 0.0;
  double max_energy_ratio = 0.0; ///< max (DEM + grid kinetic) / E_pulse
  double dt = 0.0;
  bool converged = false;
};

Reflection measure(double density_factor, double modulus_factor) {
  coupling_test::BlockSetup s;
  s.radius = kRadius;
  s.n_x = 27, s.n_y = 26; // ≈ 2.7 m x 2.3 m, as the default block
  s.modulus = kModulus;
  s.sigma_x = s.sigma_y = 1e6;
  s.n_around = 40;
  s.density = kRho;
  coupling_test::CoupledBlock cb(s);
  cb.install();
  REQUIRE(cb.servo_error < 0.01); // spec §5.2 installation target
  const Lattice L = lattice();
  const double nu = L.lambda / (2.0 * (L.lambda + L.mu));
  const double young = 2.0 * L.mu * (1.0 + nu) * modulus_factor;
  const double rho = L.rho_a * density_factor;
  GridChoice gc;
  gc.materials = {continuum::TransverselyIsotropicConstants::isotropic(young, nu, rho)};
  // A grid 10x faster than the lattice (light or stiff nodes) gets a ring 10x thicker, so that
  // the transmitted wave cannot come back from the fixed outer boundary within the measurement
  // (its wavelength, 10x longer too, is still resolved by the coarser outer zones).
  const double c_ratio = std::sqrt(modulus_factor / density_factor);
  if (c_ratio > 2.0) {
    gc.outer_scale = 10.0;
    gc.n_radial = 12;
    gc.grading = 8.0;
  }
  couple_with(cb, gc);
  Reflection r;
  const auto rep = cb.system->solve(1e-5, 40000, 100);
  r.converged = rep.converged;
  // The mismatch as the interface sees it: mean interface node mass and Gershgorin stiffness
  // (spec §1.8) against a particle's mass and a particle-segment contact's k_n + k_s = 2E*(1 +
  // 1/κ).
  double mn = 0.0, kn = 0.0;
  const auto& inner = cb.grid->grid().inner_nodes;
  for (int n : inner) {
    mn += cb.grid->nodal_mass(n) / double(inner.size());
    kn += cb.grid->gershgorin_stiffness(n) / double(inner.size());
  }
  const auto& p = cb.dem.particles();
  r.node_to_particle_mass = mn / p.mass[0];
  r.node_to_contact_stiffness = kn / (2.0 * kModulus * (1.0 + 1.0 / kKappa));
  const double z_grid = std::sqrt(young * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu)) * rho);
  const double z_dem = L.impedance();
  r.r_theory = std::pow((z_dem - z_grid) / (z_dem + z_grid), 2);

  cb.dem.settings().local_damping = 0.0;
  cb.grid->set_local_damping(0.0);
  auto& q = cb.dem.particles();
  const double xc = 0.5 * (cb.x_min + cb.x_max), w = 6.0 * kRadius, v0 = 0.01;
  double e_pulse = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    q.vx[i] = v0 * std::exp(-std::pow((q.x[i] - xc) / w, 2));
    q.vy[i] = q.omega[i] = 0.0;
    e_pulse += 0.5 * q.mass[i] * q.vx[i] * q.vx[i];
  }
  // Travel times: the lattice P speed, the pulse's half-length (2w), the half-width of the block
  // and the ring's thickness beyond the left/right sides.
  const double c_dem = std::sqrt(L.p_modulus() / L.rho_a);
  const double c_grid = z_grid / rho;
  const double half = 0.5 * (cb.x_max - cb.x_min);
  const double t_hit = (half - 2.0 * w) / c_dem;  // front of a pulse reaches a side
  const double t_gone = (half + 2.0 * w) / c_dem; // its tail has left the side
  double ring = 0.0;
  for (int n : cb.grid->grid().outer_nodes)
    ring = std::max(ring, cb.grid->node_x(n) - cb.x_max);
  const double t_back = t_hit + 2.0 * ring / c_grid; // transmitted front back from the outer box
  const double a0 = 0.2 * t_hit, a1 = 0.8 * t_hit;   // incident window
  const double b1 = std::min(t_back, t_gone + 2.0 * t_hit);
  const double b0 = t_gone + 0.1 * (b1 - t_gone); // reflected window
  double t = 0.0, ka = 0.0, kb = 0.0;
  int na = 0, nb = 0;
  while (t < b1) {
    cb.system->cycle(1);
    t += cb.system->timestep();
    const double k_dem = cb.dem.energy().kinetic;
    r.max_energy_ratio =
        std::max(r.max_energy_ratio, (k_dem + cb.grid->kinetic_energy()) / e_pulse);
    if (t >= a0 && t <= a1)
      ka += k_dem, ++na;
    if (t >= b0 && t <= b1)
      kb += k_dem, ++nb;
  }
  REQUIRE(na > 5);
  REQUIRE(nb > 5);
  r.r_measured = (kb / nb) / (ka / na);
  r.dt = cb.system->timestep();
  CHECK(all_finite(q));
  return r;
}

} // namespace

TEST_CASE("interface mismatch 100x in mass and stiffness: stable, reflection measured") {
  struct Variant {
    const char* name;
    double density, modulus;
  };
  const Variant variants[] = {{"matched", 1.0, 1.0},
                              {"grid nodes 100x heavier", 100.0, 1.0},
                              {"grid nodes 100x lighter", 0.01, 1.0},
                              {"grid 100x stiffer", 1.0, 100.0},
                              {"grid 100x softer", 1.0, 0.01}};
  double r_matched = 0.0;
  for (const Variant& v : variants) {
    const Reflection r = measure(v.density, v.modulus);
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "%s: node/particle mass %.3g, node/contact stiffness %.3g, dt %.3e s, "
                  "equilibrium %s; energy reflection measured %.3f, 1D theory %.3f; max kinetic "
                  "/ E_pulse %.3f",
                  v.name, r.node_to_particle_mass, r.node_to_contact_stiffness, r.dt,
                  r.converged ? "reached" : "NOT reached", r.r_measured, r.r_theory,
                  r.max_energy_ratio);
    MESSAGE(buf);
    CHECK(r.converged);
    // Stability: the kinetic energy of particles and grid never exceeds the pulse energy (it is at
    // most the whole mechanical energy given, up to leapfrog's half-step factor, ≤ 1.5 at the DEM
    // dt that governs here; spec §1.4 and test_dem_stiffness_range).
    CHECK(r.max_energy_ratio < 1.5);
    if (v.density == 1.0 && v.modulus == 1.0) {
      r_matched = r.r_measured;
      // Matched impedance: only the boundary layer reflects (wall contacts 2E* against the
      // lattice's E*, the segment discretisation, spec §4.5 item 2): well below the 0.67 of a
      // 10x impedance jump.
      CHECK(r.r_measured < 0.3);
    } else {
      // A 10x impedance jump either way: the 1D value 0.67 within −0.1 (measured 0.58 for the
      // light grid: the kinetic-energy measure of a dispersive lattice pulse) and up to total
      // reflection (+0.05 noise): the particle-segment contact layer is an extra spring between
      // lattice and grid that reflects on its own against a stiff grid (measured 1.0), and a grid
      // whose zones do not resolve the transmitted wavelength (the slow grids: c/10, λ ≈ 6 cm
      // against 13 cm zones) responds as a stiffer, heavier boundary (measured 0.84–0.89).
      CHECK(r.r_measured > r.r_theory - 0.1);
      CHECK(r.r_measured < 1.05);
      CHECK(r.r_measured > r_matched);
    }
  }
}
