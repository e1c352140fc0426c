// ctest-labels: verification
// Hexagonal lattice of equal disks under a small affine strain (issue 2 verification test 5,
// spec dem.md §10.4): E = 2 sqrt(3) Kn (Kn + Ks) / (3 Kn + Ks), nu = (Kn - Ks) / (3 Kn + Ks).
#include "stratum/dem/simulation.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace stratum::dem;

namespace {
struct Moduli {
  double E, nu;
};

// Builds a 41 x 41 patch of touching disks (spacing 2R), imposes the affine strain
// (exx, eyy) through positions and velocities v = eps x / dt (so the incremental shear springs
// see the affine tangential displacement in one force evaluation), and measures the stress in
// an interior rectangle of whole lattice cells. Returns (sigma_xx, sigma_yy) [Pa].
void strained_stress(double kappa, double exx, double eyy, double& sxx, double& syy) {
  const double r = 0.25e-3, estar = 30e9, dt = 1e-8;
  LinearSimulation sim;
  sim.linear_model().effective_modulus = estar;
  sim.linear_model().stiffness_ratio = kappa;
  sim.linear_model().friction = 1e6; // elastic: no slip
  sim.settings().timestep = dt;
  sim.settings().skin = 0.1 * r;
  auto& p = sim.particles();
  const int n = 41;
  const double h = std::sqrt(3.0) * r; // row spacing
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x0 = 2.0 * r * i + (j % 2 ? r : 0.0), y0 = h * j;
      const std::uint32_t id = p.add(x0 * (1.0 + exx), y0 * (1.0 + eyy), r, 2800.0);
      p.vx[id] = exx * x0 / dt;
      p.vy[id] = eyy * y0 / dt;
    }
  sim.compute_forces();
  // 10 x 5 unit cells (2R x 2 sqrt(3) R, 2 disks, 6 contacts each) away from the patch edge,
  // offset from every contact point, mapped by the same strain.
  const double x0 = (10.0 + 0.37) * 2.0 * r, y0 = (10.0 + 0.29) * 2.0 * h;
  const double x1 = x0 + 10 * 2.0 * r, y1 = y0 + 5 * 2.0 * h;
  const Stress2D s = sim.measure_stress(
      StressRegion::rectangle(x0 * (1 + exx), y0 * (1 + eyy), x1 * (1 + exx), y1 * (1 + eyy)));
  sxx = s.xx;
  syy = s.yy;
}

Moduli measure(double kappa) {
  const double e = 1e-5; // uniaxial compressive strain along x
  double sxx, syy;
  strained_stress(kappa, -e, 0.0, sxx, syy);
  // Uniaxial strain: sigma_xx = (lambda + 2 mu) e, sigma_yy = lambda e (compression positive).
  const double nu = syy / sxx;
  return Moduli{sxx / e * (1.0 - nu * nu), nu};
}
} // namespace

TEST_CASE("hexagonal lattice: E and nu within 1 % (issue 2 test 5)") {
  for (double kappa : {2.5, 1.0, 1e6}) {
    const double kn = 30e9, ks = kn / kappa; // equal radii: K_n = E* (§10.4)
    const double e_exact = 2.0 * std::sqrt(3.0) * kn * (kn + ks) / (3.0 * kn + ks);
    const double nu_exact = (kn - ks) / (3.0 * kn + ks);
    const Moduli m = measure(kappa);
    const double err_e = std::abs(m.E / e_exact - 1.0);
    const double err_nu = kappa == 1.0 ? std::abs(m.nu) : std::abs(m.nu / nu_exact - 1.0);
    MESSAGE("kappa* = " << kappa << ": E = " << m.E / 1e9 << " GPa (exact " << e_exact / 1e9
                        << "), error " << err_e << "; nu = " << m.nu << " (exact " << nu_exact
                        << "), error " << err_nu);
    CHECK(err_e < 0.01); // issue 2: within 1 %
    // kappa* = 1: nu = 0 exactly, so the absolute error is checked (1e-2 as for the others).
    CHECK(err_nu < 0.01);
  }
}

TEST_CASE("hexagonal lattice: isotropy (strain along y gives the same moduli)") {
  double sxx, syy;
  strained_stress(2.5, 0.0, -1e-5, sxx, syy);
  const double nu = sxx / syy, E = syy / 1e-5 * (1.0 - nu * nu);
  const double kn = 30e9, ks = kn / 2.5;
  CHECK(E / (2.0 * std::sqrt(3.0) * kn * (kn + ks) / (3.0 * kn + ks)) ==
        doctest::Approx(1.0).epsilon(0.01)); // same 1 % as above
  CHECK(nu / ((kn - ks) / (3.0 * kn + ks)) == doctest::Approx(1.0).epsilon(0.01));
}
