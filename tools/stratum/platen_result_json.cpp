#include "platen_result_json.hpp"

namespace stratum::driver {

void write_platen_measures(JsonWriter& j, const PlatenRunMeasures& m) {
  j.field("platen_velocity_peak_m_per_s", m.platen_velocity_peak)
      .field("quasi_static_from_travel_m", m.quasi_static_from_travel);
  j.key("quasi_static")
      .begin_object()
      .field("force_balance_error_max", m.quasi_static.force_balance_error_max)
      .field("unbalanced_ratio_mean", m.quasi_static.unbalanced_ratio_mean)
      .field("kinetic_to_strain_max", m.quasi_static.kinetic_to_strain_max)
      .field("warnings", m.quasi_static.warnings)
      .end_object();
}

PlatenRunMeasures read_platen_measures(const JsonValue& v) {
  PlatenRunMeasures m;
  if (v.has("platen_velocity_peak_m_per_s"))
    m.platen_velocity_peak = v.at("platen_velocity_peak_m_per_s").number();
  if (v.has("quasi_static_from_travel_m"))
    m.quasi_static_from_travel = v.at("quasi_static_from_travel_m").number();
  const JsonValue& q = v.at("quasi_static");
  m.quasi_static.force_balance_error_max = q.at("force_balance_error_max").number();
  m.quasi_static.unbalanced_ratio_mean = q.at("unbalanced_ratio_mean").number();
  m.quasi_static.kinetic_to_strain_max = q.at("kinetic_to_strain_max").number();
  for (const auto& w : q.at("warnings").items())
    m.quasi_static.warnings.push_back(w.text());
  return m;
}

} // namespace stratum::driver
