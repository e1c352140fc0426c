#pragma once
// Kinematically driven walls (spec dem.md §1.1 "walls ... prescribed velocity, infinite mass"):
//  - segment walls (the Brazilian platens, later the coupling segments): a line segment A-B moving
//    with a prescribed velocity; a disk touches the closest point of the segment, so the end points
//    act as point contacts (issue 2 "including segment end points");
//  - segment walls with linearly varying velocity (the coupling segments, spec
//    continuum_coupling.md §4.3): the end points A and B move with their own velocities v_a, v_b
//    (set_segment_motion), so the wall velocity at the point of parameter xi is (1 - xi) v_a + xi
//    v_b and the segment spins at omega = ((B - A) x (v_b - v_a)) / L^2, which the contact uses to
//    rotate its shear force;
//  - vessel walls: a circle that keeps particles inside it, with a prescribed radial velocity
//    (specimen genesis in a circular vessel).
// Particle-wall contacts use the linear model (models/linear.hpp) with k_n = 2 E* (L = R_ball,
// §2.1). The simulation stores per wall the force the particles exert on it (the reaction on the
// platen / vessel) and the work the wall did on the particles.
#include "stratum/dem/models/linear.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace stratum::dem {

enum class WallKind : unsigned char { segment, vessel };

struct Wall {
  WallKind kind = WallKind::segment;
  std::string name;           ///< for messages and output ("top_platen")
  double ax = 0, ay = 0;      ///< segment end A, or vessel centre [m]
  double bx = 0, by = 0;      ///< segment end B (unused for a vessel) [m]
  double radius = 0;          ///< vessel radius [m] (unused for a segment)
  double vx = 0, vy = 0;      ///< prescribed translation velocity [m/s]
  double radial_velocity = 0; ///< vessel: dR/dt [m/s] (> 0 expands)
  LinearModel contact;        ///< particle-wall contact parameters (platens: friction 0, §2.3)
  /// Segment with end-point velocities (va*, vb*) instead of the rigid translation (vx, vy).
  bool end_velocities = false;
  double vax = 0, vay = 0; ///< velocity of end A [m/s] (end_velocities only)
  double vbx = 0, vby = 0; ///< velocity of end B [m/s] (end_velocities only)

  // ---- results of the last step (set by the simulation) ----
  double force_x = 0, force_y = 0; ///< total force the particles exert on the wall [N/m]
  double radial_force = 0;         ///< vessel: sum of outward normal forces on the wall [N/m]
  std::size_t n_contacts = 0;      ///< touching particles
  double work = 0;                 ///< cumulative work done by the wall on the particles [J/m]
  double displacement_x = 0, displacement_y = 0; ///< cumulative translation [m]
};

/// The walls of a simulation. Adding validates geometry and contact parameters.
class WallSet {
public:
  /// Adds a segment from (ax, ay) to (bx, by). Throws InvalidParameter for a non-finite coordinate
  /// or a zero-length segment, or invalid contact parameters. Returns the wall index.
  std::size_t add_segment(std::string name, double ax, double ay, double bx, double by,
                          const LinearModel& contact);
  /// Adds a circular vessel of the given radius centred at (cx, cy); particles are kept inside.
  std::size_t add_vessel(std::string name, double cx, double cy, double radius,
                         const LinearModel& contact);

  std::size_t size() const { return walls_.size(); }
  Wall& operator[](std::size_t w) { return walls_[w]; }
  const Wall& operator[](std::size_t w) const { return walls_[w]; }
  /// Index of the wall called `name`; throws std::out_of_range if none.
  std::size_t index_of(const std::string& name) const;

  /// Places segment w at A-B with end velocities v_a, v_b (linearly varying velocity, spec §4.3)
  /// and switches it to end-point velocities. Throws InvalidParameter for a non-finite value, a
  /// zero-length segment or a vessel.
  void set_segment_motion(std::size_t w, double ax, double ay, double bx, double by, double vax,
                          double vay, double vbx, double vby);

  /// Moves every wall by its velocity over dt (segments translate, vessels change radius).
  void move(double dt);

  /// Closest point of wall w to (px, py): for a vessel, the point on the circle in the direction
  /// of (px, py) from the centre. Returns false if undefined (particle at the vessel centre).
  bool closest_point(std::size_t w, double px, double py, double& qx, double& qy) const;
  /// Velocity of wall w at its point (qx, qy) [m/s].
  void velocity_at(std::size_t w, double qx, double qy, double& ux, double& uy) const;
  /// Spin of wall w [rad/s]: ((B - A) x (v_b - v_a)) / L^2 for an end-velocity segment, else 0.
  double angular_velocity(std::size_t w) const;

private:
  std::vector<Wall> walls_;
};

} // namespace stratum::dem
