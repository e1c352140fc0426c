#pragma once
// Trend class I-V of a normalised-failure-strength curve NFS(beta) ([P] §2, Fig. 1):
//   I   fluctuates within a small range over the whole interval;
//   II  increases systematically over the whole interval;
//   III constant from 0 deg to 30-60 deg, then increases linearly;
//   IV  increases from 0 deg to 45-70 deg, then stays constant;
//   V   U-shaped.
// The paper classifies by eye; classify_nfs_trend is a documented rule built from those words:
//   1. V  if the lowest NFS at 30-60 deg lies more than `u_depth` (0.3) below both the mean at
//         beta <= 15 deg and the mean at beta >= 75 deg;
//   2. I  if the Spearman rank correlation of NFS with beta is below `rho_trend` (0.6) and the
//         least-squares line over 0-90 deg rises by less than `net_rise` (0.3 NFS): no systematic
//         trend and a small range;
//   3. II if the rank correlation is at least `rho_systematic` (0.9) and the least-squares slope of
//         NFS over each half (0-45 deg and 45-90 deg) rises by more than `half_rise` (0.05 NFS per
//         45 deg, about the scatter of repeated Brazilian tests): it increases over the whole
//         interval;
//   4. otherwise the better least-squares fit of two hinge shapes: III = c + s max(0, beta - h)
//   with
//      h in [30, 60] deg, IV = c + s min(beta, h) with h in [45, 70] deg (the hinge ranges of the
//      paper's definitions, scanned every 5 deg).
// On Table 1's 23 measured curves this agrees with the paper's labels for 19 (tests/driver/
// test_nfs_trend.cpp prints the four it does not: curves 16, 17, 22, 23, whose labels the paper
// gave by eye; e.g. curve 17, labelled III, is flat to 30 deg, rises to 60 deg and is flat again,
// which is the paper's own definition of IV).
#include <string>
#include <vector>

namespace stratum::driver {

struct TrendRule {
  double u_depth = 0.3;        ///< NFS depth of the middle below both ends for a U shape [-]
  double rho_trend = 0.6;      ///< rank correlation below which there is no systematic trend [-]
  double net_rise = 0.3;       ///< largest rise of the 0-90 deg line of a fluctuating curve [-]
  double rho_systematic = 0.9; ///< rank correlation from which the rise is systematic [-]
  double half_rise = 0.05;     ///< least NFS rise per 45 deg in each half for trend II [-]
};

/// Trend class "I".."V" of the curve (beta in degrees, any strength unit; it is normalised here).
/// Needs at least 4 angles spanning 0-90 deg with at least one angle <= 15 and one >= 75 deg;
/// throws std::invalid_argument otherwise.
std::string classify_nfs_trend(const std::vector<double>& beta_deg,
                               const std::vector<double>& strength, const TrendRule& rule = {});

/// Spearman rank correlation (average ranks for ties).
double spearman_rank_correlation(const std::vector<double>& x, const std::vector<double>& y);

} // namespace stratum::driver
