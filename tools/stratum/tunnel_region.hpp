#pragma once
// The tunnel's DEM region shapes (dem.region_shape, issue 6 item (a); scenario_tunnel.cpp):
//   "square" (default): the box packing, its four sides servo-controlled (BoxServo);
//   "ring": a disc of diameter dem.region_size packed in a circular vessel (dem::pack_specimen,
//     so the rock's boundary is the final interface, spec continuum_coupling.md §4.5 item 2), the
//     interface a polygon tangent to the vessel circle, the in-situ stress installed by the affine
//     stretch of that polygon (RingServo, ring_servo.hpp) and the grid built on the stretched
//     circle (HoleShape::ellipse). The tunnel core is excavated from the disc, so the rock left is
//     an annulus: particles only where the rock can break, pi/4 of the square's.
// TunnelServo hides which of the two servos runs the stress installation.
#include "stratum/coupling/box_servo.hpp"
#include "stratum/coupling/coupled_system.hpp"
#include "stratum/coupling/lever_rule.hpp"
#include "stratum/coupling/ring_servo.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace stratum::driver {

/// Interface nodes of the ring: n_around (a multiple of 4, >= 8, segments of about
/// segment_length) on the circle of radius vessel_radius / cos(pi / n_around) about (cx, cy), at
/// polar angles 2 pi k / n_around from +x (the order and angles of make_ring_grid's circle hole).
/// Tangent at the segments' midpoints to the vessel circle, so no segment cuts into a disk that
/// touches the vessel; the gap at the nodes, R (1 / cos(pi / n) - 1) (~1.7 mm for the default 5 m
/// ring and 27 cm segments), is closed by the servo.
struct RingNodes {
  double radius = 0.0; ///< circle of the nodes [m]
  int n_around = 0;
};
RingNodes ring_nodes(double vessel_radius, double segment_length);

class TunnelServo {
public:
  TunnelServo(std::unique_ptr<coupling::BoxServo> box) : box_(std::move(box)) {}
  TunnelServo(std::unique_ptr<coupling::RingServo> ring) : ring_(std::move(ring)) {}

  void set_targets(double sigma_x, double sigma_y);
  void update();
  double max_stress_error() const;
  /// Interface node positions now.
  std::vector<coupling::Vec2> node_positions() const;
  /// The shape the grid's hole is built on: the box {x_min, x_max, y_min, y_max}, or the ring's
  /// stretch {a, b, s, 0} (ring_servo.hpp).
  std::array<double, 4> hole() const;
  /// "side stresses ... MPa" or "mean stress xx ... MPa" for progress lines.
  std::string status() const;
  coupling::BoxServo* box() { return box_.get(); }
  coupling::RingServo* ring() { return ring_.get(); }

private:
  std::unique_ptr<coupling::BoxServo> box_;
  std::unique_ptr<coupling::RingServo> ring_;
};

/// Distance from (x, y) to the closed polyline `nodes` [m] (the coupling interface: cracks near it
/// are its artefacts, spec §4.5 item 2).
double distance_to_polyline(const std::vector<coupling::Vec2>& nodes, double x, double y);

} // namespace stratum::driver
