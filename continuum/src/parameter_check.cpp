#include "stratum/continuum/parameter_check.hpp"

#include <cmath>
#include <sstream>

namespace stratum::continuum {

namespace {
std::string format_message(std::string_view name, double value, std::string_view reason) {
  std::ostringstream os;
  os.precision(12);
  os << name << " = " << value << ": " << reason;
  return os.str();
}
} // namespace

InvalidParameter::InvalidParameter(std::string_view name, double value, std::string_view reason)
    : std::invalid_argument(format_message(name, value, reason)) {}

void require_finite(std::string_view name, double value) {
  if (!std::isfinite(value)) {
    throw InvalidParameter(name, value, "must be a finite number");
  }
}

void require_positive(std::string_view name, double value) {
  require_finite(name, value);
  if (!(value > 0.0)) {
    throw InvalidParameter(name, value, "must be > 0");
  }
}

void require_non_negative(std::string_view name, double value) {
  require_finite(name, value);
  if (value < 0.0) {
    throw InvalidParameter(name, value, "must be >= 0");
  }
}

void require_in_left_open(std::string_view name, double value, double lo, double hi) {
  require_finite(name, value);
  if (!(value > lo && value <= hi)) {
    std::ostringstream os;
    os << "must lie in (" << lo << ", " << hi << "]";
    throw InvalidParameter(name, value, os.str());
  }
}

void require_in_closed(std::string_view name, double value, double lo, double hi) {
  require_finite(name, value);
  if (!(value >= lo && value <= hi)) {
    std::ostringstream os;
    os << "must lie in [" << lo << ", " << hi << "]";
    throw InvalidParameter(name, value, os.str());
  }
}

} // namespace stratum::continuum
