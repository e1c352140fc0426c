#include "calibration_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace stratum::driver {

namespace {

void require(bool ok, const char* what) {
  if (!ok)
    throw std::invalid_argument(std::string("calibration search: ") + what);
}

double checked_log(double v, double x) {
  if (!std::isfinite(v) || v <= 0.0) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "calibration search: the evaluation at x = %.6g returned %.6g (must be finite "
                  "and > 0)",
                  x, v);
    throw std::runtime_error(buf);
  }
  return std::log(v);
}

} // namespace

double rms(const std::vector<double>& v) {
  if (v.empty())
    return 0.0;
  double s = 0.0;
  for (double r : v)
    s += r * r;
  return std::sqrt(s / static_cast<double>(v.size()));
}

MonotoneSearchResult solve_monotone(const std::function<double(double)>& f, double x0,
                                    const MonotoneSearchOptions& o, const SearchPoint* known) {
  require(o.target > 0.0 && std::isfinite(o.target), "target must be > 0");
  require(o.tolerance > 0.0, "tolerance must be > 0");
  require(o.max_runs >= 1, "max_runs must be >= 1");
  require(o.lower > 0.0 && o.upper > o.lower, "bounds must satisfy 0 < lower < upper");
  require(o.exponent != 0.0 && std::isfinite(o.exponent), "exponent must be finite and != 0");
  require(o.max_step_factor > 1.0, "max_step_factor must be > 1");
  require(x0 >= o.lower && x0 <= o.upper, "x0 must lie within the bounds");

  const double lt = std::log(o.target);
  const double ulo = std::log(o.lower), uhi = std::log(o.upper);
  const double dir = o.exponent > 0.0 ? 1.0 : -1.0;
  MonotoneSearchResult r;
  // Points as (u, g = ln f − ln target).
  std::vector<std::pair<double, double>> pts;
  auto add = [&](double x, double v) {
    r.history.push_back({x, v});
    pts.emplace_back(std::log(x), checked_log(v, x) - lt);
    const double e = v / o.target - 1.0;
    if (r.history.size() == 1 || std::abs(e) < std::abs(r.rel_error)) {
      r.x = x;
      r.f = v;
      r.rel_error = e;
    }
  };
  auto evaluate = [&](double u) {
    const double x = std::exp(std::clamp(u, ulo, uhi));
    // exp(log(bound)) may miss the bound by an ulp; keep the bound itself.
    const double xc = u <= ulo ? o.lower : (u >= uhi ? o.upper : x);
    ++r.n_runs;
    add(xc, f(xc));
  };
  if (known != nullptr)
    add(known->x, known->f);
  else
    evaluate(std::log(x0));

  double step_cap = std::log(o.max_step_factor);
  // The bracket once found: (ua, ga < 0) and (ub, gb > 0). `kept` says which end survived the
  // previous regula-falsi step (−1: a, +1: b, 0: none yet) for the Illinois rule.
  bool have_bracket = false;
  double ua = 0.0, ga = 0.0, ub = 0.0, gb = 0.0;
  int kept = 0;
  for (;;) {
    if (std::abs(r.rel_error) <= o.tolerance) {
      r.met = true;
      r.status = "met";
      return r;
    }
    if (!have_bracket) {
      // The tightest bracket among the points: g < 0 closest to 0 and g > 0 closest to 0 (with a
      // monotone f these are neighbours in u).
      int ineg = -1, ipos = -1;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const double g = pts[i].second;
        if (g < 0.0 && (ineg < 0 || g > pts[ineg].second))
          ineg = static_cast<int>(i);
        if (g > 0.0 && (ipos < 0 || g < pts[ipos].second))
          ipos = static_cast<int>(i);
      }
      if (ineg >= 0 && ipos >= 0) {
        have_bracket = true;
        ua = pts[ineg].first;
        ga = pts[ineg].second;
        ub = pts[ipos].first;
        gb = pts[ipos].second;
      }
    }
    r.bracketed = have_bracket;
    const auto last = pts.back();
    if (!have_bracket) {
      // Direction of u that moves f toward the target; on a bound in that direction, no point of
      // the allowed range can do better (f is monotone).
      const double want = last.second < 0.0 ? dir : -dir;
      const bool at_bound =
          (want > 0.0 && last.first >= uhi - 1e-12) || (want < 0.0 && last.first <= ulo + 1e-12);
      if (at_bound) {
        r.status = "unreachable";
        return r;
      }
    }
    if (r.n_runs >= o.max_runs) {
      r.status = "budget";
      return r;
    }
    double u_next;
    if (have_bracket) {
      u_next = ua - ga * (ub - ua) / (gb - ga);
      // Keep the new point clearly inside the bracket (5 % of its width from either end), so a
      // flat end does not stall the search on one side.
      const double lo = std::min(ua, ub), hi = std::max(ua, ub), w = hi - lo;
      u_next = std::clamp(u_next, lo + 0.05 * w, hi - 0.05 * w);
    } else {
      double slope = o.exponent;
      if (pts.size() >= 2) {
        const auto& prev = pts[pts.size() - 2];
        const double du = last.first - prev.first;
        // A secant of the wrong sign is noise: keep the power-law guess. A nearly flat one (a
        // plateau) gives a long step, which the cap limits.
        if (std::abs(du) > 1e-12 && (last.second - prev.second) / du * dir > 0.0)
          slope = (last.second - prev.second) / du;
      }
      u_next = last.first + std::clamp(-last.second / slope, -step_cap, step_cap);
      step_cap *= 2.0; // bracket expansion: every non-bracketing step may go twice as far
    }
    evaluate(u_next);
    if (have_bracket) {
      const double u = pts.back().first, g = pts.back().second;
      if (g < 0.0) { // replaces a; b survives
        if (kept == +1)
          gb *= 0.5; // Illinois: b survived twice, halve its residual
        ua = u;
        ga = g;
        kept = +1;
      } else {
        if (kept == -1)
          ga *= 0.5;
        ub = u;
        gb = g;
        kept = -1;
      }
    }
  }
}

namespace {

// Solves the 2x2 system (A + λ diag(A)) d = b; returns false when singular.
bool solve2(const double a[2][2], const double b[2], double lambda, double d[2]) {
  const double m00 = a[0][0] * (1.0 + lambda), m11 = a[1][1] * (1.0 + lambda);
  const double m01 = a[0][1], m10 = a[1][0];
  const double det = m00 * m11 - m01 * m10;
  const double scale = std::abs(m00 * m11) + std::abs(m01 * m10);
  if (!(std::abs(det) > 1e-14 * scale) || scale == 0.0)
    return false;
  d[0] = (b[0] * m11 - m01 * b[1]) / det;
  d[1] = (m00 * b[1] - m10 * b[0]) / det;
  return true;
}

} // namespace

LeastSquaresResult least_squares_2d(const ResidualBatch& residuals, std::array<double, 2> x0,
                                    const LeastSquaresOptions& o, const LeastSquaresPoint* known) {
  require(o.tolerance > 0.0, "tolerance must be > 0");
  require(o.max_runs >= 3, "max_runs of the 2D search must be >= 3 (a point and two differences)");
  require(o.difference_factor > 1.0 && o.initial_step_factor > 1.0 &&
              o.max_step_factor >= o.initial_step_factor,
          "step factors must be > 1 and max_step_factor >= initial_step_factor");
  for (int k = 0; k < 2; ++k) {
    require(o.lower[k] > 0.0 && o.upper[k] > o.lower[k], "bounds must satisfy 0 < lower < upper");
    require(x0[k] >= o.lower[k] && x0[k] <= o.upper[k], "x0 must lie within the bounds");
  }
  LeastSquaresResult r;
  auto make_point = [&](const std::array<double, 2>& x, std::vector<double> res) {
    for (double v : res)
      if (!std::isfinite(v))
        throw std::runtime_error("calibration search: a residual is not finite");
    LeastSquaresPoint p{x, std::move(res), 0.0};
    p.rms = rms(p.residuals);
    r.history.push_back(p);
    if (r.history.size() == 1 || p.rms < r.best.rms)
      r.best = p;
    return p;
  };
  auto clamp_x = [&](std::array<double, 2> x) {
    for (int k = 0; k < 2; ++k)
      x[k] = std::clamp(x[k], o.lower[k], o.upper[k]);
    return x;
  };
  auto run_batch = [&](const std::vector<std::array<double, 2>>& xs) {
    auto res = residuals(xs);
    if (res.size() != xs.size())
      throw std::runtime_error("calibration search: the evaluator returned a wrong batch size");
    r.n_runs += static_cast<int>(xs.size());
    std::vector<LeastSquaresPoint> out;
    for (std::size_t i = 0; i < xs.size(); ++i)
      out.push_back(make_point(xs[i], std::move(res[i])));
    return out;
  };

  LeastSquaresPoint cur =
      known != nullptr ? make_point(known->x, known->residuals) : run_batch({x0}).front();
  const std::size_t n = cur.residuals.size();
  require(n >= 1, "the residual vector must not be empty");
  if (cur.rms <= o.tolerance) {
    r.met = true;
    r.status = "met";
    return r;
  }
  if (r.n_runs + 2 > o.max_runs) {
    r.status = "budget";
    return r;
  }
  // One-sided differences in u = ln x (both in one batch), taken downwards: lowering a joint
  // strength makes it govern more specimens, so the difference sees it, whereas raising one that
  // already no longer governs (the matrix fails first, [P] §4.3) changes nothing. A difference that
  // would leave the bounds is taken upwards.
  std::vector<std::array<double, 2>> xs(2, cur.x);
  double hu[2];
  for (int k = 0; k < 2; ++k) {
    double h = -std::log(o.difference_factor);
    if (cur.x[k] / o.difference_factor < o.lower[k])
      h = -h;
    xs[k][k] = cur.x[k] * std::exp(h);
    xs[k] = clamp_x(xs[k]);
    hu[k] = std::log(xs[k][k] / cur.x[k]);
  }
  const auto fd = run_batch(xs);
  std::vector<std::array<double, 2>> jac(n); // J[i][k] = ∂r_i/∂u_k
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 2; ++k)
      jac[i][k] = hu[k] != 0.0 ? (fd[k].residuals.at(i) - cur.residuals[i]) / hu[k] : 0.0;
  // A finite-difference point may already be better than the centre: move there.
  for (const auto& p : fd)
    if (p.rms < cur.rms)
      cur = p;

  double radius = std::log(o.initial_step_factor);
  const double max_radius = std::log(o.max_step_factor);
  const double min_radius = std::log(1.01);
  for (;;) {
    if (r.best.rms <= o.tolerance) {
      r.met = true;
      r.status = "met";
      return r;
    }
    if (r.n_runs >= o.max_runs) {
      r.status = "budget";
      return r;
    }
    if (radius < min_radius) {
      r.status = "stalled";
      return r;
    }
    // Normal equations JᵀJ d = −Jᵀ r with a small Levenberg–Marquardt damping (1e-3) for a
    // nearly singular JᵀJ (a parameter with little effect, e.g. the SJ tensile strength [P] §4.3).
    double a[2][2] = {{0, 0}, {0, 0}}, b[2] = {0, 0};
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 2; ++k) {
        b[k] -= jac[i][k] * cur.residuals[i];
        for (int l = 0; l < 2; ++l)
          a[k][l] += jac[i][k] * jac[i][l];
      }
    double d[2] = {0, 0};
    // A parameter the residuals do not (yet) depend on has a zero column: step in the other one
    // alone (1D Gauss–Newton) rather than give up.
    const double tr = a[0][0] + a[1][1];
    const bool flat0 = !(a[0][0] > 1e-12 * tr), flat1 = !(a[1][1] > 1e-12 * tr);
    if (tr <= 0.0 || (flat0 && flat1)) {
      r.status = "stalled"; // the residuals do not depend on either parameter
      return r;
    }
    if (flat0 || flat1) {
      const int k = flat0 ? 1 : 0;
      d[k] = b[k] / a[k][k];
    } else if (!solve2(a, b, 1e-3, d) && !solve2(a, b, 1.0, d)) {
      r.status = "stalled";
      return r;
    }
    const double len = std::max(std::abs(d[0]), std::abs(d[1]));
    if (len > radius) {
      d[0] *= radius / len;
      d[1] *= radius / len;
    }
    std::array<double, 2> xn{cur.x[0] * std::exp(d[0]), cur.x[1] * std::exp(d[1])};
    xn = clamp_x(xn);
    const double du[2] = {std::log(xn[0] / cur.x[0]), std::log(xn[1] / cur.x[1])};
    if (std::abs(du[0]) < 1e-12 && std::abs(du[1]) < 1e-12) {
      r.status = "stalled"; // the step points out of the bounds on both parameters
      return r;
    }
    const LeastSquaresPoint p = run_batch({xn}).front();
    // Broyden rank-one update with the step actually taken (after clamping): the model then
    // reproduces the change of the residuals along it.
    const double dd = du[0] * du[0] + du[1] * du[1];
    for (std::size_t i = 0; i < n; ++i) {
      const double pred = jac[i][0] * du[0] + jac[i][1] * du[1];
      const double c = (p.residuals[i] - cur.residuals[i] - pred) / dd;
      jac[i][0] += c * du[0];
      jac[i][1] += c * du[1];
    }
    if (p.rms < cur.rms) {
      cur = p;
      radius = std::min(2.0 * radius, max_radius);
    } else {
      radius *= 0.5;
    }
  }
}

std::string unmet_target_message(const std::string& name, double target, double achieved,
                                 double unit_scale, const std::string& unit,
                                 const std::string& reason, const std::string& parameter, double x,
                                 double x_scale, const std::string& x_unit) {
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "target %s = %.4g %s cannot be met (%s): the closest achieved is %.4g %s (%+.1f %%) "
      "at %s = %.4g %s",
      name.c_str(), target / unit_scale, unit.c_str(), reason.c_str(), achieved / unit_scale,
      unit.c_str(), 100.0 * (achieved / target - 1.0), parameter.c_str(), x / x_scale,
      x_unit.c_str());
  return buf;
}

} // namespace stratum::driver
