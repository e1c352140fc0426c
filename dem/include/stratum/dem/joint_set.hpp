#pragma once
// Joint sets: families of parallel weak planes (bedding) for smooth-joint installation.
// Spec dem.md §4.2, §4.6; paper [P] §3.2–3.3 (spacing 5 mm in the Brazilian discs).
//
// A set is the family of lines (x − o)·n̂_j = offset + k·s, k integer, with spacing s and the plane
// direction d̂ = (sin β, cos β) at angle β from the loading axis y (β = 0: planes parallel to the
// load, vertical; β = 90°: horizontal), so n̂_j = (cos β, −sin β) (spec §4.2). The origin o is
// usually the specimen centre; offset 0 puts one plane through it (spec §9 default). A contact
// belongs to the joint when the segment between the two particle centres crosses one of the lines
// (spec §4.6(2)).
#include <cstdint>
#include <optional>
#include <vector>

namespace stratum::dem {

struct JointSet {
  double angle = 0.0;    ///< β, plane direction from the loading (y) axis [rad]
  double spacing = 5e-3; ///< s, distance between planes [m] ([P] Table 2)
  double offset = 0.0;   ///< distance of plane k = 0 from the origin along n̂_j [m] (spec §9: 0)
  double origin_x = 0.0; ///< origin o, x [m]
  double origin_y = 0.0; ///< origin o, y [m]

  /// Throws InvalidParameter unless spacing > 0 and all values are finite.
  void validate() const;
  /// Unit plane normal n̂_j = (cos β, −sin β).
  double normal_x() const;
  double normal_y() const;
  /// Index k of the plane slab containing the point: floor(((x − o)·n̂_j − offset)/s).
  std::int64_t slab(double x, double y) const;
  /// True if the segment (x1,y1)–(x2,y2) crosses a plane of the set (end points in different
  /// slabs); then `plane` is the index of the plane crossed nearest to the first end.
  bool crosses(double x1, double y1, double x2, double y2, std::int64_t& plane) const;
  /// Total length of the planes inside a circle [m] (for SJ counts per unit joint length).
  double length_in_circle(double cx, double cy, double radius) const;
  /// Total length of the planes inside an axis-aligned rectangle [m].
  double length_in_rectangle(double xmin, double ymin, double xmax, double ymax) const;
};

/// The plane a segment crosses: which set, which plane, and that set's normal.
struct JointCrossing {
  std::size_t set = 0;
  std::int64_t plane = 0;
  double nx = 0.0, ny = 0.0;
};

/// First set (in order) whose planes the segment crosses, if any.
std::optional<JointCrossing> find_joint_crossing(const std::vector<JointSet>& sets, double x1,
                                                 double y1, double x2, double y2);

} // namespace stratum::dem
