// ctest-labels: unit robustness
// Bad input (issue 2 "Bad input"): non-positive radius, mass or stiffness, NaN coordinates,
// zero-length walls, a timestep safety factor outside (0, √2] give an error naming the quantity and
// value; a run that produces NaN or explodes stops with an error naming the step and the particle.
#include "stratum/dem/parameter_check.hpp"
#include "stratum/dem/simulation.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

using namespace stratum::dem;

namespace {
// The message of the exception thrown by f, or "" if none.
template <class F> std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}
} // namespace

TEST_CASE("bad particle input names the quantity and the value") {
  ParticleStore p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::string m = error_of([&] { p.add(0.0, 0.0, -1e-3, 2800.0); });
  CHECK(has(m, "radius"));
  CHECK(has(m, "-0.001"));
  CHECK(has(m, "must be > 0"));
  CHECK(has(error_of([&] { p.add(0.0, 0.0, 0.0, 2800.0); }), "radius [m] = 0"));
  CHECK(has(error_of([&] { p.add(nan, 0.0, 1e-3, 2800.0); }), ".x [m] = nan"));
  CHECK(has(error_of([&] { p.add(0.0, INFINITY, 1e-3, 2800.0); }), ".y [m] = inf"));
  // non-positive mass comes from a non-positive density (m = rho pi R^2)
  CHECK(has(error_of([&] { p.add(0.0, 0.0, 1e-3, 0.0); }), "density [kg/m^3] = 0"));
  CHECK(p.empty()); // nothing half-added
  p.add(0.0, 0.0, 1e-3, 2800.0);
  CHECK(has(error_of([&] { p.set_radius(0, -2.0); }), "radius [m] = -2"));
  CHECK(has(error_of([&] { p.set_density(0, -1.0); }), "density [kg/m^3] = -1"));
}

TEST_CASE("NaN coordinates set after creation are caught before the first step") {
  LinearSimulation sim;
  sim.particles().add(0.0, 0.0, 1e-3, 2800.0);
  sim.particles().add(3e-3, 0.0, 1e-3, 2800.0);
  sim.particles().x[1] = std::numeric_limits<double>::quiet_NaN();
  const std::string m = error_of([&] { sim.step(); });
  CHECK(has(m, "particle 1.x [m] = nan"));
}

TEST_CASE("bad contact stiffness and friction") {
  LinearModel bad;
  bad.effective_modulus = -30e9;
  CHECK(has(error_of([&] { bad.validate(); }), "linear.effective_modulus [Pa] = -3"));
  bad.effective_modulus = 30e9;
  bad.stiffness_ratio = 0.0;
  CHECK(has(error_of([&] { bad.validate(); }), "linear.stiffness_ratio [-] = 0"));
  bad.stiffness_ratio = 2.5;
  bad.friction = -0.1;
  CHECK(has(error_of([&] { bad.validate(); }), "linear.friction [-] = -0.1"));
  // the simulation checks its linear model before running
  LinearSimulation sim;
  sim.particles().add(0.0, 0.0, 1e-3, 2800.0);
  sim.linear_model().effective_modulus = 0.0;
  CHECK(has(error_of([&] { sim.step(); }), "linear.effective_modulus [Pa] = 0"));
}

TEST_CASE("zero-length and non-finite walls") {
  WallSet w;
  LinearModel m;
  CHECK(has(error_of([&] { w.add_segment("platen", 1.0, 2.0, 1.0, 2.0, m); }),
            "wall 'platen'.length [m] = 0: a wall segment must have non-zero length"));
  CHECK(has(error_of([&] { w.add_segment("p", 0.0, std::nan(""), 1.0, 0.0, m); }), "ay [m] = nan"));
  CHECK(has(error_of([&] { w.add_vessel("v", 0.0, 0.0, -1.0, m); }), "radius [m] = -1"));
  m.effective_modulus = -1.0;
  CHECK(has(error_of([&] { w.add_segment("q", 0.0, 0.0, 1.0, 0.0, m); }),
            "wall 'q'.contact.effective_modulus [Pa] = -1"));
  CHECK(w.size() == 0);
}

TEST_CASE("safety factor and other settings out of range") {
  for (double s : {0.0, -0.5, 1.5, std::nan("")}) {
    SimulationSettings bad;
    bad.safety_factor = s;
    const std::string m = error_of([&] { bad.validate(); });
    CHECK(has(m, "simulation.safety_factor [-] = "));
    CAPTURE(m);
  }
  SimulationSettings ok;
  ok.safety_factor = std::numbers::sqrt2; // (0, √2] includes √2 (§1.4: the pair's critical S)
  CHECK(error_of([&] { ok.validate(); }).empty());
  SimulationSettings bad;
  bad.local_damping = 1.0;
  CHECK(has(error_of([&] { bad.validate(); }), "simulation.local_damping [-] = 1"));
  bad = SimulationSettings{};
  bad.timestep = -1e-7;
  CHECK(has(error_of([&] { bad.validate(); }), "simulation.timestep [s] = -1e-07"));
  // constructing a simulation or stepping with bad settings fails the same way
  CHECK(has(error_of([&] {
              SimulationSettings s;
              s.safety_factor = 2.0;
              LinearSimulation sim(s);
            }),
            "safety_factor [-] = 2"));
  LinearSimulation sim;
  sim.particles().add(0.0, 0.0, 1e-3, 2800.0);
  sim.step();
  sim.settings().safety_factor = 0.0;
  CHECK(has(error_of([&] { sim.step(); }), "safety_factor [-] = 0"));
}

TEST_CASE("an exploding run stops with the step and the particle") {
  // Two disks pressed together (applied forces) with a timestep 3x above critical: the pair blows
  // up within a few dozen steps; the error must name the step and a particle, not continue with
  // garbage.
  LinearSimulation sim;
  auto& p = sim.particles();
  p.add(0.0, 0.0, 0.25e-3, 2800.0);
  p.add(0.5e-3 - 1e-8, 0.0, 0.25e-3, 2800.0);
  p.fx_applied[0] = 30e9 * 2e-8;
  p.fx_applied[1] = -30e9 * 2e-8;
  sim.settings().timestep = 3.0 * 1.9e-7; // critical sqrt(2) sqrt(m/k) = 1.9e-7 s
  sim.settings().local_damping = 0.0;
  std::string m;
  try {
    sim.run(1000);
  } catch (const SimulationError& e) {
    m = e.what();
  }
  MESSAGE(m);
  CHECK(has(m, "step "));
  CHECK(has(m, "particle "));
  CHECK(has(m, "unstable"));
  CHECK(sim.step_count() < 1000);
}

TEST_CASE("a NaN force stops the run naming the particle") {
  LinearSimulation sim;
  auto& p = sim.particles();
  p.add(0.0, 0.0, 0.25e-3, 2800.0);
  p.add(1e-2, 0.0, 0.25e-3, 2800.0);
  sim.step();
  p.fx_applied[p.index_of(1)] = std::numeric_limits<double>::quiet_NaN();
  std::string m;
  try {
    sim.step();
  } catch (const SimulationError& e) {
    m = e.what();
  }
  CHECK(has(m, "particle 1 "));
  CHECK(has(m, "step 1"));
  CHECK(has(m, "non-finite"));
}
