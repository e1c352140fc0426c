#pragma once
// Searches of `stratum calibrate` (issue 8; spec dem.md §8 "calibration order"; paper [P] §5,
// Fig. 12): a bracketed one-dimensional root search for one macro target per micro-parameter
// (E0 ← FJ modulus, E90 ← SJ stiffness, σ_t(90°) ← FJ strength) and a small two-dimensional
// least-squares search (NFS curve ← SJ tensile strength and cohesion).
//
// Both work on the logarithm of the parameter (every micro-parameter is a positive scale, and the
// macro response is close to a power law in it: E0 ∝ Ē_c, σ_t ∝ σ̄_c, E90 a saturating power of
// k̄_n), and both count every evaluation against a run budget, because one evaluation is a set of
// DEM specimen tests (minutes). They are pure functions of the callback: no DEM in here, so the
// unit tests (tests/driver/test_calibration_search.cpp) drive them with analytic functions.
//
// solve_monotone, for f(x) = target with f monotone in x (direction given by the sign of the
// exponent guess p = d ln f / d ln x):
//   1. evaluate f(x0) (or take a known value);
//   2. until the target is bracketed, extrapolate on u = ln x: a secant on ln f through the last
//      two points when its slope has the expected sign, else the power-law guess p; the step is
//      capped at ln(max_step_factor), and the cap doubles with every step that still does not
//      bracket (bracket expansion); steps are clamped to [lower, upper];
//   3. once bracketed, Illinois regula falsi on (u, ln f − ln target) inside the tightest bracket
//      (guaranteed to shrink the bracket, superlinear on smooth functions);
//   4. stop when |f/target − 1| ≤ tolerance ("met"), when the budget is spent ("budget"), or when
//      the parameter sits on a bound and f is still on the wrong side ("unreachable").
// The result is always the best point seen (smallest |f/target − 1|), with every point evaluated.
//
// least_squares_2d, for min_x ‖r(x)‖ with r the residuals (NFS_sim − NFS_target per angle):
// Gauss–Newton/Levenberg–Marquardt on u = ln x with a one-sided (downward) difference Jacobian (two
// runs), afterwards Broyden rank-one updates (no further finite differences), a trust region on the
// step in u (halved on a rejected step, doubled on a good one) and clamping to the bounds. It
// stops at RMS(r) ≤ tolerance, at the budget, or when the trust region has shrunk below 1 % in x.
#include <array>
#include <functional>
#include <string>
#include <vector>

namespace stratum::driver {

/// Settings of one 1D search. All values are in SI; `lower`, `upper`, x > 0.
struct MonotoneSearchOptions {
  double target = 0.0;             ///< the macro value to reach (> 0)
  double tolerance = 0.02;         ///< relative tolerance |f/target − 1| (issue 8 default: 2 %)
  int max_runs = 8;                ///< evaluations allowed, the known first point excluded (≥ 1)
  double lower = 0.0, upper = 0.0; ///< bounds of the parameter (0 < lower < upper)
  /// Guess of d ln f / d ln x (≠ 0); its sign is the monotone direction (> 0: f grows with x).
  double exponent = 1.0;
  double max_step_factor = 4.0; ///< first cap on one step, as a factor in x (> 1)
};

/// One evaluated point.
struct SearchPoint {
  double x = 0.0, f = 0.0;
};

struct MonotoneSearchResult {
  double x = 0.0, f = 0.0;          ///< the best point seen
  double rel_error = 0.0;           ///< f/target − 1 at the best point
  bool met = false;                 ///< |rel_error| ≤ tolerance
  std::string status;               ///< "met", "budget", "unreachable"
  bool bracketed = false;           ///< the target lies between two evaluated points
  int n_runs = 0;                   ///< evaluations made by this search
  std::vector<SearchPoint> history; ///< every point, in evaluation order (the known one first)
};

/// Solves f(x) = target (see the top of this file). `known` is f(x0) if already evaluated (it
/// costs no run). Throws std::invalid_argument for bad options (target ≤ 0, max_runs < 1,
/// bounds, exponent 0, x0 outside the bounds) and std::runtime_error when f returns a value ≤ 0 or
/// not finite (no logarithm; a failed specimen test).
MonotoneSearchResult solve_monotone(const std::function<double(double)>& f, double x0,
                                    const MonotoneSearchOptions& options,
                                    const SearchPoint* known = nullptr);

/// Settings of the 2D least-squares search.
struct LeastSquaresOptions {
  double tolerance = 0.05; ///< RMS of the residuals to reach (issue 8 default: 0.05 NFS)
  int max_runs = 10;       ///< evaluations allowed, the known first point excluded (≥ 3)
  std::array<double, 2> lower{}, upper{}; ///< bounds of each parameter (> 0)
  double difference_factor = 1.3; ///< difference step: x / factor (x · factor at the lower bound)
  double initial_step_factor = 3.0; ///< first trust region, as a factor in x (> 1)
  double max_step_factor = 10.0;    ///< largest trust region, as a factor in x
};

struct LeastSquaresPoint {
  std::array<double, 2> x{};
  std::vector<double> residuals;
  double rms = 0.0;
};

struct LeastSquaresResult {
  LeastSquaresPoint best;
  bool met = false;
  std::string status; ///< "met", "budget", "stalled" (trust region below 1 %)
  int n_runs = 0;
  std::vector<LeastSquaresPoint> history; ///< every point, in evaluation order
};

/// A batch evaluator: the residual vectors of several parameter pairs (evaluated together, so the
/// specimens of both finite differences share the threads). Each vector has the same length ≥ 1.
using ResidualBatch =
    std::function<std::vector<std::vector<double>>(const std::vector<std::array<double, 2>>&)>;

/// Minimises the RMS of the residuals (see the top of this file). Throws std::invalid_argument
/// for bad options or an x0 outside the bounds, std::runtime_error for non-finite residuals.
LeastSquaresResult least_squares_2d(const ResidualBatch& residuals, std::array<double, 2> x0,
                                    const LeastSquaresOptions& options,
                                    const LeastSquaresPoint* known = nullptr);

/// Root mean square of a vector (0 for an empty one).
double rms(const std::vector<double>& v);

/// "target NAME = T UNIT cannot be met (REASON): the closest achieved is A UNIT (±e %) at
/// PARAMETER = X PUNIT": the message of an unmet target. `scale` divides SI values for display.
std::string unmet_target_message(const std::string& name, double target, double achieved,
                                 double unit_scale, const std::string& unit,
                                 const std::string& reason, const std::string& parameter, double x,
                                 double x_scale, const std::string& x_unit);

} // namespace stratum::driver
