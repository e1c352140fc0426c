// ctest-labels: model
// SimulationCore::defer_velocity_mix (FIRE's downhill mixing, genesis.cpp): a mix deferred to the
// next step's particle pass gives bitwise the state of mixing at once, whether the step lets it
// wait (frictionless contacts without energy tracking: the genesis) or applies it first
// (frictional contacts read the velocities), across neighbour rebuilds and timestep updates, and
// for one or two threads.
#include "dem_test_util.hpp"

#include "stratum/dem/simulation_state.hpp"

#include <doctest/doctest.h>

#include <cstring>
#include <stdexcept>
#include <vector>

using namespace stratum::dem;

namespace {
struct Run {
  double friction = 0.0;
  bool defer = true;
  int threads = 2;
};

struct State {
  std::vector<double> x, y, vx, vy, w;
  std::size_t rebuilds = 0;
};

State run(const Run& r) {
  auto sim = test::relaxed_packing(3000, 5);
  auto& p = sim->particles();
  sim->linear_model().friction = r.friction;
  SimulationSettings& s = sim->settings();
  s.n_threads = r.threads;
  s.track_energy = false;
  // The genesis' settings (genesis.cpp): density-scaled masses re-set every 50 steps, so the
  // masses a mix reads change at the timestep updates.
  s.density_scaling_timestep = 2e-7;
  s.timestep_interval = 50;
  std::mt19937_64 rng(3);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 1.0 * (2.0 * test::uniform01(rng) - 1.0);
    p.vy[i] = 1.0 * (2.0 * test::uniform01(rng) - 1.0);
  }
  const std::size_t rebuilds = sim->n_rebuilds();
  for (int k = 0; k < 400; ++k) {
    sim->step(false);
    // keep and c vary from step to step, as FIRE's alpha and |v|/|a| do.
    const double keep = 0.9 + 0.0002 * k, c = 1e-8 * (1.0 + 0.01 * (k % 7));
    sim->defer_velocity_mix(keep, c);
    if (!r.defer)
      sim->apply_velocity_mix();
    CHECK(sim->velocity_mix_pending() == r.defer);
  }
  sim->apply_velocity_mix();
  State out;
  out.rebuilds = sim->n_rebuilds() - rebuilds;
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const std::size_t i = p.index_of(id);
    out.x.push_back(p.x[i]), out.y.push_back(p.y[i]), out.vx.push_back(p.vx[i]);
    out.vy.push_back(p.vy[i]), out.w.push_back(p.omega[i]);
  }
  return out;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void check_same(const State& a, const State& b) {
  CHECK(a.rebuilds > 0); // the run crossed neighbour rebuilds (the mix is then applied first)
  CHECK(same_bits(a.x, b.x));
  CHECK(same_bits(a.y, b.y));
  CHECK(same_bits(a.vx, b.vx));
  CHECK(same_bits(a.vy, b.vy));
  CHECK(same_bits(a.w, b.w));
}
} // namespace

TEST_CASE("a deferred velocity mix is bitwise a mix at once: frictionless contacts (it waits)") {
  check_same(run({0.0, true, 2}), run({0.0, false, 2}));
}

TEST_CASE("a deferred velocity mix is bitwise a mix at once: frictional contacts (applied first)") {
  check_same(run({0.5, true, 2}), run({0.5, false, 2}));
}

TEST_CASE("a deferred velocity mix gives the same state for one and two threads") {
  check_same(run({0.0, true, 1}), run({0.0, true, 2}));
}

TEST_CASE("a deferred velocity mix: save_state refuses while one is pending") {
  auto sim = test::relaxed_packing(200, 2);
  sim->step();
  sim->defer_velocity_mix(0.9, 1e-8);
  StateArchive a;
  CHECK_THROWS_AS(sim->save_state(a), std::logic_error);
  sim->apply_velocity_mix();
  CHECK_FALSE(sim->velocity_mix_pending());
  CHECK_NOTHROW(sim->save_state(a));
}
