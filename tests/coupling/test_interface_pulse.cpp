// ctest-labels: verification integration
// A compressive pulse crossing the DEM/grid interface (issue 6 verification item 4; spec
// continuum_coupling.md §4.5 item 4, §7 case 5b): the reflection coefficient measured in the
// particles against the impedance ratio Z_grid / Z_DEM.
//
// Set-up (tunnel_elastic_fixture.hpp make_coupled_lattice): a 12 m x 4 m bonded hex lattice
// (R = 5 cm, ~5,300 disks, rows along x) pre-stressed to 10 MPa and coupled to a ring grid with the
// lattice's own moduli (P-wave modulus M = lambda_2D + 2 mu_2D = C11 of the plane-strain grid); the
// grid density is the lattice's smeared density rho pi R^2 / A times f = 1/4, 1, 4, so that
// Z_grid / Z_DEM = sqrt(f) = 1/2, 1, 2 and the plane-wave stress reflection coefficient is
// R = (Z_grid - Z_DEM) / (Z_grid + Z_DEM) = -1/3, 0, 1/3. Damping is switched off and a
// half-sine velocity band (width 0.8 m, across the whole block) is given to the disks at the
// centre: it splits into two plane waves of half its amplitude. A probe (the mean velocity of the
// disks 1 m from the centre, within 1.3 m of the axis) sees the outgoing wave at 0.19 ms and its
// reflection from the interface 2 m from the centre at 0.56 ms, before the waves diffracted at the
// block's ends (0.88 ms) or the opposite wave (0.93 ms) arrive (c = 5,360 m/s). R = -(reflected
// peak velocity)/(incident peak velocity) (a stress wave's velocity reflects with the opposite
// sign). The pulse runs along y onto the lattice's flat side; one run along x (the zig-zag side)
// is reported. The probe histories go to interface_pulse.csv (plot:
// tools/plot/plot_interface_pulse.py).
#include "tunnel_elastic_fixture.hpp"

#include <doctest/doctest.h>

#include <fstream>
#include <vector>

using namespace coupling_test;

namespace {
struct PulseResult {
  double ratio, incident, reflected, measured, expected, plane_wave;
};

// axis 0: the pulse runs along x and meets the zig-zag side of the lattice (rows along x: every
// other row ends half a disk short of the interface); axis 1: along y, meeting the flat side
// (every disk of the top row touches the interface).
PulseResult run_pulse(double f, int axis, std::ofstream& csv) {
  LatticeSetup s;
  const double along = 4.0, across = 12.0;
  s.radius = 0.05, s.pressure = 10e6, s.n_radial = 30, s.grading = 3.0, s.n_around = 160;
  s.width = axis == 0 ? along : across, s.height = axis == 0 ? across : along;
  s.grid_x = axis == 0 ? 12.0 : 20.0, s.grid_y = axis == 0 ? 20.0 : 12.0;
  s.grid_density_factor = f, s.target_ratio = 1e-5;
  CoupledLattice cl = make_coupled_lattice(s);
  REQUIRE(cl.converged);
  auto& sim = *cl.sim;
  auto& q = sim.particles();
  sim.settings().local_damping = 0.0;
  cl.grid->set_local_damping(0.0);
  const double c = std::sqrt(cl.p_wave_modulus / cl.smeared_density);
  const double z_dem = cl.smeared_density * c;
  const double z_grid = std::sqrt(f * cl.smeared_density * cl.p_wave_modulus);
  PulseResult r{};
  r.ratio = z_grid / z_dem;
  r.expected = (z_grid - z_dem) / (z_grid + z_dem);
  // 2 MPa initial band -> two waves of 1 MPa (a tenth of the pre-stress: every contact stays
  // compressed, the response is linear).
  const double w = 0.8, v0 = 2.0 * 1e6 / z_dem;
  r.plane_wave = 0.5 * v0;
  std::vector<std::uint32_t> probe;
  auto pos = [&](std::size_t i) { return axis == 0 ? q.x[i] : q.y[i]; };
  auto lateral = [&](std::size_t i) { return axis == 0 ? q.y[i] : q.x[i]; };
  for (std::size_t i = 0; i < q.size(); ++i) {
    q.vx[i] = q.vy[i] = q.omega[i] = 0.0;
    if (std::abs(pos(i)) < 0.5 * w)
      (axis == 0 ? q.vx[i] : q.vy[i]) = v0 * std::cos(std::numbers::pi * pos(i) / w);
    if (std::abs(pos(i) - 1.0) < 0.1 && std::abs(lateral(i)) < 1.3)
      probe.push_back(q.id[i]);
  }
  const double t0 = sim.time();
  while (sim.time() - t0 < 0.85e-3) {
    cl.system->cycle(1);
    const double t = sim.time() - t0;
    double v = 0.0;
    for (std::uint32_t id : probe) {
      const std::size_t i = q.index_of(id);
      v += axis == 0 ? q.vx[i] : q.vy[i];
    }
    v /= static_cast<double>(probe.size());
    csv << axis << "," << r.ratio << "," << t << "," << v << "\n";
    if (t < 0.40e-3 && std::abs(v) > std::abs(r.incident))
      r.incident = v;
    if (t > 0.45e-3 && std::abs(v) > std::abs(r.reflected))
      r.reflected = v;
  }
  r.measured = -r.reflected / r.incident;
  std::cout << "pulse (" << (axis == 0 ? "x, zig-zag side" : "y, flat side")
            << "): Z_grid/Z_DEM = " << r.ratio << " (c_DEM = " << c
            << " m/s, dt = " << cl.system->timestep() << " s, " << q.size() << " disks): incident "
            << r.incident << " m/s (plane wave " << r.plane_wave << "), reflected " << r.reflected
            << " m/s, R measured " << r.measured << ", expected " << r.expected << "\n";
  return r;
}
} // namespace

TEST_CASE("pulse across the interface: reflection coefficient vs impedance ratio") {
  std::ofstream csv("interface_pulse.csv");
  csv << "# probe mean velocity along the pulse [m/s], 1 m from the centre, vs time [s]\n"
         "axis,impedance_ratio,time_s,velocity_m_s\n";
  for (double f : {0.25, 1.0, 4.0}) {
    const PulseResult r = run_pulse(f, 1, csv);
    // The incident wave keeps its plane-wave amplitude within 15 % (lattice dispersion of a pulse
    // 16 disks wide over 1 m, and the probe's 0.2 m averaging width; measured 1 %).
    CHECK(r.incident == doctest::Approx(r.plane_wave).epsilon(0.15));
    // Within 0.1 of the plane-wave coefficient: less than a third of the smallest non-zero
    // expected value (1/3), so the sign and the trend with the impedance ratio are asserted; the
    // rest is the interface's own reflection (the particle-wall contact skin, spec §4.5 items
    // 1-2: measured -0.05 at matched impedance) and dispersion.
    CHECK(std::abs(r.measured - r.expected) < 0.1);
  }
  // The zig-zag side of the lattice (every other row half a disk short of the interface) reflects
  // more at matched impedance (measured +0.18: a stiffer, heavier skin, spec §4.5 item 2). Reported
  // and bounded so that a regression of the interface shows; the flat side is the asserted case.
  const PulseResult z = run_pulse(1.0, 0, csv);
  CHECK(std::abs(z.measured) < 0.25);
}
