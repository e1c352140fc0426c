#pragma once
// Fracture pattern of a failed specimen: LA (along the weak planes), NLA (across them) or MF
// (mixed)
// ([P] §4.1; quantitative proxy of spec dem.md §7.6).
//   1. Cracks closer than `link_distance` (default 2 <R>) belong to one macro-crack (single
//   linkage).
//   2. The main crack is the macro-crack with the most cracks.
//   3. f_path_sj = fraction of the main crack's cracks that lie on smooth joints.
//   4. LA if f_path_sj >= 0.7, NLA if f_path_sj <= 0.2, MF otherwise.
#include <string>
#include <vector>

namespace stratum::driver {

struct CrackPoint {
  double x = 0.0;
  double y = 0.0;
  bool on_smooth_joint = false; ///< an SJ bond break (else a flat-joint element break)
};

struct FracturePattern {
  std::string pattern;       ///< "LA", "NLA", "MF", or "none" when there are no cracks
  double f_path_sj = 0.0;    ///< SJ fraction of the main crack [-]
  double f_fj = 0.0;         ///< FJ fraction of all cracks [-]
  std::size_t main_size = 0; ///< cracks in the main macro-crack
  std::size_t n_clusters = 0;
};

FracturePattern classify_fracture_pattern(const std::vector<CrackPoint>& cracks,
                                          double link_distance, double la_threshold = 0.7,
                                          double nla_threshold = 0.2);

} // namespace stratum::driver
