#include "genesis_keys.hpp"

#include <sstream>

namespace stratum::driver {

GenesisKeys GenesisKeys::of(const Case& c, const std::string& table) {
  GenesisKeys k{table, {}};
  for (const char* parameter : {"porosity", "locked_in_stress"}) {
    const std::string key = table + "." + parameter;
    k.targets.push_back({parameter, c.location(key), c.has(key)});
  }
  return k;
}

std::string GenesisKeys::describe(const dem::GenesisError& e) const {
  for (const Target& t : targets) {
    if (t.parameter != e.parameter())
      continue;
    // A target left at its default is said to be one: the user then knows to set it.
    std::ostringstream os;
    os << t.at << ": " << table << "." << t.parameter << " = " << e.value()
       << (e.unit() == "-" ? "" : " " + e.unit()) << (t.set ? "" : " (the default)") << ": "
       << e.reason();
    return os.str();
  }
  return e.what();
}

} // namespace stratum::driver
