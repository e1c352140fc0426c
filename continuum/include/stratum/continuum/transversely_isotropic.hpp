#pragma once
// Transversely isotropic (TI) linear elasticity reduced to plane strain (spec continuum_coupling.md
// §2).
//
// Five constants in the Itasca/Amadei convention (spec §2.1), mapped to the paper's Table 6 names:
//   E   = E0   Young's modulus in the plane of isotropy (bedding) [Pa]
//   E'  = E90  Young's modulus normal to the bedding [Pa]
//   nu  = nu0  Poisson's ratio in the bedding plane under in-plane load [-]
//   nu' = nu90 contraction in the bedding plane under load normal to it: eps_11 = -nu' s33/E' [-]
//   G'  = G90  shear modulus of planes normal to the bedding [Pa]
// and the bedding dip theta [rad], counter-clockwise from +x in the x-y section; the tunnel axis z
// lies in the bedding plane. Local axes: s = (cos theta, sin theta) along the layers, n normal to
// them.
//
// Plane strain (eps_zz = 0, spec §2.3): the in-section local compliance is the Schur complement
//   b11 = (1 - nu^2)/E,  b12 = -nu'(1 + nu)/E',  b22 = (1 - nu'^2 E/E')/E',  b66 = 1/G'
// and s_zz = nu s_ss + (E nu'/E') s_nn (eq. Z). Rotation (spec §2.4): S = T_sig^T S_loc T_sig,
// C = T_eps^T C_loc T_eps with Voigt (xx, yy, xy) and engineering shear strain.
// Admissibility (spec §2.5): E > 0, E' > 0, G' > 0, -1 < nu < 1, 1 - nu - 2 nu'^2 E/E' > 0.
// Tension positive.
#include <array>
#include <string>
#include <vector>

namespace stratum::continuum {

/// 3x3 symmetric matrix in Voigt order (xx, yy, xy), row-major.
using Voigt3 = std::array<double, 9>;

/// The five TI constants and the bedding angle (spec §2.1).
struct TransverselyIsotropicConstants {
  double young_in_plane = 0.0;   ///< E = E0, Young's modulus along the bedding [Pa]
  double young_normal = 0.0;     ///< E' = E90, Young's modulus normal to the bedding [Pa]
  double poisson_in_plane = 0.0; ///< nu = nu0 [-]
  double poisson_normal = 0.0;   ///< nu' = nu90 [-]
  double shear_normal = 0.0;     ///< G' = G90 [Pa]
  double bedding_angle = 0.0;    ///< theta, counter-clockwise from +x [rad]
  double density = 0.0;          ///< rho [kg/m3] (dynamic mode only; may be 0 in static use)

  /// An isotropic material expressed in the same constants (E' = E, nu' = nu, G' = E/(2(1+nu))).
  static TransverselyIsotropicConstants isotropic(double young, double poisson, double density);
  /// Table 6 of the paper (phyllite): E0 28.6, E90 19.4, nu0 0.31, nu90 0.33, G90 6.89 GPa,
  /// rho 2600 kg/m3, at the given bedding angle [rad].
  static TransverselyIsotropicConstants table6(double bedding_angle);
};

/// Throws InvalidParameter naming the failed condition of spec §2.5 (and any non-finite constant).
/// prefix is prepended to the quantity names, e.g. "material." gives "material.young_normal".
void check_admissible(const TransverselyIsotropicConstants& k, const std::string& prefix = "");

/// Warnings (not errors) of spec §2.5: G' far from the Saint-Venant estimate, E/E' > 10.
std::vector<std::string> admissibility_warnings(const TransverselyIsotropicConstants& k);

/// Plane-strain TI elastic law precomputed for one bedding angle (all arrays Voigt xx, yy, xy).
class TransverselyIsotropicElastic {
public:
  /// Validates k (check_admissible) and precomputes the rotated matrices.
  explicit TransverselyIsotropicElastic(const TransverselyIsotropicConstants& k);

  const TransverselyIsotropicConstants& constants() const { return k_; }
  /// Reduced plane-strain compliance in local (s, n) axes (spec §2.3) [1/Pa].
  const Voigt3& local_compliance() const { return b_local_; }
  /// Reduced plane-strain compliance in global axes, b_ij of spec §3.2 [1/Pa].
  const Voigt3& compliance() const { return b_global_; }
  /// Rotated plane-strain stiffness C(theta) of spec §2.4 [Pa]; stress = C strain (engineering).
  const Voigt3& stiffness() const { return c_global_; }
  /// d s_zz / d (s_xx, s_yy, s_xy): eq. (Z) of spec §2.3 expressed in global axes [-].
  const std::array<double, 3>& szz_coefficients() const { return zz_; }
  /// Largest P-wave modulus over directions: max eigenvalue of the acoustic tensor
  /// Gamma_ik = C_ijkl n_j n_l over in-plane n (spec §1.8) [Pa].
  double max_p_wave_modulus() const { return max_p_modulus_; }
  /// Smallest shear-wave modulus over in-plane directions [Pa].
  double min_s_wave_modulus() const { return min_s_modulus_; }

private:
  TransverselyIsotropicConstants k_;
  Voigt3 b_local_{};
  Voigt3 b_global_{};
  Voigt3 c_global_{};
  std::array<double, 3> zz_{};
  double max_p_modulus_ = 0.0;
  double min_s_modulus_ = 0.0;
};

/// Stress transformation T_sig (spec §2.4): sigma_local = T_sig sigma_global.
Voigt3 stress_rotation(double theta);
/// Strain transformation T_eps (engineering shear, spec §2.4): eps_local = T_eps eps_global.
Voigt3 strain_rotation(double theta);
/// Inverse of a 3x3 matrix; throws std::invalid_argument when singular.
Voigt3 invert3(const Voigt3& m);
/// Product a b of two 3x3 matrices.
Voigt3 multiply3(const Voigt3& a, const Voigt3& b);
/// Transpose of a 3x3 matrix.
Voigt3 transpose3(const Voigt3& a);

} // namespace stratum::continuum
