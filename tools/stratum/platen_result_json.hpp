#pragma once
// The platen-speed and quasi-static fields of one specimen's result file (disc_result.json of a
// Brazilian disc, ucs_result.json of a uniaxial specimen; docs/output.md), written and read back
// in one place so that both tests keep one format (spec dem.md §1.6: the error measures of a
// loading test).
#include "json_reader.hpp"
#include "json_writer.hpp"
#include "platen_test.hpp"

namespace stratum::driver {

/// What a loading test reports of its speed and of how quasi-static it was.
struct PlatenRunMeasures {
  double platen_velocity_peak = 0.0;      ///< highest platen speed used [m/s]
  double quasi_static_from_travel = -1.0; ///< adaptive: closure where v fell back for good [m]
  QuasiStaticMeasures quasi_static;

  /// The measures of a finished run.
  static PlatenRunMeasures of(const PlatenTestResult& r) {
    return {r.platen_velocity_peak, r.quasi_static_from_travel, r.quasi_static};
  }
};

/// Writes "platen_velocity_peak_m_per_s", "quasi_static_from_travel_m" and the "quasi_static"
/// object into the object `j` is writing.
void write_platen_measures(JsonWriter& j, const PlatenRunMeasures& m);

/// Reads what write_platen_measures wrote from the result object `v`. The speed fields are absent
/// from results written before the adaptive platen speed; they then keep their defaults.
PlatenRunMeasures read_platen_measures(const JsonValue& v);

} // namespace stratum::driver
