// ctest-labels: integration
// The adaptive platen speed (tools/stratum/platen_test_speed.hpp, spec dem.md §1.6): the rule
// step by step, then a small disc loaded at the constant and at the adaptive speed.
#include "brazilian_test_util.hpp"
#include "platen_test_speed.hpp"
#include "scenario_brazilian.hpp"
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

using namespace stratum::driver;
using namespace scenario_test;

namespace {

constexpr double kV = 0.05, kVmax = 0.5, kRamp = 2e-6, kDt = 2.5e-8;

PlatenSpeedRule rule(bool adaptive) {
  return {adaptive, kV, kVmax, kRamp, 0.02};
}

// Drives the control with a closure that follows its own speed (each platen moves v·dt, the
// closure grows by 2 v dt), a calm imbalance and no crack, for `steps` steps from `time`.
struct Drive {
  PlatenSpeedControl control;
  double time = 0.0, travel = 0.0;
  void run(int steps, double imbalance = 0.0, bool cracked = false) {
    for (int i = 0; i < steps; ++i) {
      const double v = control.next(time, kDt, travel, imbalance, cracked);
      time += kDt;
      travel += 2.0 * v * kDt;
    }
  }
};

} // namespace

TEST_CASE("platen speed: the start ramp is the same in both modes and constant stays at v") {
  Drive c{PlatenSpeedControl(rule(false))}, a{PlatenSpeedControl(rule(true))};
  const double t_ramp = 2.0 * kRamp / kV;
  const int ramp_steps = static_cast<int>(t_ramp / kDt);
  for (int i = 0; i < ramp_steps; ++i) {
    c.run(1);
    a.run(1);
    REQUIRE(a.control.velocity() == c.control.velocity()); // bitwise: same formula
  }
  c.run(20 * ramp_steps);
  CHECK(c.control.velocity() == kV);
  CHECK(c.control.velocity_peak() == kV);
  CHECK_FALSE(c.control.latched());
}

TEST_CASE("platen speed: adaptive rises with the closure up to v_max, gated and latched") {
  Drive a{PlatenSpeedControl(rule(true))};
  const int ramp_steps = static_cast<int>(2.0 * kRamp / kV / kDt);
  a.run(ramp_steps + 1);
  // Just after the ramp the closure is 2·ramp_travel: the target is v itself.
  CHECK(a.control.velocity() == doctest::Approx(kV).epsilon(0.01));
  // The target grows with the closure, v·u/u_ramp, and the speed never runs ahead of it.
  a.run(2000);
  CHECK(a.control.velocity() > 1.2 * kV);
  CHECK(a.control.velocity() <= kV * a.travel / (2.0 * kRamp) * (1.0 + 1e-9));
  a.run(40'000);
  CHECK(a.control.velocity() == kVmax); // the cap
  // An imbalance above the tolerance drops the speed to v at once, without latching...
  a.run(1, 0.05);
  CHECK(a.control.velocity() == kV);
  CHECK_FALSE(a.control.latched());
  // ... and once it is calm again the speed rises no faster than dv/dt = v_now·v/u_ramp.
  a.run(1);
  CHECK(a.control.velocity() == doctest::Approx(kV * (1.0 + kV / (2.0 * kRamp) * kDt)));
  a.run(20'000);
  CHECK(a.control.velocity() == kVmax);
  // The first crack latches v for the rest of the test, calm or not.
  const double u_crack = a.travel;
  a.run(1, 0.0, true);
  CHECK(a.control.velocity() == kV);
  CHECK(a.control.latched());
  CHECK(a.control.latched_at_travel() == u_crack);
  a.run(10'000);
  CHECK(a.control.velocity() == kV);
  CHECK(a.control.velocity_peak() == kVmax);
}

TEST_CASE("platen speed: a restored control continues bitwise") {
  Drive a{PlatenSpeedControl(rule(true))};
  a.run(5000);
  Drive b{PlatenSpeedControl(rule(true)), a.time, a.travel};
  b.control.restore(a.control.state());
  a.run(3000);
  b.run(3000);
  CHECK(a.control.velocity() == b.control.velocity());
  CHECK(a.travel == b.travel);
}

namespace {

// Closure at the largest moving-average force of a disc's history.csv [m].
double peak_travel(const std::filesystem::path& history) {
  std::istringstream in(read_text(history));
  std::string line;
  std::getline(in, line); // header: step,time_s,travel_m,force_top,force_bottom,force_filtered,...
  double best = -1.0, at = 0.0;
  while (std::getline(in, line)) {
    double col[6];
    std::istringstream row(line);
    std::string cell;
    for (double& c : col) {
      std::getline(row, cell, ',');
      c = std::stod(cell);
    }
    if (col[5] > best)
      best = col[5], at = col[2];
  }
  return at;
}

struct SmallDisc {
  DiscResult result;
  double peak_travel = 0.0; ///< [m]
};

// The 20 mm disc at beta = 90 deg, seed 1, with the [loading] lines `loading`.
SmallDisc run_small_disc(const std::string& name, const std::string& loading) {
  const auto dir = scratch_dir(name);
  const std::string text = small_disc_case("[test]\nangles = [\"90 deg\"]\nseeds = [1]\n"
                                           "[output]\nvtk = false\n[loading]\n" +
                                           loading);
  const DiscResult d = run_one_disc(text, dir);
  const double up = peak_travel(dir / "out" / "beta_90" / "seed_1" / "history.csv");
  std::printf("%s: sigma_t = %.3f MPa, %lld steps, v_peak = %.3f m/s, v latched at %.1f um, "
              "peak at %.1f um\n",
              name.c_str(), d.sigma_t * 1e-6, static_cast<long long>(d.steps),
              d.platen_velocity_peak, d.quasi_static_from_travel * 1e6, up * 1e6);
  return {d, up};
}

} // namespace

TEST_CASE("platen speed: a small disc, adaptive against constant") {
  const DiscResult c = run_small_disc("speed_constant", "platen_velocity = \"0.05 m/s\"\n").result;
  const SmallDisc ad = run_small_disc(
      "speed_adaptive", "platen_velocity = \"0.05 m/s\"\nplaten_speed_control = \"adaptive\"\n");
  const DiscResult& a = ad.result;
  CHECK(c.platen_velocity_peak == 0.05);
  CHECK(c.quasi_static_from_travel < 0.0);
  // Faster than v somewhere on the elastic branch ...
  CHECK(a.platen_velocity_peak > 1.05 * 0.05);
  // ... and back at v, for good, before the peak.
  REQUIRE(a.quasi_static_from_travel > 0.0);
  CHECK(a.quasi_static_from_travel < ad.peak_travel);
  CHECK(a.steps < c.steps);
  // Spec §1.6 check 4 accepts a speed change that moves sigma_t by < 2-3 %; the adaptive run
  // differs from the constant one only before the first crack.
  CHECK(a.sigma_t == doctest::Approx(c.sigma_t).epsilon(0.03));
}
