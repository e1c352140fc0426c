#pragma once
// Self-description of a contact model's parameters (STYLE.md: "models declare parameters (name,
// unit, default, doc)"). The driver uses the table to validate case files, echo resolved inputs and
// write docs; the models use it nowhere in their hot loops.
#include <string_view>

namespace stratum::dem {

/// One user-facing model parameter.
struct ModelParameterInfo {
  std::string_view name; ///< key in a case file, snake_case
  std::string_view unit; ///< SI unit ("Pa", "Pa/m", "rad", "-", ...)
  double default_value;  ///< default in SI units
  std::string_view doc;  ///< one line; says where the default comes from
};

} // namespace stratum::dem
