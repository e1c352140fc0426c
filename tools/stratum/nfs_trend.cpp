#include "nfs_trend.hpp"

#include "load_curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace stratum::driver {

namespace {

// Angles come from radians (30 deg -> 29.999999999999996): the windows' edges take a slack far
// below any angle step, so an angle on an edge is inside as the rule's words say.
constexpr double edge_slack_deg = 1e-6;

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(),
                   [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) {
      ++j;
    }
    const double avg = 0.5 * static_cast<double>(i + j);
    for (std::size_t k = i; k <= j; ++k) {
      r[idx[k]] = avg;
    }
    i = j + 1;
  }
  return r;
}

// Residual sum of squares of the least-squares fit y ~ c0 + c1 * basis.
double line_fit_rss(const std::vector<double>& basis, const std::vector<double>& y) {
  const auto n = static_cast<double>(y.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    sx += basis[i];
    sy += y[i];
    sxx += basis[i] * basis[i];
    sxy += basis[i] * y[i];
  }
  const double det = n * sxx - sx * sx;
  double c0 = sy / n;
  double c1 = 0.0;
  if (std::fabs(det) > 1e-300) {
    c1 = (n * sxy - sx * sy) / det;
    c0 = (sy - c1 * sx) / n;
  }
  double rss = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double r = y[i] - (c0 + c1 * basis[i]);
    rss += r * r;
  }
  return rss;
}

// Least-squares slope of y over x for the samples with lo <= x <= hi.
double window_slope(const std::vector<double>& x, const std::vector<double>& y, double lo,
                    double hi) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] >= lo - edge_slack_deg && x[i] <= hi + edge_slack_deg) {
      sx += x[i];
      sy += y[i];
      sxx += x[i] * x[i];
      sxy += x[i] * y[i];
      n += 1.0;
    }
  }
  const double det = n * sxx - sx * sx;
  return (n >= 2.0 && det > 0.0) ? (n * sxy - sx * sy) / det : 0.0;
}

template <class Shape>
double best_hinge_rss(const std::vector<double>& beta, const std::vector<double>& y, double h_lo,
                      double h_hi, Shape shape) {
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> basis(beta.size());
  for (double h = h_lo; h <= h_hi + 1e-9; h += 5.0) {
    for (std::size_t i = 0; i < beta.size(); ++i) {
      basis[i] = shape(beta[i], h);
    }
    best = std::min(best, line_fit_rss(basis, y));
  }
  return best;
}

} // namespace

double spearman_rank_correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const auto rx = ranks(x);
  const auto ry = ranks(y);
  const auto n = static_cast<double>(x.size());
  const double mx = std::accumulate(rx.begin(), rx.end(), 0.0) / n;
  const double my = std::accumulate(ry.begin(), ry.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mx) * (ry[i] - my);
    sxx += (rx[i] - mx) * (rx[i] - mx);
    syy += (ry[i] - my) * (ry[i] - my);
  }
  return (sxx > 0.0 && syy > 0.0) ? sxy / std::sqrt(sxx * syy) : 0.0;
}

std::string classify_nfs_trend(const std::vector<double>& beta_deg,
                               const std::vector<double>& strength, const TrendRule& rule) {
  if (beta_deg.size() != strength.size() || beta_deg.size() < 4) {
    throw std::invalid_argument("NFS trend needs at least 4 (angle, strength) pairs");
  }
  const auto nfs = normalised_strength(strength);
  double lo_sum = 0, hi_sum = 0, mid_min = std::numeric_limits<double>::infinity();
  int n_lo = 0, n_hi = 0;
  for (std::size_t i = 0; i < nfs.size(); ++i) {
    if (beta_deg[i] <= 15.0 + edge_slack_deg) {
      lo_sum += nfs[i];
      ++n_lo;
    }
    if (beta_deg[i] >= 75.0 - edge_slack_deg) {
      hi_sum += nfs[i];
      ++n_hi;
    }
    if (beta_deg[i] >= 30.0 - edge_slack_deg && beta_deg[i] <= 60.0 + edge_slack_deg) {
      mid_min = std::min(mid_min, nfs[i]);
    }
  }
  if (n_lo == 0 || n_hi == 0 || !std::isfinite(mid_min)) {
    throw std::invalid_argument("NFS trend needs angles <= 15 deg, in 30-60 deg and >= 75 deg");
  }
  if (std::min(lo_sum / n_lo, hi_sum / n_hi) - mid_min > rule.u_depth) {
    return "V";
  }
  const double rho = spearman_rank_correlation(beta_deg, nfs);
  if (rho < rule.rho_trend && window_slope(beta_deg, nfs, 0.0, 90.0) * 90.0 < rule.net_rise) {
    return "I";
  }
  if (rho >= rule.rho_systematic &&
      window_slope(beta_deg, nfs, 0.0, 45.0) * 45.0 > rule.half_rise &&
      window_slope(beta_deg, nfs, 45.0, 90.0) * 45.0 > rule.half_rise) {
    return "II";
  }
  const double rss3 = best_hinge_rss(beta_deg, nfs, 30.0, 60.0,
                                     [](double b, double h) { return std::max(0.0, b - h); });
  const double rss4 =
      best_hinge_rss(beta_deg, nfs, 45.0, 70.0, [](double b, double h) { return std::min(b, h); });
  return rss3 <= rss4 ? "III" : "IV";
}

} // namespace stratum::driver
