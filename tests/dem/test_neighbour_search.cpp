// ctest-labels: unit verification
// Neighbour search (issue 2 verification test 6): the cell-grid Verlet list equals brute force on
// 10,000 random disks, and contact history survives rebuilds and re-sorting of the particles.
#include "dem_test_util.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <map>
#include <set>

using namespace stratum::dem;

TEST_CASE("neighbour search equals brute force on 10,000 random disks (issue 2 test 6)") {
  // Radii spread over a factor of 10 (cell size is set by the largest), positions uniform with
  // many overlaps, a few disks far outside (sparse grid bounding).
  LinearSimulation sim;
  const double skin = 0.05e-3;
  sim.settings().skin = skin;
  auto& p = sim.particles();
  std::mt19937_64 rng(2024);
  const std::size_t n = 10000;
  const double side = 0.06;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = 0.1e-3 + 0.9e-3 * test::uniform01(rng);
    double x = side * test::uniform01(rng), y = side * test::uniform01(rng);
    if (i % 2500 == 7)
      x += 0.5; // far away
    p.add(x, y, r, 2800.0);
  }
  sim.rebuild_neighbours();
  std::set<PairKey> found;
  const ContactPairs& pairs = sim.linear().pairs;
  bool ordered = true;
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    ordered = ordered && pairs.id1[c] < pairs.id2[c]; // piece 1 = smaller stable id
    found.insert(pairs.key(c));
  }
  CHECK(ordered);
  std::set<PairKey> brute;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
      const double reach = p.radius[a] + p.radius[b] + skin;
      if (dx * dx + dy * dy < reach * reach)
        brute.insert(make_pair_key(p.id[a], p.id[b]));
    }
  MESSAGE("Verlet pairs: cell grid " << found.size() << ", brute force " << brute.size());
  CHECK(found.size() == pairs.size()); // no duplicates
  CHECK(found == brute);               // exactly the same set
  CHECK(brute.size() > 10000);         // the test is not trivially empty
}

TEST_CASE("contact history survives rebuilds and re-sorting (issue 2 test 6)") {
  auto sim = test::relaxed_packing(800, 9);
  auto& p = sim->particles();
  // Shear the packing a little so that shear forces differ from contact to contact.
  std::mt19937_64 rng(5);
  for (std::size_t i = 0; i < p.size(); ++i)
    p.omega[i] = 20.0 * (2.0 * test::uniform01(rng) - 1);
  sim->run(50);
  auto history = [&] {
    std::map<PairKey, double> h;
    const LinearBatch& lin = sim->linear();
    for (std::size_t c = 0; c < lin.pairs.size(); ++c)
      if (lin.shear_force[c] != 0.0)
        h[lin.pairs.key(c)] = lin.shear_force[c];
    return h;
  };
  const auto before = history();
  REQUIRE(before.size() > 500);
  // Random permutation of the storage order, then a rebuild (with Morton re-sorting).
  std::vector<std::uint32_t> perm(p.size());
  for (std::size_t k = 0; k < perm.size(); ++k)
    perm[k] = std::uint32_t(k);
  std::shuffle(perm.begin(), perm.end(), rng);
  const std::uint32_t first_before = p.id[0];
  sim->permute_particles(perm);
  CHECK(p.id[0] != first_before);
  sim->settings().resort_interval = 1;
  sim->rebuild_neighbours();
  const auto after = history();
  CHECK(after == before); // same pairs, bitwise the same shear forces
  // Cached storage indices point at the right particles.
  const LinearBatch& lin = sim->linear();
  bool indices_ok = true;
  for (std::size_t c = 0; c < lin.pairs.size(); ++c)
    indices_ok = indices_ok && p.id[lin.pairs.i1[c]] == lin.pairs.id1[c] &&
                 p.id[lin.pairs.i2[c]] == lin.pairs.id2[c];
  CHECK(indices_ok);
  // And the dynamics continue from the same state: compare with an un-permuted twin.
  auto twin = test::relaxed_packing(800, 9);
  std::mt19937_64 rng2(5);
  for (std::size_t i = 0; i < twin->particles().size(); ++i)
    twin->particles().omega[i] = 20.0 * (2.0 * test::uniform01(rng2) - 1);
  twin->run(50);
  sim->run(20);
  twin->run(20);
  double worst = 0.0;
  const auto& q = twin->particles();
  for (std::uint32_t id = 0; id < p.size(); ++id)
    worst = std::max(worst, std::abs(p.x[p.index_of(id)] - q.x[q.index_of(id)]));
  MESSAGE("largest position difference after re-sorting vs not: " << worst << " m");
  // Only the order of the per-particle sums differs: differences at rounding level (1e-15 m on
  // ~1e-2 m coordinates after 20 steps; 1e-13 m leaves room for amplification).
  CHECK(worst < 1e-13);
}
