#pragma once
// The narrow views through which the coupler sees its two participants (issue 6 "coupling/";
// spec continuum_coupling.md §4.3; preCICE's shape: the interface knows neither the DEM nor the
// grid, only positions and velocities in, forces and stiffness out). Adapters over stratum::dem and
// stratum::continuum implement these; tests implement them with fake participants.
#include "stratum/coupling/lever_rule.hpp"

#include <cstddef>
#include <span>

namespace stratum::coupling {

/// The grid side: interface nodes g_0 .. g_{N-1} in order around the closed inner boundary.
class GridInterfaceView {
public:
  virtual ~GridInterfaceView() = default;
  virtual std::size_t n_interface_nodes() const = 0;
  virtual Vec2 node_position(std::size_t k) const = 0; ///< x^n [m]
  virtual Vec2 node_velocity(std::size_t k) const = 0; ///< v^{n-1/2} [m/s]
  /// Adds an external force for this cycle (cleared by the grid after its law of motion) [N/m].
  virtual void add_node_force(std::size_t k, Vec2 force) = 0;
  /// Adds contact stiffness to the node's stability estimate (mass scaling / timestep) [N/m/m].
  virtual void add_node_stiffness(std::size_t k, double stiffness) = 0;
};

/// One particle contact on a wall segment, as reported by the particle side after its force update.
struct SegmentContact {
  Vec2 point;       ///< contact point [m]
  Vec2 force;       ///< force on the WALL (minus the force on the particle) [N/m]
  double stiffness; ///< k_n + k_s of the contact [N/m/m]
};

/// The particle side: one wall segment per interface edge (segment s joins nodes s and s+1 mod N).
class ParticleWallView {
public:
  virtual ~ParticleWallView() = default;
  virtual std::size_t n_segments() const = 0;
  /// Moves segment s: end points and their velocities (the wall velocity at a contact is the
  /// linear interpolation (1 - xi) v_a + xi v_b, spec §4.3).
  virtual void set_segment(std::size_t s, Vec2 a, Vec2 b, Vec2 v_a, Vec2 v_b) = 0;
  /// The contacts on segment s from the last force update.
  virtual std::span<const SegmentContact> segment_contacts(std::size_t s) const = 0;
};

} // namespace stratum::coupling
