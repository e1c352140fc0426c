#pragma once
// Where a case file sets the genesis targets (spec dem.md §6.1: porosity, locked-in stress), so
// that a genesis that cannot reach one is reported in the case's terms: the file, line, key and
// value the user can change, not the dem library's parameter name (the brief: bad input names
// file, key, value and reason). A Brazilian disc or a uniaxial specimen has the targets under
// [specimen], the tunnel's DEM region under [dem].
#include "case_file.hpp"

#include "stratum/dem/genesis.hpp"

#include <string>
#include <vector>

namespace stratum::driver {

struct GenesisKeys {
  /// One target: its GenesisParameters name (dem::GenesisError::parameter()), Case::location of
  /// <table>.<parameter>, and whether the case sets it (false: the default).
  struct Target {
    std::string parameter, at;
    bool set = false;
  };
  std::string table;           ///< "specimen" or "dem" (empty: the library's names)
  std::vector<Target> targets; ///< porosity, locked_in_stress

  /// The locations of `table`'s genesis targets in `c`.
  static GenesisKeys of(const Case& c, const std::string& table);

  /// "<location>: <table>.<parameter> = <value> <unit>[ (the default)]: <reason>" for a failed
  /// target; e.what() for a failure that names no target, or without a table.
  std::string describe(const dem::GenesisError& e) const;
};

} // namespace stratum::driver
