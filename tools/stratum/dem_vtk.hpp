#pragma once
// VTK output of DEM state (issue 7 "VTK for ParaView"): particles, ball-ball contacts, cracks and
// walls, adapted to the generic writers of vtk_output.hpp. Array names and sign conventions are
// public API, listed in docs/output.md:
//  - particles: radius (active scalar; Glyph with "Scale by radius" and scale factor 2 draws the
//    disks), id (stable), velocity, displacement (since the reference positions given), angular_
//    velocity, force (contact + applied, on the particle), n_contacts (ball-ball contacts that
//    carried force in the last step), plus any extra arrays (e.g. measured stress).
//  - contacts: a line between the two centres; normal_force = F2·n̂, n̂ from centre 1 to centre 2,
//    so POSITIVE IN COMPRESSION (spec dem.md "Sign conventions"); shear_force = F2·t̂ with
//    t̂ = (−n̂_y, n̂_x); model (batch index: 0 linear, then the Simulation's batch list, e.g.
//    1 flat_joint, 2 smooth_joint), bond_state (BondState codes), id1, id2 (stable ids, id1 < id2).
//  - cracks: a segment of the given length centred at the crack point, along the crack plane (i.e.
//    perpendicular to the stored crack normal), with type (CrackMode: 0 fj_tension, 1 fj_shear,
//    2 sj_tension, 3 sj_shear), element, contact_id, step, time.
//  - walls: segments (vessels as 64-gons) with wall_index, force (particles on the wall, the
//    platen reaction), velocity, n_contacts.
#include "vtk_output.hpp"

#include "stratum/dem/crack_log.hpp"
#include "stratum/dem/models/flat_joint.hpp"
#include "stratum/dem/models/smooth_joint.hpp"
#include "stratum/dem/particles.hpp"
#include "stratum/dem/simulation.hpp"
#include "stratum/dem/walls.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace stratum::driver {

/// Bond state of a contact in the output (`bond_state` array).
enum class BondState : std::uint8_t {
  unbonded = 0,       ///< no bond (linear contact, never-bonded flat joint, unbonded smooth joint)
  bonded = 1,         ///< every element bonded
  partly_broken = 2,  ///< flat joint with some elements broken, some bonded
  broken_tension = 3, ///< broken, (last) break in tension
  broken_shear = 4,   ///< broken, (last) break in shear
};

/// Every ball-ball contact of a simulation, as structure-of-arrays in global contact order.
struct ContactSnapshot {
  std::vector<std::uint32_t> i1, i2;    ///< storage indices (piece 1 = smaller stable id)
  std::vector<std::int64_t> id1, id2;   ///< stable ids
  std::vector<double> fx, fy;           ///< force on piece 2 [N/m]; NaN when stale (see below)
  std::vector<std::uint8_t> model;      ///< batch index
  std::vector<std::uint8_t> bond_state; ///< BondState
  /// False when contacts were erased in the last step: the simulation re-lays its per-contact
  /// force arrays at the next step, so the forces are NaN rather than misattributed.
  bool forces_valid = true;
};

namespace detail {
inline BondState flat_joint_bond_state(const dem::FlatJointModel& m, std::size_t c) {
  int bonded = 0, tension = 0, shear = 0;
  for (int e = 0; e < m.n_elements(); ++e) {
    switch (m.element_state(c, e)) {
    case dem::FlatJointElementState::bonded:
      ++bonded;
      break;
    case dem::FlatJointElementState::broken_tension:
      ++tension;
      break;
    case dem::FlatJointElementState::broken_shear:
      ++shear;
      break;
    case dem::FlatJointElementState::never_bonded:
      break;
    }
  }
  if (tension + shear == 0)
    return bonded > 0 ? BondState::bonded : BondState::unbonded;
  if (bonded > 0)
    return BondState::partly_broken;
  return shear > tension ? BondState::broken_shear : BondState::broken_tension;
}

inline BondState smooth_joint_bond_state(const dem::SmoothJointModel& m, std::size_t c) {
  switch (m.state(c)) {
  case dem::SmoothJointState::bonded:
    return BondState::bonded;
  case dem::SmoothJointState::broken_tension:
    return BondState::broken_tension;
  case dem::SmoothJointState::broken_shear:
    return BondState::broken_shear;
  case dem::SmoothJointState::unbonded:
    return BondState::unbonded;
  }
  return BondState::unbonded;
}
} // namespace detail

/// Collects every ball-ball contact of `sim` (any Simulation<...>) with its last-step force into
/// `s`, replacing what it held. Its vectors keep their storage: a loading test snapshots the
/// contacts several hundred times per specimen (platen_test.cpp), and re-filling recycled vectors
/// saves their allocation and first-touch page faults.
template <class Sim> void snapshot_contacts_into(const Sim& sim, ContactSnapshot& s) {
  using Batches = typename Sim::Batches;
  std::size_t n_total = 0;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((n_total += sim.template batch<std::tuple_element_t<I, Batches>>().pairs.size()), ...);
  }
  (std::make_index_sequence<std::tuple_size_v<Batches>>{});
  const auto refill = [n_total](auto& v) {
    v.clear();
    v.reserve(n_total);
  };
  refill(s.i1);
  refill(s.i2);
  refill(s.id1);
  refill(s.id2);
  refill(s.fx);
  refill(s.fy);
  refill(s.model);
  refill(s.bond_state);
  // The simulation lays out its per-contact force array at the start of a step; contacts erased
  // after the last gather shrink the batches but not that layout, which the size check detects.
  s.forces_valid = n_total == sim.n_pairs();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto one_batch = [&](auto index_constant) {
    constexpr std::size_t I = decltype(index_constant)::value;
    using B = std::tuple_element_t<I, Batches>;
    const B& b = sim.template batch<B>();
    for (std::size_t c = 0; c < b.pairs.size(); ++c) {
      s.i1.push_back(b.pairs.i1[c]);
      s.i2.push_back(b.pairs.i2[c]);
      s.id1.push_back(b.pairs.id1[c]);
      s.id2.push_back(b.pairs.id2[c]);
      const dem::ContactForce f =
          s.forces_valid ? sim.contact_force(I, c) : dem::ContactForce{nan, nan, nan, nan};
      s.fx.push_back(f.fx);
      s.fy.push_back(f.fy);
      s.model.push_back(static_cast<std::uint8_t>(I));
      BondState st = BondState::unbonded;
      if constexpr (std::is_same_v<B, dem::FlatJointBatch>)
        st = detail::flat_joint_bond_state(b.model, c);
      else if constexpr (std::is_same_v<B, dem::SmoothJointBatch>)
        st = detail::smooth_joint_bond_state(b.model, c);
      s.bond_state.push_back(static_cast<std::uint8_t>(st));
    }
  };
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (one_batch(std::integral_constant<std::size_t, I>{}), ...);
  }
  (std::make_index_sequence<std::tuple_size_v<Batches>>{});
}

/// Every ball-ball contact of `sim` with its last-step force (snapshot_contacts_into).
template <class Sim> ContactSnapshot snapshot_contacts(const Sim& sim) {
  ContactSnapshot s;
  snapshot_contacts_into(sim, s);
  return s;
}

/// Reference positions for `displacement`, indexed by stable id (capture them after genesis).
struct ReferencePositions {
  std::vector<double> x, y;
  static ReferencePositions capture(const dem::ParticleStore& p);
};

/// Particles .vtp. `contacts` gives n_contacts (may be null: array omitted); `reference` gives
/// displacement (may be null); `extra` arrays (storage order) are appended.
void write_particles_vtp(const std::filesystem::path& file, const dem::ParticleStore& p,
                         double time, const ContactSnapshot* contacts = nullptr,
                         const ReferencePositions* reference = nullptr,
                         const VtkArrays* extra = nullptr);

/// Ball-ball contacts .vtp: one line between the centres per contact.
void write_contacts_vtp(const std::filesystem::path& file, const dem::ParticleStore& p,
                        const ContactSnapshot& contacts, double time);

/// Cracks .vtp: a segment of `segment_length` [m] per crack event, along the crack plane.
void write_cracks_vtp(const std::filesystem::path& file, const dem::CrackLog& cracks,
                      double segment_length, double time);

/// Walls .vtp.
void write_walls_vtp(const std::filesystem::path& file, const dem::WallSet& walls, double time);

} // namespace stratum::driver
