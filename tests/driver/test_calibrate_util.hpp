#pragma once
// Helpers of the `stratum calibrate` tests (test_calibrate.cpp, test_calibrate_slow.cpp): reading
// the few numbers they need out of a calibration summary.json, and writing a targets file.
#include "scenario_test_util.hpp"

#include <cstdlib>
#include <map>
#include <regex>
#include <stdexcept>
#include <string>

namespace calibration_test {

/// One entry of summary.json `targets`.
struct Target {
  double target = 0.0, achieved = 0.0, rel_error = 0.0, tolerance = 0.0;
  bool met = false;
};

/// The `targets` objects of a calibration summary.json, by name. The writer (json_writer.hpp)
/// emits each as name, target, achieved, rel_error, tolerance, met in that order.
inline std::map<std::string, Target> read_targets(const std::string& json) {
  static const std::regex re(
      R"re("name": "([A-Za-z0-9_]+)",\s*"target": ([-+0-9.eE]+),\s*"achieved": ([-+0-9.eE]+),\s*"rel_error": ([-+0-9.eE]+),\s*"tolerance": ([-+0-9.eE]+),\s*"met": (true|false))re");
  std::map<std::string, Target> out;
  for (auto it = std::sregex_iterator(json.begin(), json.end(), re); it != std::sregex_iterator();
       ++it) {
    const auto& m = *it;
    out[m[1]] = {std::stod(m[2]), std::stod(m[3]), std::stod(m[4]), std::stod(m[5]),
                 m[6] == "true"};
  }
  return out;
}

/// A number field `"key": value` inside the object that follows `"object":` (first occurrence).
inline double read_number(const std::string& json, const std::string& object,
                          const std::string& key) {
  const auto o = json.find("\"" + object + "\":");
  if (o == std::string::npos)
    throw std::runtime_error("no object " + object);
  const auto k = json.find("\"" + key + "\":", o);
  if (k == std::string::npos)
    throw std::runtime_error("no key " + key + " in " + object);
  return std::strtod(json.c_str() + k + key.size() + 3, nullptr);
}

/// The one-line number array `"key": [a, b, ...]` inside the object that follows `"object":`.
inline std::string read_array_text(const std::string& json, const std::string& object,
                                   const std::string& key) {
  const auto o = json.find("\"" + object + "\":");
  const auto k = json.find("\"" + key + "\":", o);
  const auto a = json.find('[', k), b = json.find(']', k);
  if (o == std::string::npos || k == std::string::npos || a == std::string::npos)
    throw std::runtime_error("no array " + key + " in " + object);
  return json.substr(a, b - a + 1);
}

/// `v` in SI with 17 digits, as a TOML string with the unit ("2.47e+10 Pa").
inline std::string si(double v, const char* unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "\"%.17g %s\"", v, unit);
  return buf;
}

} // namespace calibration_test
