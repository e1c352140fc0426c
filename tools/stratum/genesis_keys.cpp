#include "genesis_keys.hpp"

#include <sstream>

namespace stratum::driver {

GenesisKeys GenesisKeys::of(const Case& c, const std::string& table) {
  const std::string porosity = table + ".porosity", locked_in = table + ".locked_in_stress";
  return {table, c.location(porosity), c.location(locked_in), c.has(porosity), c.has(locked_in)};
}

std::string GenesisKeys::describe(const dem::GenesisError& e) const {
  const bool porosity = e.parameter() == "porosity";
  if (table.empty() || !(porosity || e.parameter() == "locked_in_stress"))
    return e.what();
  // A target left at its default is said to be one: the user then knows to set it.
  std::ostringstream os;
  os << (porosity ? porosity_at : locked_in_at) << ": " << table << "." << e.parameter() << " = "
     << e.value() << (porosity ? "" : " Pa")
     << ((porosity ? porosity_set : locked_in_set) ? "" : " (the default)") << ": " << e.reason();
  return os.str();
}

} // namespace stratum::driver
