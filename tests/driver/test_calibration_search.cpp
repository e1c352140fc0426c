// ctest-labels: unit
// The searches of `stratum calibrate` (calibration_search.hpp, issue 8) on analytic functions:
// bracketing, convergence, budget exhaustion, unreachable targets and their message.
#include "calibration_search.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

using namespace stratum::driver;

namespace {

MonotoneSearchOptions options(double target, double lo, double hi, double exponent = 1.0) {
  MonotoneSearchOptions o;
  o.target = target;
  o.tolerance = 0.02;
  o.max_runs = 8;
  o.lower = lo;
  o.upper = hi;
  o.exponent = exponent;
  return o;
}

} // namespace

TEST_CASE("solve_monotone: an exact power law is met in one step from the right exponent") {
  int n = 0;
  auto f = [&](double x) {
    ++n;
    return 0.56 * x; // E0 = 0.56 Ē_c, the ratio measured for the paper's rocks (docs/validation.md)
  };
  // 30 GPa → E0 = 16.8 GPa: the step ×1.7 lies within the first step cap (×4).
  const auto r = solve_monotone(f, 30e9, options(28.6e9, 1e9, 1e12));
  CHECK(r.met);
  CHECK(r.status == "met");
  // Start + one secant step on an exact power law with the right exponent.
  CHECK(r.n_runs == 2);
  CHECK(n == 2);
  // The power-law step is exact up to rounding: 1e-12 relative.
  CHECK(r.x == doctest::Approx(28.6e9 / 0.56).epsilon(1e-12));
}

TEST_CASE(
    "solve_monotone: a saturating function with a wrong exponent guess is bracketed and met") {
  // E90(k) of a series layer model (spec dem.md §10.9): 1/E90 = 1/E0 + 1/(k s), s = 5 mm.
  const double e0 = 28e9, s = 5e-3;
  auto f = [&](double k) { return 1.0 / (1.0 / e0 + 1.0 / (k * s)); };
  const double target = 19.4e9;
  MonotoneSearchOptions o = options(target, 1e11, 1e16, 3.0); // exponent far too large
  o.tolerance = 0.001;
  o.max_runs = 20;
  const auto r = solve_monotone(f, 1e12, o);
  CHECK(r.met);
  // The secant corrects the bad guess within a few runs (3 here; 8 leaves room for a changed rule).
  CHECK(r.n_runs <= 8);
  CHECK(std::abs(r.f / target - 1.0) <= 0.001);
  // The closed form k = 1/(s (1/E90 − 1/E0)); 1 % because the tolerance is 0.1 % on f and
  // d ln f / d ln k ≈ 0.3 here, so x may be off by ~0.3 % · 1/0.3 ≈ 0.3 %, with margin.
  CHECK(r.x == doctest::Approx(1.0 / (s * (1.0 / target - 1.0 / e0))).epsilon(0.01));
  // Each history point is one evaluation (no known point given).
  CHECK(r.history.size() == static_cast<std::size_t>(r.n_runs));
}

TEST_CASE("solve_monotone: an overshooting guess brackets the target, then regula falsi") {
  // f = x^0.3 with the guess 0.1 and a wide step cap: the first step goes to x = 2^10, where
  // f = 8 lies beyond the target 2, so the search has a bracket.
  auto f = [](double x) { return std::pow(x, 0.3); };
  MonotoneSearchOptions o = options(2.0, 1e-3, 1e6, 0.1);
  o.max_step_factor = 1e4;
  o.tolerance = 1e-4;
  o.max_runs = 20;
  const auto r = solve_monotone(f, 1.0, o);
  CHECK(r.met);
  CHECK(r.bracketed);
  // 1e-4 on f = x^0.3 is 3.3e-4 on x; 1e-3 leaves a margin.
  CHECK(r.x == doctest::Approx(std::pow(2.0, 1.0 / 0.3)).epsilon(1e-3));
}

TEST_CASE("solve_monotone: a decreasing function and bracket expansion from far away") {
  // f = 1/x^2: to go from f(1) = 1 to 1e-6 needs x = 1000, far beyond the first step cap (×4).
  auto f = [](double x) { return 1.0 / (x * x); };
  MonotoneSearchOptions o = options(1e-6, 1e-3, 1e6, -0.5); // direction right, slope too small
  o.max_runs = 12;
  const auto r = solve_monotone(f, 1.0, o);
  CHECK(r.met);
  // 2 %/2 on x for a 2 % tolerance on f = x^-2 (plus the margin of the check itself).
  CHECK(r.x == doctest::Approx(1000.0).epsilon(0.011));
}

TEST_CASE("solve_monotone: regula falsi converges on a noisy step-like monotone function") {
  // A strength-like response with plateaus (crack paths switching): floor to 0.5 % steps.
  auto f = [](double x) { return std::floor(x * 200.0) / 200.0 + 0.001; };
  MonotoneSearchOptions o = options(3.3, 0.1, 100.0);
  o.tolerance = 0.02;
  const auto r = solve_monotone(f, 1.0, o);
  CHECK(r.met);
  CHECK(std::abs(r.f / 3.3 - 1.0) <= 0.02);
}

TEST_CASE("solve_monotone: budget exhaustion returns the best point with status budget") {
  auto f = [](double x) { return std::pow(x, 0.1); }; // nearly flat: steps are capped
  MonotoneSearchOptions o = options(100.0, 1e-3, 1e30, 1.0);
  o.max_runs = 3;
  const auto r = solve_monotone(f, 1.0, o);
  CHECK_FALSE(r.met);
  CHECK(r.status == "budget");
  CHECK(r.n_runs == 3);
  // The best point is the last one (f increases along the way) and it is below the target.
  CHECK(r.f == doctest::Approx(r.history.back().f));
  CHECK(r.f < 100.0);
}

TEST_CASE("solve_monotone: a target beyond the saturation is unreachable at the bound") {
  const double e0 = 28e9, s = 5e-3;
  auto f = [&](double k) { return 1.0 / (1.0 / e0 + 1.0 / (k * s)); };
  MonotoneSearchOptions o = options(30e9, 1e11, 1e15, 0.3); // above E0: never reached
  o.max_runs = 20;
  const auto r = solve_monotone(f, 1e12, o);
  CHECK_FALSE(r.met);
  CHECK(r.status == "unreachable");
  CHECK(r.x == doctest::Approx(1e15)); // it ended on the upper bound ...
  CHECK(r.n_runs < 20);                // ... before the budget was spent
  const std::string msg =
      unmet_target_message("E90", 30e9, r.f, 1e9, "GPa", "E90 saturates below the target",
                           "smooth_joint.normal_stiffness", r.x, 1e9, "GPa/m");
  CHECK(msg.find("target E90 = 30 GPa cannot be met") != std::string::npos);
  CHECK(msg.find("closest achieved is 27.") != std::string::npos);
  CHECK(msg.find("smooth_joint.normal_stiffness = 1e+06 GPa/m") != std::string::npos);
}

TEST_CASE("solve_monotone: bad options are rejected") {
  auto f = [](double x) { return x; };
  MonotoneSearchOptions o = options(1.0, 0.1, 10.0);
  o.max_runs = 0;
  CHECK_THROWS_AS(solve_monotone(f, 1.0, o), std::invalid_argument);
  o = options(1.0, 0.1, 10.0);
  CHECK_THROWS_AS(solve_monotone(f, 20.0, o), std::invalid_argument); // x0 outside the bounds
  o.exponent = 0.0;
  CHECK_THROWS_AS(solve_monotone(f, 1.0, o), std::invalid_argument);
  auto bad = [](double) { return -1.0; };
  CHECK_THROWS_AS(solve_monotone(bad, 1.0, options(1.0, 0.1, 10.0)), std::runtime_error);
}

TEST_CASE("solve_monotone: a known first point costs no run") {
  int n = 0;
  auto f = [&](double x) {
    ++n;
    return 2.0 * x;
  };
  const SearchPoint known{1.0, 2.0};
  const auto r = solve_monotone(f, 1.0, options(2.01, 0.1, 10.0), &known);
  CHECK(r.met);
  CHECK(n == 0);
  CHECK(r.n_runs == 0);
}

namespace {

// An NFS-like model: strength at β is the lesser of a joint-sliding term (∝ c_b, falls with β ...
// rises here as the joint turns away) plus a weak σ_c term, and a matrix term.
std::vector<double> nfs_model(const std::array<double, 2>& x) {
  const double betas[] = {0.0, 30.0, 60.0, 90.0};
  std::vector<double> s;
  for (double b : betas) {
    const double joint = 0.2 * x[1] * (1.0 + 2.0 * b / 90.0) + 0.05 * x[0];
    const double matrix = 10.0;
    s.push_back(std::min(joint, matrix) + 0.01 * b / 90.0);
  }
  double m = 0.0;
  for (double v : s)
    m = std::max(m, v);
  for (double& v : s)
    v /= m;
  return s;
}

} // namespace

TEST_CASE("least_squares_2d: converges to a reachable NFS curve and counts its runs") {
  const auto target = nfs_model({5.0, 12.0});
  int n_eval = 0;
  ResidualBatch res = [&](const std::vector<std::array<double, 2>>& xs) {
    std::vector<std::vector<double>> out;
    for (const auto& x : xs) {
      ++n_eval;
      auto v = nfs_model(x);
      for (std::size_t i = 0; i < v.size(); ++i)
        v[i] -= target[i];
      out.push_back(v);
    }
    return out;
  };
  LeastSquaresOptions o;
  o.tolerance = 0.01;
  o.max_runs = 15;
  o.lower = {0.1, 0.1};
  o.upper = {500.0, 500.0};
  const auto r = least_squares_2d(res, {2.0, 30.0}, o);
  CHECK(r.met);
  CHECK(r.best.rms <= 0.01);
  CHECK(r.n_runs == n_eval);
  CHECK(r.n_runs <= 15);
}

TEST_CASE("least_squares_2d: an out-of-reach curve ends on the budget or stalls, not met") {
  // NFS above the model's reach at low angles: the best is a compromise, RMS > tolerance.
  const std::vector<double> target = {1.0, 0.2, 1.0, 0.3};
  ResidualBatch res = [&](const std::vector<std::array<double, 2>>& xs) {
    std::vector<std::vector<double>> out;
    for (const auto& x : xs) {
      auto v = nfs_model(x);
      for (std::size_t i = 0; i < v.size(); ++i)
        v[i] -= target[i];
      out.push_back(v);
    }
    return out;
  };
  LeastSquaresOptions o;
  o.tolerance = 0.05;
  o.max_runs = 8;
  o.lower = {0.1, 0.1};
  o.upper = {500.0, 500.0};
  const auto r = least_squares_2d(res, {5.0, 12.0}, o);
  CHECK_FALSE(r.met);
  CHECK((r.status == "budget" || r.status == "stalled"));
  CHECK(r.n_runs <= 8);
  // The best point is never worse than the start.
  CHECK(r.best.rms <= r.history.front().rms);
  o.max_runs = 2;
  CHECK_THROWS_AS(least_squares_2d(res, {5.0, 12.0}, o), std::invalid_argument);
}

TEST_CASE(
    "least_squares_2d: a parameter the residuals do not depend on does not stall the search") {
  // Residuals depend on x[0] only (an SJ strength that no longer governs any specimen): the
  // Jacobian column of x[1] is zero, and the search must still solve for x[0].
  ResidualBatch res = [](const std::vector<std::array<double, 2>>& xs) {
    std::vector<std::vector<double>> out;
    for (const auto& x : xs) {
      const double e = std::log(x[0] / 5.0);
      out.push_back({0.3 * e, 0.2 * e, 0.1 * std::tanh(e)});
    }
    return out;
  };
  LeastSquaresOptions o;
  o.tolerance = 1e-3;
  o.max_runs = 10;
  o.lower = {0.1, 0.1};
  o.upper = {100.0, 100.0};
  const auto r = least_squares_2d(res, {20.0, 30.0}, o);
  CHECK(r.met);
  // RMS 1e-3 with residual weights ≥ 0.1 per unit of ln x: |ln(x/5)| < ~0.01.
  CHECK(r.best.x[0] == doctest::Approx(5.0).epsilon(0.01));
  CHECK(r.best.x[1] == doctest::Approx(30.0)); // never moved: nothing depends on it
}
