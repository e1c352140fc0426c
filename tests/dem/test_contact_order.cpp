// ctest-labels: unit
// The storage order of the persistent contact batches (Simulation::sort_persistent_contacts_,
// docs/benchmarks.md session 12): after a particle re-sort the flat and smooth joints are in the
// storage order of their particles, the registry points at their new slots, and the step is still
// the same for any thread count. Also the keep_only helpers with a permutation.
#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/contact_store.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

using namespace stratum::dem;

namespace {

// A 20 x 20 square lattice of touching disks (spacing 2R, so every neighbour pair touches), added
// in a shuffled order: stable ids, and so the installation order, are unrelated to position, as
// for a genesis whose ids follow the radii.
std::unique_ptr<RockSimulation> shuffled_lattice(int n_threads, std::uint64_t seed) {
  constexpr int n = 20;
  constexpr double r = 1e-3;
  std::vector<int> order(n * n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  SimulationSettings s;
  s.n_threads = n_threads;
  auto sim = std::make_unique<RockSimulation>(s);
  for (int k : order) {
    const int col = k % n, row = k / n; // lattice site of the k-th disk
    sim->particles().add(2.0 * r * col, 2.0 * r * row, r, 2600.0);
  }
  return sim;
}

// Flat joints on every touching pair (no slits) and one oblique joint plane of smooth joints.
void install_joints(RockSimulation& sim) {
  FlatJointInstallation inst;
  inst.slit_fraction = 0.0;
  InstallationCounts counts = install_flat_joints(sim, inst);
  JointSet js;
  js.angle = 0.3; // oblique, so the plane crosses pairs of both lattice directions
  js.spacing = 7e-3;
  install_smooth_joints(sim, {js}, inst.gap_ratio, counts, true);
}

std::unique_ptr<RockSimulation> jointed_lattice(int n_threads) {
  auto sim = shuffled_lattice(n_threads, 7);
  install_joints(*sim);
  return sim;
}

template <class B> bool in_storage_order(const B& b) {
  auto key = [&](std::size_t c) {
    const std::uint32_t a = b.pairs.i1[c], d = b.pairs.i2[c];
    return (std::uint64_t(std::min(a, d)) << 32) | std::max(a, d);
  };
  for (std::size_t c = 1; c < b.pairs.size(); ++c)
    if (!(key(c - 1) < key(c)))
      return false;
  return true;
}

template <class B> void check_registry(const RockSimulation& sim, const B& b, std::uint32_t bi) {
  for (std::size_t c = 0; c < b.pairs.size(); ++c) {
    const PairSlot* slot = sim.registry().find(b.pairs.key(c));
    REQUIRE(slot != nullptr);
    CHECK(slot->batch == bi);
    CHECK(slot->slot == c);
  }
}

} // namespace

TEST_CASE("keep_only reorders by a permutation and compacts in place") {
  std::vector<int> v{10, 11, 12, 13, 14};
  const std::vector<std::uint32_t> perm{3, 0, 4, 1, 2};
  keep_only(v, std::span<const std::uint32_t>(perm));
  CHECK(v == std::vector<int>{13, 10, 14, 11, 12});
  // Two values per contact (flat-joint elements).
  std::vector<int> e{0, 1, 10, 11, 20, 21};
  const std::vector<std::uint32_t> back{2, 1, 0};
  keep_only(e, std::span<const std::uint32_t>(back), 2);
  CHECK(e == std::vector<int>{20, 21, 10, 11, 0, 1});
  // The erasure compaction: slot 1 is filled by the last contact.
  std::vector<int> w{10, 11, 12, 13};
  const std::vector<std::uint32_t> keep{0, 3, 2};
  CHECK(keeps_in_place(std::span<const std::uint32_t>(keep)));
  CHECK_FALSE(keeps_in_place(std::span<const std::uint32_t>(perm)));
  keep_only(w, std::span<const std::uint32_t>(keep));
  CHECK(w == std::vector<int>{10, 13, 12});
}

TEST_CASE("flat and smooth joints follow the particles' storage order after the first step") {
  auto sim = jointed_lattice(1);
  const auto& fj = sim->batch<FlatJointBatch>();
  const auto& sj = sim->batch<SmoothJointBatch>();
  REQUIRE(fj.pairs.size() > 600);
  REQUIRE(sj.pairs.size() > 20);
  // The contacts that stay (the FJs the SJs replaced are flagged and go at the first step), in
  // installation order.
  std::vector<PairKey> fj_keys, sj_keys;
  for (std::size_t c = 0; c < fj.pairs.size(); ++c)
    if (!fj.pairs.erase_flag[c])
      fj_keys.push_back(fj.pairs.key(c));
  for (std::size_t c = 0; c < sj.pairs.size(); ++c)
    sj_keys.push_back(sj.pairs.key(c));
  sim->step(); // first rebuild: Morton re-sort of the particles, then the contacts
  // The installation order is scattered in the new storage order (what the sort removes): its
  // keys, mapped to storage indices, are not increasing.
  const ParticleStore& p = sim->particles();
  std::size_t descents = 0;
  std::uint64_t last = 0;
  for (PairKey k : fj_keys) {
    const auto a = p.index_of(pair_key_lo(k));
    const auto d = p.index_of(pair_key_hi(k));
    const std::uint64_t key = (std::uint64_t(std::min(a, d)) << 32) | std::max(a, d);
    descents += key < last ? 1 : 0;
    last = key;
  }
  CHECK(descents > fj_keys.size() / 4);
  CHECK(in_storage_order(fj));
  CHECK(in_storage_order(sj));
  check_registry(*sim, fj, sim->batch_index<FlatJointBatch>());
  check_registry(*sim, sj, sim->batch_index<SmoothJointBatch>());
  // The same contacts, reordered (none lost or duplicated).
  std::vector<PairKey> fj_after, sj_after;
  for (std::size_t c = 0; c < fj.pairs.size(); ++c)
    fj_after.push_back(fj.pairs.key(c));
  for (std::size_t c = 0; c < sj.pairs.size(); ++c)
    sj_after.push_back(sj.pairs.key(c));
  std::sort(fj_keys.begin(), fj_keys.end());
  std::sort(fj_after.begin(), fj_after.end());
  std::sort(sj_keys.begin(), sj_keys.end());
  std::sort(sj_after.begin(), sj_after.end());
  CHECK(fj_after == fj_keys);
  CHECK(sj_after == sj_keys);
}

TEST_CASE("joints installed mid-run are sorted at the next step (install_contact asks for it)") {
  // As the tunnel does: the unbonded packing has run (its first rebuild re-sorted the particles),
  // then the bonds go in, and the particles do not move far enough for another rebuild.
  auto owned = shuffled_lattice(1, 11);
  RockSimulation& sim = *owned;
  sim.step();
  REQUIRE(sim.n_rebuilds() == 1);
  install_joints(sim);
  CHECK_FALSE(in_storage_order(sim.batch<FlatJointBatch>())); // stable-id order
  sim.step();
  CHECK(sim.n_rebuilds() == 1); // no re-sort: the request alone sorted them
  CHECK(in_storage_order(sim.batch<FlatJointBatch>()));
  CHECK(in_storage_order(sim.batch<SmoothJointBatch>()));
  check_registry(sim, sim.batch<FlatJointBatch>(), RockSimulation::batch_index<FlatJointBatch>());
  check_registry(sim, sim.batch<SmoothJointBatch>(),
                 RockSimulation::batch_index<SmoothJointBatch>());
}

TEST_CASE("the reordered batches give the same steps on one and two threads") {
  auto one = jointed_lattice(1);
  auto two = jointed_lattice(2);
  // A shear-like push so that the contacts carry force and history.
  for (auto* s : {one.get(), two.get()}) {
    ParticleStore& p = s->particles();
    for (std::size_t i = 0; i < p.size(); ++i)
      p.vx[i] = 1e-3 * p.y[i] / 0.04;
    s->run(300);
  }
  const ParticleStore& a = one->particles();
  const ParticleStore& b = two->particles();
  REQUIRE(a.size() == b.size());
  bool same = true;
  for (std::size_t i = 0; i < a.size(); ++i)
    same = same && a.id[i] == b.id[i] && a.x[i] == b.x[i] && a.y[i] == b.y[i] &&
           a.theta[i] == b.theta[i] && a.fx[i] == b.fx[i] && a.moment[i] == b.moment[i];
  CHECK(same);
  CHECK(in_storage_order(one->batch<FlatJointBatch>()));
}
