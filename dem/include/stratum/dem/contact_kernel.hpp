#pragma once
// What every contact model's per-contact force update sees and returns (spec dem.md §2.2, §3.4,
// §4.4). A model is a plain type: parameters + per-contact state (SoA inside its batch) + an
// inlinable update over its whole batch. The batch loop gathers a PairKinematics for each contact,
// calls the model's update, and stores the ContactForce; a separate pass adds forces to particles
// in a fixed order (determinism for any thread count).
//
// Conventions (spec dem.md, "Sign conventions"): piece 1 is the particle with the smaller stable
// id, n = (x2 - x1)/|x2 - x1|, t = (-n_y, n_x); normal force positive in compression; the force
// stored is the force that 1 exerts on 2 (the force on 1 is its negative); moments include the
// lever-arm terms.
#include <cmath>

namespace stratum::dem {

/// State of the two particles of one contact at the force time (positions x(t), velocities
/// v(t-dt/2)).
struct PairKinematics {
  double x1, y1, vx1, vy1, w1,
      r1; ///< particle 1: centre [m], velocity [m/s], spin [rad/s], radius [m]
  double x2, y2, vx2, vy2, w2, r2; ///< particle 2
};

/// Result of one contact's force update.
struct ContactForce {
  double fx = 0.0; ///< force on particle 2, x component [N/m]
  double fy = 0.0; ///< force on particle 2, y component [N/m]
  double m1 = 0.0; ///< moment on particle 1, lever arm included [N m/m]
  double m2 = 0.0; ///< moment on particle 2, lever arm included [N m/m]
};

/// Branch frame and mid-overlap contact point of a pair (spec dem.md §2.2).
struct ContactFrame {
  double nx, ny;   ///< unit normal from 1 to 2
  double tx, ty;   ///< unit tangent (-n_y, n_x)
  double distance; ///< |x2 - x1| [m]
  double gap;      ///< distance - (r1 + r2) [m], negative = overlap
  double xc, yc;   ///< contact point x1 + (r1 + gap/2) n [m]
};

inline ContactFrame make_frame(const PairKinematics& k) {
  ContactFrame f{};
  const double dx = k.x2 - k.x1;
  const double dy = k.y2 - k.y1;
  f.distance = std::sqrt(dx * dx + dy * dy);
  const double inv = f.distance > 0.0 ? 1.0 / f.distance : 0.0;
  f.nx = dx * inv;
  f.ny = dy * inv;
  f.tx = -f.ny;
  f.ty = f.nx;
  f.gap = f.distance - (k.r1 + k.r2);
  const double s = k.r1 + 0.5 * f.gap;
  f.xc = k.x1 + s * f.nx;
  f.yc = k.y1 + s * f.ny;
  return f;
}

/// Relative velocity of 2 with respect to 1 at the contact point: v_c2 - v_c1, with v_ci = v_i +
/// w_i k x (x_c - x_i), k x r = (-r_y, r_x) (spec dem.md §2.2).
inline void relative_contact_velocity(const PairKinematics& k, const ContactFrame& f, double& ux,
                                      double& uy) {
  const double r1x = f.xc - k.x1, r1y = f.yc - k.y1;
  const double r2x = f.xc - k.x2, r2y = f.yc - k.y2;
  const double v1x = k.vx1 - k.w1 * r1y, v1y = k.vy1 + k.w1 * r1x;
  const double v2x = k.vx2 - k.w2 * r2y, v2y = k.vy2 + k.w2 * r2x;
  ux = v2x - v1x;
  uy = v2y - v1y;
}

/// Moments on 1 and 2 from a force F2 (on 2) applied at the contact point, plus a contact couple mc
/// that acts on 2 (and -mc on 1): M2 = (x_c - x2) x F2 + mc, M1 = (x_c - x1) x (-F2) - mc.
inline void lever_arm_moments(const PairKinematics& k, const ContactFrame& f, ContactForce& out,
                              double mc = 0.0) {
  const double r1x = f.xc - k.x1, r1y = f.yc - k.y1;
  const double r2x = f.xc - k.x2, r2y = f.yc - k.y2;
  out.m2 = r2x * out.fy - r2y * out.fx + mc;
  out.m1 = -(r1x * out.fy - r1y * out.fx) - mc;
}

} // namespace stratum::dem
