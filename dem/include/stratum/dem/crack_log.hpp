#pragma once
// Crack (bond-break) log, spec dem.md §3.6, §4.5, §7.5 and paper [P] §4.1 (Fig. 7 legend).
//
// Contact models report each bond break of one step as a BondBreak (index inside the model's batch,
// element, mode, position, normal). The batch loop turns the batch index into the contact's stable
// id and records a CrackEvent (adding step and time) in a fixed order, so the log does not depend
// on the thread count. Both counting conventions of spec §7.5 are kept: per element (one event per
// FJ element break, PFC-like) and per contact (the first break of a contact counts once).
#include "stratum/dem/contact_store.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <unordered_set>
#include <vector>

namespace stratum::dem {

/// Kind of a bond break (spec §7.5): FJ element tension/shear (§3.6), SJ tension/shear (§4.5).
enum class CrackMode : std::uint8_t {
  flat_joint_tension = 0,
  flat_joint_shear = 1,
  smooth_joint_tension = 2,
  smooth_joint_shear = 3,
};
inline constexpr std::size_t n_crack_modes = 4;

/// Stable output name of a crack mode ("fj_tension", "fj_shear", "sj_tension", "sj_shear").
std::string_view crack_mode_name(CrackMode mode);

/// One break as reported by a model's force update (batch-local contact index).
struct BondBreak {
  std::size_t contact = 0; ///< index of the contact inside the model's batch
  int element = 0;         ///< FJ element index 0..N_r-1 (0 for a smooth joint)
  CrackMode mode = CrackMode::flat_joint_tension;
  double x = 0.0, y = 0.0;   ///< crack position: FJ element centroid, SJ contact point [m]
  double nx = 0.0, ny = 0.0; ///< crack-plane normal: FJ branch normal, SJ joint normal
};

/// One logged crack event.
struct CrackEvent {
  std::uint64_t contact_id = 0; ///< stable id of the contact
  int element = 0;              ///< FJ element index (0 for SJ)
  CrackMode mode = CrackMode::flat_joint_tension;
  double x = 0.0, y = 0.0;   ///< position [m]
  double nx = 0.0, ny = 0.0; ///< normal of the crack plane
  std::int64_t step = 0;     ///< time step of the break
  double time = 0.0;         ///< simulated time of the break [s]
};

/// Every bond break of a run, with per-element and per-contact counts.
class CrackLog {
public:
  /// Appends an event. Events must be recorded in a deterministic order (the batch loop sorts a
  /// step's breaks by contact id and element before recording them).
  void record(const CrackEvent& event);

  const std::vector<CrackEvent>& events() const { return events_; }
  /// Number of events (per element: every FJ element break counts) of a mode.
  std::size_t n_element_cracks(CrackMode mode) const {
    return n_element_[static_cast<std::size_t>(mode)];
  }
  /// Number of contacts whose first break was of this mode (per-contact convention, spec §7.5).
  std::size_t n_contact_cracks(CrackMode mode) const {
    return n_contact_[static_cast<std::size_t>(mode)];
  }
  std::size_t n_events() const { return events_.size(); }
  /// FJ share of the cracks, N_FJ / (N_FJ + N_SJ), counted per element or per contact ([P] Fig.
  /// 7b).
  double flat_joint_fraction(bool per_element) const;
  void clear();

private:
  std::vector<CrackEvent> events_;
  std::array<std::size_t, n_crack_modes> n_element_{};
  std::array<std::size_t, n_crack_modes> n_contact_{};
  // Contacts already cracked; key = stable id, with the model family (FJ/SJ) in the top bit so
  // that two models numbering contacts independently cannot collide.
  std::unordered_set<std::uint64_t> cracked_;
};

/// Records one batch's breaks of a step in the log, in the given order, with contact id = the pair
/// key of the stable ids (make_pair_key) and the step and time of ctx.
void record_breaks(CrackLog& log, const std::vector<BondBreak>& breaks, const ContactPairs& pairs,
                   const UpdateContext& ctx);

/// The per-block results of a bonded batch's blocked update (flat and smooth joints): each block's
/// breaks, (strain, dissipated) sums and erase flag, added in block order by combine(), so that
/// totals and break order do not depend on the thread count.
struct BondBlockResults {
  std::vector<std::vector<BondBreak>> breaks; ///< per block (cleared by the block's update)
  std::vector<double> sums;                   ///< (strain, dissipated) per block
  std::vector<std::uint8_t> erase;            ///< per block: a contact was flagged for erasure
  std::size_t n_blocks = 0;

  /// Before the blocks (one thread): n_blocks zero sums and flags; the break lists keep their
  /// capacity.
  void prepare(std::size_t n);
  /// After the blocks (one thread): sets energy, pairs.any_erase and all_breaks, and records the
  /// breaks in `log` when it is not null.
  void combine(BatchEnergy& energy, ContactPairs& pairs, std::vector<BondBreak>& all_breaks,
               CrackLog* log, const UpdateContext& ctx) const;
};

} // namespace stratum::dem
