// ctest-labels: verification
// Determinism (issue 2 verification test 7): 1 thread vs 2 threads bitwise identical after 1,000
// steps of a dense packing.
#include "dem_test_util.hpp"

#include <doctest/doctest.h>

#include <cstring>

using namespace stratum::dem;

namespace {
struct State {
  std::vector<double> x, y, vx, vy, w, fs;
  EnergyBudget e;
};

State run(int threads) {
  auto sim = test::relaxed_packing(3000, 21);
  auto& p = sim->particles();
  sim->settings().n_threads = threads;
  // Stir it so that contacts open, close and slip, and the Verlet list rebuilds.
  std::mt19937_64 rng(8);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 1.0 * (2.0 * test::uniform01(rng) - 1.0);
    p.vy[i] = 1.0 * (2.0 * test::uniform01(rng) - 1.0);
  }
  sim->walls()[2].vy = -0.5; // the top wall moves down
  const std::size_t rebuilds = sim->n_rebuilds();
  sim->run(1000);
  CHECK(sim->n_rebuilds() > rebuilds); // the run exercised rebuilds
  State s;
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const std::size_t i = p.index_of(id);
    s.x.push_back(p.x[i]), s.y.push_back(p.y[i]), s.vx.push_back(p.vx[i]), s.vy.push_back(p.vy[i]),
        s.w.push_back(p.omega[i]);
  }
  s.fs = sim->linear().shear_force;
  s.e = sim->energy();
  return s;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
} // namespace

TEST_CASE("1 thread vs 2 threads: bitwise identical after 1,000 steps (issue 2 test 7)") {
  const State one = run(1);
  const State two = run(2);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < one.x.size(); ++i)
    differ += (one.x[i] != two.x[i] || one.y[i] != two.y[i] || one.w[i] != two.w[i]);
  MESSAGE("particles whose state differs between 1 and 2 threads: " << differ << " of "
                                                                    << one.x.size());
  CHECK(same_bits(one.x, two.x));
  CHECK(same_bits(one.y, two.y));
  CHECK(same_bits(one.vx, two.vx));
  CHECK(same_bits(one.vy, two.vy));
  CHECK(same_bits(one.w, two.w));
  CHECK(same_bits(one.fs, two.fs));
  CHECK(std::memcmp(&one.e, &two.e, sizeof(EnergyBudget)) == 0);
}
