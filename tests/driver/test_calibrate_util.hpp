#pragma once
// Helpers of the `stratum calibrate` tests (test_calibrate.cpp, test_calibrate_slow.cpp): reading
// the few numbers they need out of a calibration summary.json, and writing a targets file.
#include "scenario_test_util.hpp"

#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>

namespace calibration_test {

/// One entry of summary.json `targets`.
struct Target {
  double target = 0.0, achieved = 0.0, rel_error = 0.0, tolerance = 0.0;
  bool met = false;
};

/// The `targets` objects of a calibration summary.json, by name. The writer (json_writer.hpp)
/// emits each as name, target, achieved, rel_error, tolerance, met in that order. (Plain string
/// search, not <regex>: GCC 12 reports a false -Wmaybe-uninitialized inside <regex> under the
/// sanitizer flags of the asan preset.)
inline std::map<std::string, Target> read_targets(const std::string& json) {
  std::map<std::string, Target> out;
  const std::string name_key = "\"name\": \"";
  auto number_after = [&](std::size_t from, const std::string& key, std::size_t& end) {
    const auto k = json.find("\"" + key + "\": ", from);
    if (k == std::string::npos)
      throw std::runtime_error("summary.json: no " + key + " after position " +
                               std::to_string(from));
    const char* begin = json.c_str() + k + key.size() + 4;
    char* stop = nullptr;
    const double v = std::strtod(begin, &stop);
    end = static_cast<std::size_t>(stop - json.c_str());
    return v;
  };
  for (auto pos = json.find(name_key); pos != std::string::npos;
       pos = json.find(name_key, pos + 1)) {
    const auto name_begin = pos + name_key.size();
    const auto name_end = json.find('"', name_begin);
    // Only the target objects have a "target" field right after the name (after `",` and
    // white space).
    const auto next = json.find_first_not_of(" \t\r\n", name_end + 2);
    if (next == std::string::npos || json.compare(next, 9, "\"target\":") != 0)
      continue;
    Target t;
    std::size_t end = name_end;
    t.target = number_after(end, "target", end);
    t.achieved = number_after(end, "achieved", end);
    t.rel_error = number_after(end, "rel_error", end);
    t.tolerance = number_after(end, "tolerance", end);
    const auto m = json.find("\"met\": ", end);
    t.met = m != std::string::npos && json.compare(m + 7, 4, "true") == 0;
    out[json.substr(name_begin, name_end - name_begin)] = t;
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
