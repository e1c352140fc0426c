#include "genesis_keys.hpp"

#include <sstream>

namespace stratum::driver {

GenesisKeys GenesisKeys::of(const Case& c, const std::string& table) {
  return {table, c.location(table + ".porosity"), c.location(table + ".locked_in_stress")};
}

std::string GenesisKeys::describe(const dem::GenesisError& e) const {
  const bool porosity = e.parameter() == "porosity";
  if (table.empty() || !(porosity || e.parameter() == "locked_in_stress"))
    return e.what();
  std::ostringstream os;
  os << (porosity ? porosity_at : locked_in_at) << ": " << table << "." << e.parameter() << " = "
     << e.value() << (porosity ? "" : " Pa") << ": " << e.reason();
  return os.str();
}

} // namespace stratum::driver
