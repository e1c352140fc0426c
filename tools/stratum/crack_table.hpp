#pragma once
// cracks.csv: every crack of a run, one row per event (issue 7 outputs; the Brazilian and UCS
// specimens and the tunnel write the same table).
#include "stratum/dem/crack_log.hpp"

#include <string>

namespace stratum::driver {

/// The CSV text "x_m,y_m,nx,ny,type,step,time_s" with one row per crack event of `log`.
std::string crack_table_csv(const dem::CrackLog& log);

} // namespace stratum::driver
