// ctest-labels: verification
// Hexagonal lattice bonded with flat joints (λ = 1) vs the linear model (issue 3 test 3; spec
// dem.md §10.4). Equal touching disks on a triangular lattice, homogeneous strain, no particle
// rotation (by symmetry). The stress of the periodic lattice is σ = (1/A_cell) ½ Σ_6 F⊗l per
// particle, with the contact forces from the real kernels (FlatJointModel::update,
// linear_contact_force). Closed form: E = 2√3 K_n (K_n + K_s)/(3K_n + K_s), ν = (K_n − K_s)/(3K_n +
// K_s) (plane, per unit thickness).
#include "stratum/dem/models/flat_joint.hpp"
#include "stratum/dem/models/linear.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

using namespace stratum::dem;

namespace {

constexpr double radius = 0.27e-3;
constexpr double estar = 30e9; // [P] Table 2
constexpr double kappa = 2.5;
constexpr double dt = 1e-7;

struct Moduli {
  double lambda, mu;
};

// σ of the lattice under the affine strain (exx, eyy, exy) applied in one step from the touching
// reference state, for one model. `fj` selects the flat joint, else the linear model.
void lattice_stress(bool fj, double exx, double eyy, double exy, double& sxx, double& syy,
                    double& sxy) {
  const double a = 2.0 * radius;
  sxx = syy = sxy = 0.0;
  FlatJointParameters fp;
  fp.radius_multiplier = 1.0;
  FlatJointModel m(fp);
  const LinearModel lin{estar, kappa, 0.5};
  std::vector<BondBreak> br;
  for (int k = 0; k < 6; ++k) {
    const double ang = k * std::numbers::pi / 3.0;
    const double lx0 = a * std::cos(ang), ly0 = a * std::sin(ang);
    // Particle 1 at the origin, neighbour 2 at l0 + ε l0 (affine), velocity = displacement/dt.
    const double ux = exx * lx0 + exy * ly0, uy = exy * lx0 + eyy * ly0;
    PairKinematics k0{0.0, 0.0, 0.0, 0.0, 0.0, radius, lx0, ly0, 0.0, 0.0, 0.0, radius};
    PairKinematics k1 = k0;
    k1.x2 += ux;
    k1.y2 += uy;
    k1.vx2 = ux / dt;
    k1.vy2 = uy / dt;
    ContactForce f;
    if (fj) {
      const std::size_t c = m.add_contact(k0, FlatJointType::bonded, 1e12, 1e12);
      f = m.update(c, k1, dt, br);
    } else {
      double fs = 0.0, strain = 0.0, friction = 0.0;
      const double kn = lin.normal_stiffness(radius, radius);
      f = linear_contact_force(k1, kn, kn / kappa, kappa / kn, 1e6, dt, fs, false, strain,
                               friction);
    }
    const double lx = lx0 + ux, ly = ly0 + uy;
    // Each contact is shared by two particles: ½ per particle; F is the force on the neighbour.
    sxx += 0.5 * f.fx * lx;
    syy += 0.5 * f.fy * ly;
    sxy += 0.5 * f.fx * ly;
  }
  const double cell = 2.0 * std::sqrt(3.0) * radius * radius; // area per particle
  sxx /= cell;
  syy /= cell;
  sxy /= cell;
  CHECK(br.empty());
}

Moduli measure(bool fj) {
  const double eps = -1e-6; // compressive: every lattice contact stays closed for the linear model
  double sxx, syy, sxy;
  lattice_stress(fj, eps, 0.0, 0.0, sxx, syy, sxy);
  // Uniaxial strain ε_xx = ε: with compression-positive stress σ = −C ε, so C11 = −σ_xx/ε = λ + 2μ
  // and C12 = −σ_yy/ε = λ.
  const double c11 = -sxx / eps, c12 = -syy / eps;
  return {c12, 0.5 * (c11 - c12)};
}

} // namespace

TEST_CASE("flat_joint lattice: E and nu of a bonded hexagonal lattice match the linear model") {
  const Moduli f = measure(true), l = measure(false);
  auto young = [](const Moduli& m) {
    return 4.0 * m.mu * (m.lambda + m.mu) / (m.lambda + 2.0 * m.mu);
  };
  auto poisson = [](const Moduli& m) { return m.lambda / (m.lambda + 2.0 * m.mu); };
  const double kn = estar, ks = estar / kappa; // K_n = k_n 2R̄ = E* for λ = 1 (spec §3.3)
  const double e_exact = 2.0 * std::sqrt(3.0) * kn * (kn + ks) / (3.0 * kn + ks);
  const double nu_exact = (kn - ks) / (3.0 * kn + ks);
  const double e_fj = young(f), e_lin = young(l), nu_fj = poisson(f), nu_lin = poisson(l);
  std::printf("hex lattice: E_FJ %.6g, E_linear %.6g, E_exact %.6g Pa (E/E* = %.4f); nu_FJ %.5f, "
              "nu_linear %.5f, nu_exact %.5f\n",
              e_fj, e_lin, e_exact, e_fj / estar, nu_fj, nu_lin, nu_exact);
  std::printf(
      "hex lattice: |E_FJ/E_lin - 1| = %.2e, |nu_FJ/nu_lin - 1| = %.2e, |E_FJ/E_exact - 1| = "
      "%.2e\n",
      std::abs(e_fj / e_lin - 1.0), std::abs(nu_fj / nu_lin - 1.0), std::abs(e_fj / e_exact - 1.0));
  // Issue test 3: ±1 %. The affine closed form holds to O(ε) = 1e-6 (the strained geometry of the
  // step), so any deviation beyond that is a stiffness-convention error: e.g. k_n = E*/(2R̄) per
  // area with the wrong length, or a missing shear term, would be off by > 10 %.
  CHECK(std::abs(e_fj / e_lin - 1.0) < 1e-2);
  CHECK(std::abs(nu_fj / nu_lin - 1.0) < 1e-2);
  CHECK(std::abs(e_fj / e_exact - 1.0) < 1e-2);
  CHECK(std::abs(nu_fj / nu_exact - 1.0) < 1e-2);
  CHECK(e_fj / estar == doctest::Approx(1.4264).epsilon(1e-3)); // spec §10.4: E/E* = 1.4264
  CHECK(nu_fj == doctest::Approx(0.1765).epsilon(1e-3));        // spec §10.4: ν = 0.1765
}

TEST_CASE("flat_joint lattice: shear modulus from simple shear matches mu = (sqrt3/4)(Kn + Ks)") {
  const double eps = 1e-6;
  double sxx, syy, sxy;
  lattice_stress(true, 0.0, 0.0, eps, sxx, syy, sxy);
  const double mu_measured = -sxy / (2.0 * eps);
  const double mu_exact = std::sqrt(3.0) / 4.0 * (estar + estar / kappa);
  std::printf("hex lattice shear: mu %.6g vs %.6g Pa, rel. error %.2e\n", mu_measured, mu_exact,
              std::abs(mu_measured / mu_exact - 1.0));
  // The bonded FJ carries the tension of half the contacts under shear (the linear model cannot):
  // the affine μ of spec §10.4 holds for the FJ to O(ε).
  CHECK(std::abs(mu_measured / mu_exact - 1.0) < 1e-3);
}
