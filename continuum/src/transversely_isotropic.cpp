#include "stratum/continuum/transversely_isotropic.hpp"

#include "stratum/continuum/parameter_check.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace stratum::continuum {

TransverselyIsotropicConstants
TransverselyIsotropicConstants::isotropic(double young, double poisson, double density) {
  TransverselyIsotropicConstants k;
  k.young_in_plane = young;
  k.young_normal = young;
  k.poisson_in_plane = poisson;
  k.poisson_normal = poisson;
  k.shear_normal = young / (2.0 * (1.0 + poisson));
  k.bedding_angle = 0.0;
  k.density = density;
  return k;
}

TransverselyIsotropicConstants TransverselyIsotropicConstants::table6(double bedding_angle) {
  // Values: shared/data/table6_grid.csv; mapping E = E0, E' = E90, nu = nu0, nu' = nu90 (spec
  // §2.1).
  TransverselyIsotropicConstants k;
  k.young_in_plane = 28.6e9;
  k.young_normal = 19.4e9;
  k.poisson_in_plane = 0.31;
  k.poisson_normal = 0.33;
  k.shear_normal = 6.89e9;
  k.bedding_angle = bedding_angle;
  k.density = 2600.0;
  return k;
}

void check_admissible(const TransverselyIsotropicConstants& k, const std::string& prefix) {
  require_positive(prefix + "young_in_plane (E0)", k.young_in_plane); // §2.5 (1)
  require_positive(prefix + "young_normal (E90)", k.young_normal);    // §2.5 (2)
  require_positive(prefix + "shear_normal (G90)", k.shear_normal);    // §2.5 (3)
  require_finite(prefix + "poisson_in_plane (nu0)", k.poisson_in_plane);
  require_finite(prefix + "poisson_normal (nu90)", k.poisson_normal);
  require_finite(prefix + "bedding_angle", k.bedding_angle);
  require_non_negative(prefix + "density", k.density);
  if (!(k.poisson_in_plane > -1.0 && k.poisson_in_plane < 1.0)) { // §2.5 (4)
    throw InvalidParameter(prefix + "poisson_in_plane (nu0)", k.poisson_in_plane,
                           "condition -1 < nu0 < 1 fails (spec §2.5 (4)): the compliance is not "
                           "positive definite");
  }
  const double ratio = k.young_in_plane / k.young_normal;
  const double cond5 = 1.0 - k.poisson_in_plane - 2.0 * k.poisson_normal * k.poisson_normal * ratio;
  if (!(cond5 > 0.0)) { // §2.5 (5)
    std::ostringstream os;
    os.precision(6);
    os << "condition 1 - nu0 - 2 nu90^2 E0/E90 > 0 fails (spec §2.5 (5)): it is " << cond5
       << "; |nu90| must be < sqrt((1 - nu0) E90/(2 E0)) = "
       << std::sqrt(std::fmax(0.0, (1.0 - k.poisson_in_plane) / (2.0 * ratio)));
    throw InvalidParameter(prefix + "poisson_normal (nu90)", k.poisson_normal, os.str());
  }
}

std::vector<std::string> admissibility_warnings(const TransverselyIsotropicConstants& k) {
  std::vector<std::string> out;
  // Saint-Venant estimate 1/G' = 1/E + 1/E' + 2 nu'/E' (spec §2.1).
  const double g_sv = 1.0 / (1.0 / k.young_in_plane + 1.0 / k.young_normal +
                             2.0 * k.poisson_normal / k.young_normal);
  const double r = k.shear_normal / g_sv;
  if (r > 1.5 || r < 0.5) {
    std::ostringstream os;
    os << "shear_normal (G90) = " << k.shear_normal << " Pa is " << r
       << " x the Saint-Venant estimate " << g_sv << " Pa (spec §2.5 warns outside 0.5..1.5)";
    out.push_back(os.str());
  }
  if (k.young_in_plane / k.young_normal > 10.0 || k.young_normal / k.young_in_plane > 10.0) {
    out.push_back("E0/E90 outside 0.1..10: stiff-problem regime (spec §7 #4)");
  }
  return out;
}

Voigt3 stress_rotation(double theta) {
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  return {c * c, s * s, 2.0 * c * s, s * s, c * c, -2.0 * c * s, -c * s, c * s, c * c - s * s};
}

Voigt3 strain_rotation(double theta) {
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  return {c * c, s * s, c * s, s * s, c * c, -c * s, -2.0 * c * s, 2.0 * c * s, c * c - s * s};
}

Voigt3 multiply3(const Voigt3& a, const Voigt3& b) {
  Voigt3 r{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double sum = 0.0;
      for (int k = 0; k < 3; ++k) {
        sum += a[3 * i + k] * b[3 * k + j];
      }
      r[3 * i + j] = sum;
    }
  }
  return r;
}

Voigt3 transpose3(const Voigt3& a) {
  return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]};
}

Voigt3 invert3(const Voigt3& m) {
  const double c00 = m[4] * m[8] - m[5] * m[7];
  const double c01 = m[5] * m[6] - m[3] * m[8];
  const double c02 = m[3] * m[7] - m[4] * m[6];
  const double det = m[0] * c00 + m[1] * c01 + m[2] * c02;
  double scale = 0.0;
  for (double v : m) {
    scale = std::fmax(scale, std::fabs(v));
  }
  if (!(std::fabs(det) > 1e-14 * scale * scale * scale)) {
    throw std::invalid_argument("invert3: singular 3x3 matrix");
  }
  const double inv = 1.0 / det;
  return {c00 * inv, (m[2] * m[7] - m[1] * m[8]) * inv, (m[1] * m[5] - m[2] * m[4]) * inv,
          c01 * inv, (m[0] * m[8] - m[2] * m[6]) * inv, (m[2] * m[3] - m[0] * m[5]) * inv,
          c02 * inv, (m[1] * m[6] - m[0] * m[7]) * inv, (m[0] * m[4] - m[1] * m[3]) * inv};
}

TransverselyIsotropicElastic::TransverselyIsotropicElastic(const TransverselyIsotropicConstants& k)
    : k_(k) {
  check_admissible(k);
  const double e = k.young_in_plane;
  const double ep = k.young_normal;
  const double nu = k.poisson_in_plane;
  const double nup = k.poisson_normal;
  // Spec §2.3: Schur complement of the 3D compliance with eps_zz = 0.
  const double b11 = (1.0 - nu * nu) / e;
  const double b12 = -nup * (1.0 + nu) / ep;
  const double b22 = (1.0 - nup * nup * e / ep) / ep;
  const double b66 = 1.0 / k.shear_normal;
  b_local_ = {b11, b12, 0.0, b12, b22, 0.0, 0.0, 0.0, b66};
  const Voigt3 ts = stress_rotation(k.bedding_angle);
  const Voigt3 te = strain_rotation(k.bedding_angle);
  b_global_ = multiply3(transpose3(ts), multiply3(b_local_, ts));
  const Voigt3 c_local = invert3(b_local_);
  c_global_ = multiply3(transpose3(te), multiply3(c_local, te));
  // Symmetrise against round-off so the assembled operator is exactly symmetric (spec §1.4).
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      const double avg = 0.5 * (c_global_[3 * i + j] + c_global_[3 * j + i]);
      c_global_[3 * i + j] = avg;
      c_global_[3 * j + i] = avg;
      const double bavg = 0.5 * (b_global_[3 * i + j] + b_global_[3 * j + i]);
      b_global_[3 * i + j] = bavg;
      b_global_[3 * j + i] = bavg;
    }
  }
  // Eq. (Z): s_zz = nu s_ss + (E nu'/E') s_nn with (s_ss, s_nn) the first two rows of T_sig sigma.
  const double fz = e * nup / ep;
  for (int j = 0; j < 3; ++j) {
    zz_[j] = nu * ts[j] + fz * ts[3 + j];
  }
  // Acoustic tensor over in-plane directions (spec §1.8); 0.05 deg steps resolve the extremes of a
  // trigonometric polynomial of degree 4 to ~1e-7 relative.
  const double c11 = c_global_[0], c12 = c_global_[1], c16 = c_global_[2];
  const double c22 = c_global_[4], c26 = c_global_[5], c66 = c_global_[8];
  max_p_modulus_ = 0.0;
  min_s_modulus_ = 1e300;
  const int n_dir = 3600;
  for (int i = 0; i < n_dir; ++i) {
    const double a = std::numbers::pi * i / n_dir;
    const double n1 = std::cos(a), n2 = std::sin(a);
    const double gxx = c11 * n1 * n1 + 2.0 * c16 * n1 * n2 + c66 * n2 * n2;
    const double gxy = c16 * n1 * n1 + (c12 + c66) * n1 * n2 + c26 * n2 * n2;
    const double gyy = c66 * n1 * n1 + 2.0 * c26 * n1 * n2 + c22 * n2 * n2;
    const double mean = 0.5 * (gxx + gyy);
    const double rad = std::sqrt(0.25 * (gxx - gyy) * (gxx - gyy) + gxy * gxy);
    max_p_modulus_ = std::fmax(max_p_modulus_, mean + rad);
    min_s_modulus_ = std::fmin(min_s_modulus_, mean - rad);
  }
}

} // namespace stratum::continuum
