#include "crack_table.hpp"

#include <cstdio>

namespace stratum::driver {

std::string crack_table_csv(const dem::CrackLog& log) {
  std::string csv = "x_m,y_m,nx,ny,type,step,time_s\n";
  char buf[256];
  for (const auto& e : log.events()) {
    std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.6g,%.6g,%s,%lld,%.9g\n", e.x, e.y, e.nx, e.ny,
                  std::string(dem::crack_mode_name(e.mode)).c_str(), static_cast<long long>(e.step),
                  e.time);
    csv += buf;
  }
  return csv;
}

} // namespace stratum::driver
