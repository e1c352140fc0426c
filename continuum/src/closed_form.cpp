#include "stratum/continuum/closed_form.hpp"

#include "stratum/continuum/parameter_check.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stratum::continuum {

KirschHole::KirschHole(double radius, double px, double py, double shear_modulus, double poisson)
    : a_(radius), px_(px), py_(py), g_(shear_modulus), nu_(poisson) {
  require_positive("radius", radius);
  require_positive("shear modulus", shear_modulus);
}

std::array<double, 3> KirschHole::polar_stress(double r, double phi) const {
  const double p = 0.5 * (px_ + py_), q = 0.5 * (px_ - py_);
  const double r2 = a_ * a_ / (r * r), r4 = r2 * r2;
  const double c2 = std::cos(2.0 * phi), s2 = std::sin(2.0 * phi);
  return {p * (1.0 - r2) + q * (1.0 - 4.0 * r2 + 3.0 * r4) * c2,
          p * (1.0 + r2) - q * (1.0 + 3.0 * r4) * c2, -q * (1.0 + 2.0 * r2 - 3.0 * r4) * s2};
}

std::array<double, 2> KirschHole::polar_displacement(double r, double phi) const {
  const double r2 = a_ * a_ / (r * r);
  const double f = a_ * a_ / (4.0 * g_ * r);
  const double c2 = std::cos(2.0 * phi), s2 = std::sin(2.0 * phi);
  return {f * ((px_ + py_) + (px_ - py_) * (4.0 * (1.0 - nu_) - r2) * c2),
          -f * (px_ - py_) * (2.0 * (1.0 - 2.0 * nu_) + r2) * s2};
}

HoleFieldPoint KirschHole::at(double x, double y) const {
  const double r = std::hypot(x, y), phi = std::atan2(y, x);
  const auto s = polar_stress(r, phi);
  const auto u = polar_displacement(r, phi);
  const double c = std::cos(phi), sn = std::sin(phi);
  HoleFieldPoint out;
  // Polar (rr, tt, rt) back to Cartesian.
  out.sxx = s[0] * c * c + s[1] * sn * sn - 2.0 * s[2] * sn * c;
  out.syy = s[0] * sn * sn + s[1] * c * c + 2.0 * s[2] * sn * c;
  out.sxy = (s[0] - s[1]) * sn * c + s[2] * (c * c - sn * sn);
  out.ux = u[0] * c - u[1] * sn;
  out.uy = u[0] * sn + u[1] * c;
  return out;
}

LekhnitskiiHole::LekhnitskiiHole(const TransverselyIsotropicElastic& law, double radius, double sx,
                                 double sy, double txy)
    : LekhnitskiiHole(law.compliance(), radius, sx, sy, txy) {}

LekhnitskiiHole::LekhnitskiiHole(const Voigt3& b, double radius, double sx, double sy, double txy)
    : b_(b), a_(radius), sx_(sx), sy_(sy), txy_(txy) {
  require_positive("radius", radius);
  const double b11 = b[0], b12 = b[1], b16 = b[2], b22 = b[4], b26 = b[5], b66 = b[8];
  // Spec §3.2 step 1: b11 mu^4 - 2 b16 mu^3 + (2 b12 + b66) mu^2 - 2 b26 mu + b22 = 0, solved as
  // the eigenvalues of the companion matrix.
  Eigen::Matrix4d comp = Eigen::Matrix4d::Zero();
  const double c3 = -2.0 * b16 / b11, c2 = (2.0 * b12 + b66) / b11, c1 = -2.0 * b26 / b11,
               c0 = b22 / b11;
  comp(0, 0) = -c3;
  comp(0, 1) = -c2;
  comp(0, 2) = -c1;
  comp(0, 3) = -c0;
  comp(1, 0) = comp(2, 1) = comp(3, 2) = 1.0;
  Eigen::EigenSolver<Eigen::Matrix4d> es(comp);
  std::vector<std::complex<double>> up;
  for (int i = 0; i < 4; ++i) {
    const auto m = es.eigenvalues()(i);
    if (m.imag() > 0.0)
      up.push_back(m);
  }
  if (up.size() != 2) {
    // A double root can come out as one root with Im > 0 and a tiny real pair; treat as isotropic.
    up.assign({std::complex<double>(0.0, 1.0), std::complex<double>(0.0, 1.0)});
  }
  std::sort(up.begin(), up.end(), [](const auto& p, const auto& q) { return p.imag() < q.imag(); });
  mu_[0] = up[0];
  mu_[1] = up[1];
  if (std::abs(mu_[0] - mu_[1]) < 1e-6) {
    fallback_ = true;
    // Isotropic plane strain: b11 = (1-nu^2)/E, b12 = -nu(1+nu)/E, b66 = 1/G.
    nu_iso_ = -b12 / (b11 - b12);
    g_iso_ = 1.0 / b66;
    return;
  }
  // Step 3: load coefficients for a = b (circle).
  const std::complex<double> i1(0.0, 1.0);
  const std::complex<double> alpha1 = 0.5 * (-sy * a_ + i1 * txy * a_);
  const std::complex<double> beta1 = 0.5 * (txy * a_ - i1 * sx * a_);
  coef_a_[0] = (beta1 - mu_[1] * alpha1) / (mu_[0] - mu_[1]);
  coef_a_[1] = -(beta1 - mu_[0] * alpha1) / (mu_[0] - mu_[1]);
}

HoleFieldPoint LekhnitskiiHole::at(double x, double y) const {
  if (fallback_) {
    return KirschHole(a_, sx_, sy_, g_iso_, nu_iso_).at(x, y);
  }
  const std::complex<double> i1(0.0, 1.0);
  const double b11 = b_[0], b12 = b_[1], b16 = b_[2], b22 = b_[4], b26 = b_[5];
  std::complex<double> phi[2], dphi[2];
  for (int k = 0; k < 2; ++k) {
    const auto mu = mu_[k];
    const std::complex<double> z = x + mu * y;
    const std::complex<double> denom = a_ - i1 * mu * a_;
    const std::complex<double> root = std::sqrt(z * z - a_ * a_ - mu * mu * a_ * a_);
    // Step 2: pick the branch with |zeta| >= 1 (exterior of the unit circle).
    std::complex<double> zeta = (z + root) / denom;
    std::complex<double> s = root;
    const std::complex<double> zeta2 = (z - root) / denom;
    if (std::abs(zeta2) > std::abs(zeta)) {
      zeta = zeta2;
      s = -root;
    }
    phi[k] = coef_a_[k] / zeta;
    dphi[k] = -coef_a_[k] / (zeta * s);
  }
  HoleFieldPoint out;
  // Step 5: stresses.
  out.sxx = sx_ + 2.0 * std::real(mu_[0] * mu_[0] * dphi[0] + mu_[1] * mu_[1] * dphi[1]);
  out.syy = sy_ + 2.0 * std::real(dphi[0] + dphi[1]);
  out.sxy = txy_ - 2.0 * std::real(mu_[0] * dphi[0] + mu_[1] * dphi[1]);
  // Step 6: perturbation displacements.
  std::complex<double> p[2], q[2];
  for (int k = 0; k < 2; ++k) {
    p[k] = b11 * mu_[k] * mu_[k] + b12 - b16 * mu_[k];
    q[k] = b12 * mu_[k] + b22 / mu_[k] - b26;
  }
  out.ux = 2.0 * std::real(p[0] * phi[0] + p[1] * phi[1]);
  out.uy = 2.0 * std::real(q[0] * phi[0] + q[1] * phi[1]);
  return out;
}

double LekhnitskiiHole::wall_hoop_stress(double phi) const {
  // Evaluate just outside the wall: on r = a the branch choice is ambiguous only at |zeta| = 1.
  const double r = a_ * (1.0 + 1e-12);
  const auto f = at(r * std::cos(phi), r * std::sin(phi));
  const double c = std::cos(phi), s = std::sin(phi);
  return f.sxx * s * s + f.syy * c * c - 2.0 * f.sxy * s * c;
}

double LekhnitskiiHole::wall_radial_displacement(double phi) const {
  const double r = a_ * (1.0 + 1e-12);
  const auto f = at(r * std::cos(phi), r * std::sin(phi));
  return f.ux * std::cos(phi) + f.uy * std::sin(phi);
}

} // namespace stratum::continuum
