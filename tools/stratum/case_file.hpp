#pragma once
// Case files (TOML) with explicit units, validated key by key.
//
// Every value a scenario uses is read through Case, which records the key as used and fills the
// default into the resolved case. Errors name the file, the line, the key path, the value and the
// reason, e.g.  "cases/brazilian/base.toml:12: rock.flat_joint.tensile_strength = -5 MPa: must be >
// 0". Case::finish() rejects every key that no scenario read (unknown keys, typos). Scenarios read
// and validate all their inputs before they create any output (nothing is written on error).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
class node;
} // namespace v3
} // namespace toml

namespace stratum::driver {

/// Physical dimension of a quantity; decides which units a value may carry. SI inside.
enum class Dim {
  dimensionless,      ///< plain number (ratios, counts given as floats)
  length,             ///< m, mm, cm, um, km
  stress,             ///< Pa, kPa, MPa, GPa
  stiffness_per_area, ///< Pa/m, MPa/m, GPa/m  (smooth-joint and flat-joint per-area stiffness)
  stiffness,          ///< N/m (per metre of thickness in 2D: N/m/m also accepted as N/m)
  angle,              ///< deg, rad -> stored in radians
  velocity,           ///< m/s, mm/s
  time,               ///< s, ms, us, min, h
  density,            ///< kg/m3, kg/m^3, g/cm3
  force_per_length,   ///< N/m, kN/m, MN/m (2D force per unit thickness)
  strain_rate,        ///< 1/s
};

/// Parses "50 MPa", "0.2 mm", "30e9", "5 deg" into SI for the given dimension. A bare number is SI.
/// Throws std::invalid_argument with the reason (unknown unit, unit of the wrong dimension, ...).
double parse_quantity(std::string_view text, Dim dim);

/// The quantity and the unit it was written in: value_si = number * factor (factor 1 for a bare
/// number). Used to state range errors in the user's own unit. Throws like parse_quantity().
struct ParsedQuantity {
  double value_si = 0.0;
  double factor = 1.0;
  std::string unit; ///< as written, empty for a bare number
};
ParsedQuantity parse_quantity_with_unit(std::string_view text, Dim dim);

/// "stress", "length", ... for messages.
std::string_view dim_name(Dim dim);
/// The SI unit of a dimension as written in messages ("Pa", "m", "rad", "1" for dimensionless).
std::string_view si_unit(Dim dim);
/// Every unit accepted for a dimension, comma separated, for messages and docs.
std::string accepted_units(Dim dim);
/// An SI value with four significant digits and its SI unit for messages: "9.6 m", "2e+07 Pa".
std::string format_quantity(double value_si, Dim dim);

/// A user input error: what() is the full "file:line: key = value: reason" message.
class CaseError : public std::runtime_error {
public:
  explicit CaseError(const std::string& message) : std::runtime_error(message) {}
};

/// Bounds for a scalar; open or closed at each end.
struct Range {
  double lo = -1e300;
  double hi = 1e300;
  bool lo_open = false;
  bool hi_open = false;
  static Range positive() { return {0.0, 1e300, true, false}; }
  static Range non_negative() { return {0.0, 1e300, false, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range left_open(double a, double b) { return {a, b, true, false}; }
};

class Case {
public:
  /// Loads and parses a TOML file, then applies overrides of the form "key.path=value" (the value
  /// is parsed as TOML, or taken as a string when that fails). Throws CaseError.
  static Case load(const std::filesystem::path& file,
                   const std::vector<std::string>& overrides = {});
  /// Parses TOML text (tests, generated cases); `name` stands for the file in messages.
  static Case from_string(std::string_view text, std::string name,
                          const std::vector<std::string>& overrides = {});

  Case(Case&&) noexcept;
  Case& operator=(Case&&) noexcept;
  Case(const Case&);
  ~Case();

  const std::string& name() const;
  bool has(std::string_view key) const;
  /// The TOML value of a key as written (file plus --set overrides), or nullptr; for readers whose
  /// values take the units of another case's keys (the sweep lists). Marks nothing as read.
  const toml::node* node(std::string_view key) const;

  /// A quantity with units, in SI, finite, within range; default used (and recorded) when absent.
  double quantity(std::string_view key, Dim dim, std::optional<double> default_value = {},
                  Range range = {});
  /// A list of quantities (e.g. angles), each checked like quantity().
  std::vector<double> quantity_list(std::string_view key, Dim dim,
                                    std::optional<std::vector<double>> default_value = {},
                                    Range range = {});
  std::int64_t integer(std::string_view key, std::optional<std::int64_t> default_value = {},
                       std::int64_t lo = INT64_MIN, std::int64_t hi = INT64_MAX);
  /// A list of integers (e.g. seeds), each within [lo, hi]; a single integer is a list of one.
  std::vector<std::int64_t>
  integer_list(std::string_view key, std::optional<std::vector<std::int64_t>> default_value = {},
               std::int64_t lo = INT64_MIN, std::int64_t hi = INT64_MAX);
  bool boolean(std::string_view key, std::optional<bool> default_value = {});
  /// A string; when `choices` is not empty the value must be one of them.
  std::string string(std::string_view key, std::optional<std::string> default_value = {},
                     const std::vector<std::string>& choices = {});
  /// Names of the sub-tables/keys directly under a table key (in file order).
  std::vector<std::string> keys_under(std::string_view table_key) const;
  /// Marks a key or a whole table as deliberately not read (e.g. the rocks of a library that this
  /// run does not use), so finish() does not call it unknown. Absent keys are ignored.
  void skip(std::string_view key);
  /// "file:line" of a key, "file (--set key=value)" for an override, "file" when absent.
  std::string location(std::string_view key) const;

  /// Throws CaseError naming file, line, key and reason.
  [[noreturn]] void fail(std::string_view key, std::string_view reason) const;
  /// Throws CaseError for the first key that was never read ("unknown key"), suggesting the
  /// closest key that was read when one is near (a typo).
  void finish() const;
  /// The resolved case: the file's values plus every default that was used, as TOML text.
  std::string resolved_toml() const;

private:
  Case();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace stratum::driver
