#pragma once
// Closed-form solutions for a circular hole in an infinite plate under remote stress (spec §3.1,
// §3.2), plane strain, tension positive, polar angle from +x. Displacements are the excavation-
// induced part (total minus the uniform pre-excavation field), which is what a grid initialised
// with the in-situ stress reports.
#include "stratum/continuum/transversely_isotropic.hpp"

#include <array>
#include <complex>

namespace stratum::continuum {

/// Stress (xx, yy, xy) [Pa] and displacement (ux, uy) [m] at a point.
struct HoleFieldPoint {
  double sxx = 0, syy = 0, sxy = 0;
  double ux = 0, uy = 0;
};

/// Kirsch (spec §3.1): isotropic plate, hole radius a, remote (px, py, 0) [Pa], shear modulus G
/// [Pa], Poisson's ratio nu (plane strain). Valid for r >= a.
class KirschHole {
public:
  KirschHole(double radius, double px, double py, double shear_modulus, double poisson);
  /// Polar components at (r, phi): (s_rr, s_tt, s_rt) [Pa].
  std::array<double, 3> polar_stress(double r, double phi) const;
  /// Polar displacement (u_r, u_t) [m].
  std::array<double, 2> polar_displacement(double r, double phi) const;
  HoleFieldPoint at(double x, double y) const;

private:
  double a_, px_, py_, g_, nu_;
};

/// Lekhnitskii (spec §3.2): circular hole of radius a in an infinite anisotropic plate with the
/// global reduced plane-strain compliance b (Voigt xx, yy, xy) [1/Pa] under remote (sx, sy, txy)
/// [Pa]. Falls back to Kirsch when |mu1 - mu2| < 1e-6 (isotropic limit, spec §3.2 degeneracy).
class LekhnitskiiHole {
public:
  LekhnitskiiHole(const Voigt3& compliance, double radius, double sx, double sy, double txy);
  LekhnitskiiHole(const TransverselyIsotropicElastic& law, double radius, double sx, double sy,
                  double txy = 0.0);
  HoleFieldPoint at(double x, double y) const;
  /// Wall values at polar angle phi: hoop stress [Pa] and radial displacement [m].
  double wall_hoop_stress(double phi) const;
  double wall_radial_displacement(double phi) const;
  /// The characteristic roots with Im > 0 (spec §3.2 step 1).
  std::complex<double> mu1() const { return mu_[0]; }
  std::complex<double> mu2() const { return mu_[1]; }
  bool isotropic_fallback() const { return fallback_; }

private:
  Voigt3 b_{};
  double a_, sx_, sy_, txy_;
  std::complex<double> mu_[2];
  std::complex<double> coef_a_[2];
  bool fallback_ = false;
  double g_iso_ = 0, nu_iso_ = 0;
};

} // namespace stratum::continuum
