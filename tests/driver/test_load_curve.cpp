// ctest-labels: unit
// Load-curve analysis (peak on the filtered force, stop criterion, Brazilian strength, E50 and
// tangent modulus) and the fracture-pattern proxy, on synthetic curves with known answers.
#include "fracture_pattern.hpp"
#include "load_curve.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

using namespace stratum::driver;

TEST_CASE("PeakTracker finds the peak of a noisy curve and stops after it drops to f_stop") {
  PeakTracker t(50, 0.7);
  bool stopped = false;
  double x_stop = 0.0;
  for (int i = 0; i < 4000 && !stopped; ++i) {
    const double x = i * 1e-3;
    // Triangle: rises to 100 at x = 2, then falls; +-5 alternating noise cancels in the window.
    const double f = (x < 2.0 ? 50.0 * x : 100.0 - 50.0 * (x - 2.0)) + ((i % 2 == 0) ? 5.0 : -5.0);
    t.add(x, f);
    if (t.stop_reached()) {
      stopped = true;
      x_stop = x;
    }
  }
  REQUIRE(stopped);
  // The 50-sample moving average lags by 25 samples = 0.025 and flattens the apex by 0.6 %.
  CHECK(t.peak() == doctest::Approx(100.0).epsilon(0.01));
  CHECK(t.peak_at() == doctest::Approx(2.025).epsilon(0.002));
  // Filtered force 70 is reached 0.6 after the peak plus the 0.025 lag.
  CHECK(x_stop == doctest::Approx(2.625).epsilon(0.01));
  CHECK_THROWS(PeakTracker(10, 1.2));
}

TEST_CASE("Brazilian strength and NFS") {
  CHECK(brazilian_strength(1e5, 0.05) == doctest::Approx(2e5 / (std::numbers::pi * 0.05)));
  const auto nfs = normalised_strength({2.0, 4.0, 3.0});
  CHECK(nfs[0] == 0.5);
  CHECK(nfs[1] == 1.0);
  CHECK(nfs[2] == 0.75);
}

TEST_CASE("uniaxial moduli of a curve that is linear to 60 % of the peak, then softens") {
  std::vector<double> e, s;
  const double E = 30e9;
  const double peak = 100e6;
  for (int i = 0; i <= 1000; ++i) {
    const double eps = i * 5e-6;
    double sig = E * eps;
    if (sig > 0.6 * peak) {
      // Parabolic hardening to the peak: slope continuous at 0.6 peak.
      const double e1 = 0.6 * peak / E;
      const double a = E * E / (4.0 * 0.4 * peak);
      sig = std::min(peak, 0.6 * peak + E * (eps - e1) - a * (eps - e1) * (eps - e1));
    }
    e.push_back(eps);
    s.push_back(sig);
  }
  const auto m = uniaxial_moduli(e, s);
  // The samples (strain step 5e-6) miss the apex of the parabola by less than 1e-4 relative.
  CHECK(m.peak_stress == doctest::Approx(peak).epsilon(1e-4));
  // 50 % of the peak lies in the linear part: the secant equals E (sampling: exact interpolation).
  CHECK(m.e50 == doctest::Approx(E).epsilon(1e-9));
  // 25-75 % includes part of the softening branch: the slope lies below E but within 10 %.
  CHECK(m.e_tangent < E);
  CHECK(m.e_tangent > 0.9 * E);
  CHECK_THROWS(uniaxial_moduli({0.0, 1.0}, {0.0, 1.0}));
}

TEST_CASE("fracture pattern: a crack along a joint is LA, across the joints NLA, half-half MF") {
  std::vector<CrackPoint> along, across, mixed;
  for (int i = 0; i < 100; ++i) {
    const double y = i * 0.5e-3;
    along.push_back({0.0, y, true});
    across.push_back({0.0, y, i % 10 == 0}); // 10 % SJ: crossing joints every 10th crack
    mixed.push_back({0.0, y, i % 2 == 0});
  }
  // An isolated SJ crack far away must not count in the main crack.
  across.push_back({0.02, 0.0, true});
  CHECK(classify_fracture_pattern(along, 1e-3).pattern == "LA");
  const auto p = classify_fracture_pattern(across, 1e-3);
  CHECK(p.pattern == "NLA");
  CHECK(p.n_clusters == 2);
  CHECK(p.main_size == 100);
  CHECK(classify_fracture_pattern(mixed, 1e-3).pattern == "MF");
  CHECK(classify_fracture_pattern({}, 1e-3).pattern == "none");
}
