#pragma once
// Analysis of laboratory-style load curves: the Brazilian platen force and the uniaxial
// stress-strain curve (spec dem.md §7.2, §7.3, §8).
#include <cstddef>
#include <vector>

namespace stratum::driver {

/// Tracks the peak of a noisy force signal on its moving average (spec dem.md §7.3: a moving
/// average over ~50-200 samples removes the high-frequency noise of explicit DEM) and says when
/// the test may stop: the filtered force has fallen to f_stop times its peak after the peak.
class PeakTracker {
public:
  /// window: number of samples averaged (>= 1); f_stop in (0, 1).
  PeakTracker(std::size_t window, double f_stop);
  /// Adds one raw sample taken at loading coordinate `x` (time or platen travel).
  void add(double x, double force);
  double filtered() const { return filtered_; }
  double peak() const { return peak_; }
  /// Loading coordinate of the peak of the filtered signal.
  double peak_at() const { return peak_at_; }
  /// True once the filtered force has dropped to f_stop * peak after the peak was passed.
  bool stop_reached() const;

  /// Everything add() changes, for checkpoints (a restored tracker continues bitwise).
  struct State {
    std::vector<double> ring;
    std::size_t next = 0, count = 0;
    double sum = 0.0, filtered = 0.0, peak = 0.0, peak_at = 0.0;
  };
  State state() const { return {ring_, next_, count_, sum_, filtered_, peak_, peak_at_}; }
  /// Throws std::invalid_argument when the state does not fit this tracker's window.
  void restore(const State& s);

private:
  std::size_t window_;
  double f_stop_;
  std::vector<double> ring_;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  double sum_ = 0.0;
  double filtered_ = 0.0;
  double peak_ = 0.0;
  double peak_at_ = 0.0;
};

/// Brazilian failure strength sigma_t = 2F / (pi D t) ([P] Eq. 1), F per unit thickness t.
double brazilian_strength(double peak_force, double diameter, double thickness = 1.0);

/// Normalised failure strength NFS = sigma_beta / max sigma_beta ([P] Eq. 2).
std::vector<double> normalised_strength(const std::vector<double>& strengths);

/// Moduli of a uniaxial stress-strain curve up to its peak (spec dem.md §8).
struct UniaxialModuli {
  double peak_stress = 0.0; ///< [Pa]
  double e50 = 0.0;         ///< secant modulus at 50 % of the peak stress [Pa]
  double e_tangent = 0.0;   ///< least-squares slope between 25 % and 75 % of the peak stress [Pa]
};

/// strain and stress are samples of the loading branch (compression positive), in time order.
/// Throws std::invalid_argument when the curve has too few points before its peak.
UniaxialModuli uniaxial_moduli(const std::vector<double>& strain,
                               const std::vector<double>& stress);

} // namespace stratum::driver
