#pragma once
// The complete state of a DEM simulation as named arrays (issue 7 "Checkpoints": particles,
// contacts with per-contact history and bond states, walls, crack log, neighbour-search state,
// step, time, dt, energies). The DEM library fills and reads a StateArchive; it knows no file
// format (the driver maps the archive to HDF5, tools/stratum/checkpoint_state.*).
//
// Bitwise continuation. A run continued from an archive takes exactly the steps the straight run
// takes, so everything a later step reads is stored as it is, never recomputed:
//  - particles in *storage order* (the Morton re-sort is not redone), with the density-scaling
//    factor and the radius version the neighbour search compares against;
//  - every batch's pairs (stable ids and cached storage indices) in slot order with its history
//    (linear: F_s; flat joint: θ_b, g_ref, R̄, k_n, strengths, type, per element state and F_s;
//    smooth joint: n̂_j, A, δ_n, F_s, state); the pair registry is rebuilt from the batches (it
//    is a lookup table whose iteration order nothing depends on);
//  - wall contacts with their shear history, the Verlet reference positions, the skin and the
//    displacement since the last rebuild, so the next rebuild happens at the same step;
//  - step, time, dt, the timestep-update schedule, the energy budget, the last step's contact
//    forces (read by the unbalanced-force ratio and the stress measurement after a step).
// Model parameters, the new-pair policy and the settings are not state: they come from the case
// file, so the restarted run rebuilds the simulation from its case and then loads the archive.
//
// Names are '/'-separated paths ("particles/x", "batch/flat_joint/theta_b"); every entry is a 1-D
// array. Reading checks the presence, type and length of every entry and throws StateError naming
// the entry, so a damaged or mismatched archive never loads half-way silently.
#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace stratum::dem {

class CrackLog;
class WallSet;

/// An archive that does not fit the simulation it is loaded into; what() names the entry.
class StateError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Named 1-D arrays of three element types plus text entries.
class StateArchive {
public:
  static constexpr std::size_t any_size = static_cast<std::size_t>(-1);

  void put(const std::string& name, std::vector<double> values);
  void put(const std::string& name, std::vector<std::int64_t> values);
  void put(const std::string& name, std::vector<std::uint8_t> values);
  void put_scalar(const std::string& name, double value) { put(name, std::vector<double>{value}); }
  void put_integer(const std::string& name, std::int64_t value) {
    put(name, std::vector<std::int64_t>{value});
  }
  void put_text(const std::string& name, std::string text);

  /// The entry `name` of the given type; throws StateError when it is absent, of another type, or
  /// (unless expected_size is any_size) not of length expected_size.
  const std::vector<double>& reals(const std::string& name,
                                   std::size_t expected_size = any_size) const;
  const std::vector<std::int64_t>& integers(const std::string& name,
                                            std::size_t expected_size = any_size) const;
  const std::vector<std::uint8_t>& bytes(const std::string& name,
                                         std::size_t expected_size = any_size) const;
  double scalar(const std::string& name) const { return reals(name, 1)[0]; }
  std::int64_t integer(const std::string& name) const { return integers(name, 1)[0]; }
  const std::string& text(const std::string& name) const;
  bool has(const std::string& name) const;

  // The entries, for a file mapping (name -> values).
  const std::map<std::string, std::vector<double>>& all_reals() const { return reals_; }
  const std::map<std::string, std::vector<std::int64_t>>& all_integers() const { return integers_; }
  const std::map<std::string, std::vector<std::uint8_t>>& all_bytes() const { return bytes_; }
  const std::map<std::string, std::string>& all_texts() const { return texts_; }

private:
  void check_new_(const std::string& name) const;
  std::map<std::string, std::vector<double>> reals_;
  std::map<std::string, std::vector<std::int64_t>> integers_;
  std::map<std::string, std::vector<std::uint8_t>> bytes_;
  std::map<std::string, std::string> texts_;
};

/// Walls (geometry, prescribed motion, contact parameters, accumulated force/work/displacement)
/// under `prefix` ("walls/"). load replaces the whole wall set.
void save_walls(const WallSet& walls, const std::string& prefix, StateArchive& archive);
void load_walls(WallSet& walls, const std::string& prefix, const StateArchive& archive);

/// The crack log under `prefix`: its events in order. load replays them through CrackLog::record,
/// which rebuilds the per-element and per-contact counts exactly.
void save_crack_log(const CrackLog& log, const std::string& prefix, StateArchive& archive);
void load_crack_log(CrackLog& log, const std::string& prefix, const StateArchive& archive);

} // namespace stratum::dem
