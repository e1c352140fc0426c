#pragma once
// Checks of user-facing physical parameters. A failed check throws InvalidParameter with a message
// that names the quantity, its value and the reason (brief: "bad input never runs silently wrong").
#include <stdexcept>
#include <string>
#include <string_view>

namespace stratum::dem {

/// Thrown for a physically invalid parameter; what() reads "<name> = <value>: <reason>".
class InvalidParameter : public std::invalid_argument {
public:
  InvalidParameter(std::string_view name, double value, std::string_view reason);
};

/// Throws unless value is finite and > 0.
void require_positive(std::string_view name, double value);
/// Throws unless value is finite and >= 0.
void require_non_negative(std::string_view name, double value);
/// Throws unless value is finite.
void require_finite(std::string_view name, double value);
/// Throws unless lo < value <= hi (a half-open interval such as a timestep safety factor in (0,
/// √2]).
void require_in_left_open(std::string_view name, double value, double lo, double hi);
/// Throws unless lo <= value <= hi.
void require_in_closed(std::string_view name, double value, double lo, double hi);

} // namespace stratum::dem
