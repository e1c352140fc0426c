#pragma once
// ParticleWallView over a DEM simulation's segment walls (issue 6 "coupling/"; spec
// continuum_coupling.md §4.3). Segment s of the interface is one dem segment wall with end-point
// velocities (WallSet::set_segment_motion): the wall velocity at a contact is (1 - xi) v_a + xi v_b
// and the contact's shear force turns with the segment. After each DEM force update,
// collect_contacts() sorts the simulation's wall contacts by segment (point touched, force on the
// wall, k_n + k_s), in the simulation's contact order, so the transfer is deterministic.
#include "stratum/coupling/participant_views.hpp"
#include "stratum/dem/simulation.hpp"

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace stratum::coupling {

class DemWallView : public ParticleWallView {
public:
  /// segment_walls[s] = index in sim.walls() of segment s. Throws std::invalid_argument for an
  /// unknown wall, a vessel, or a wall listed twice.
  DemWallView(dem::SimulationCore& sim, std::vector<std::size_t> segment_walls);

  /// Adds one segment wall per edge of the closed polyline nodes[0], nodes[1], ..., nodes[N-1],
  /// nodes[0] (named prefix + index), with the given particle-wall contact. Returns their indices
  /// (segment order). Throws std::invalid_argument for fewer than 3 nodes; dem::InvalidParameter
  /// for a zero-length edge ("the interface does not close").
  static std::vector<std::size_t> add_interface_walls(dem::SimulationCore& sim,
                                                      std::span<const Vec2> nodes,
                                                      const dem::LinearModel& contact,
                                                      const std::string& prefix = "interface_");

  std::size_t n_segments() const override { return walls_.size(); }
  void set_segment(std::size_t s, Vec2 a, Vec2 b, Vec2 v_a, Vec2 v_b) override;
  std::span<const SegmentContact> segment_contacts(std::size_t s) const override {
    return contacts_[s];
  }

  /// Reads the touching wall contacts of the last DEM force update into the per-segment lists.
  void collect_contacts();
  /// Touching contacts over all segments at the last collect_contacts().
  std::size_t n_touching() const { return n_touching_; }
  std::size_t wall_index(std::size_t s) const { return walls_[s]; }

private:
  dem::SimulationCore& sim_;
  std::vector<std::size_t> walls_;
  std::vector<long> segment_of_wall_; ///< -1 = not an interface wall
  std::vector<std::vector<SegmentContact>> contacts_;
  std::size_t n_touching_ = 0;
};

} // namespace stratum::coupling
