// ctest-labels: unit
// The batch API (contact_store.hpp, simulation.hpp): a second model batch receives installed
// contacts and new pairs routed by the policy, keeps them across rebuilds and re-sorting, erases
// them on request, contributes its stiffness to the timestep, and the registry stays consistent.
#include "dem_test_util.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <map>

using namespace stratum::dem;

namespace {
// A test-only model: a linear normal spring that also pulls (a "glue"), erased once the gap
// exceeds `break_gap`. Per-contact state: the number of updates seen (history to preserve).
struct GlueBatch {
  static constexpr std::string_view keyword = "glue";
  ContactPairs pairs;
  std::vector<double> n_updates;
  double k = 1e10, break_gap = 1e-5;

  void update(const ParticleStore& p, double, const UpdateContext&, ForceSpan out, BatchEnergy& e) {
    for (std::size_t c = 0; c < pairs.size(); ++c) {
      const std::uint32_t a = pairs.i1[c], b = pairs.i2[c];
      const PairKinematics kin{p.x[a], p.y[a], p.vx[a], p.vy[a], p.omega[a], p.radius[a],
                               p.x[b], p.y[b], p.vx[b], p.vy[b], p.omega[b], p.radius[b]};
      const ContactFrame f = make_frame(kin);
      ContactForce force;
      force.fx = -k * f.gap * f.nx;
      force.fy = -k * f.gap * f.ny;
      lever_arm_moments(kin, f, force);
      out.store(c, force);
      e.strain += 0.5 * k * f.gap * f.gap;
      n_updates[c] += 1.0;
      if (f.gap > break_gap) {
        pairs.erase_flag[c] = 1;
        pairs.any_erase = true;
      }
    }
  }
  void stiffness(const ParticleStore&, StiffnessSpan s) const {
    for (std::size_t c = 0; c < s.n; ++c)
      s.kn[c] = k, s.ks[c] = 0.0, s.kb[c] = 0.0;
  }
  void add_contact(const NewPair& np, const ParticleStore&) {
    pairs.push_back(np.id1, np.id2, np.i1, np.i2);
    n_updates.push_back(0.0);
  }
  void keep_only(std::span<const std::uint32_t> keep) {
    stratum::dem::keep_only(pairs, keep);
    stratum::dem::keep_only(n_updates, keep);
  }
};
static_assert(ContactBatch<GlueBatch>);
static_assert(ContactBatch<LinearBatch>);
using GlueSimulation = Simulation<GlueBatch>;
} // namespace

TEST_CASE("installed contacts move out of the linear batch and keep their history") {
  GlueSimulation sim;
  auto& p = sim.particles();
  for (int i = 0; i < 4; ++i)
    p.add(i * 0.499e-3, 0.0, 0.25e-3, 2800.0); // a touching chain
  sim.rebuild_neighbours();
  CHECK(sim.linear().pairs.size() == 3);
  const std::uint32_t slot = sim.install_contact<GlueBatch>(2, 1); // order does not matter
  CHECK(sim.registry().find(make_pair_key(1, 2))->batch ==
        GlueSimulation::batch_index<GlueBatch>());
  sim.step();
  CHECK(sim.batch<GlueBatch>().pairs.size() == 1);
  CHECK(sim.batch<GlueBatch>().pairs.id1[slot] == 1);
  CHECK(sim.batch<GlueBatch>().pairs.id2[slot] == 2);
  CHECK(sim.linear().pairs.size() == 2); // the glued pair left the linear batch
  // Rebuild and re-sort (reverse order): the glued pair stays glued with its history.
  sim.permute_particles({3, 2, 1, 0});
  sim.rebuild_neighbours();
  sim.step();
  CHECK(sim.linear().pairs.size() == 2);
  CHECK(sim.batch<GlueBatch>().n_updates[0] == 2.0);
  const ContactPairs& g = sim.batch<GlueBatch>().pairs;
  CHECK(p.id[g.i1[0]] == 1);
  CHECK(p.id[g.i2[0]] == 2);
  CHECK(sim.registry().size() == 3);
}

TEST_CASE("the new-pair policy routes pairs once; erasure compacts and updates the registry") {
  GlueSimulation sim;
  auto& p = sim.particles();
  // Two rows of touching disks; pairs that cross y = 0.25 mm (between the rows) get glued.
  for (int i = 0; i < 10; ++i) {
    p.add(i * 0.5e-3, 0.0, 0.25e-3, 2800.0);
    p.add(i * 0.5e-3, 0.4999e-3, 0.25e-3, 2800.0);
  }
  int calls = 0;
  sim.set_new_pair_policy([&](const NewPair& np, const ParticleStore& ps) -> std::uint32_t {
    ++calls;
    const bool crosses = (ps.y[np.i1] - 0.25e-3) * (ps.y[np.i2] - 0.25e-3) < 0.0;
    return crosses ? GlueSimulation::batch_index<GlueBatch>() : 0;
  });
  sim.settings().local_damping = 0.0;
  sim.step();
  const std::size_t n_glued = sim.batch<GlueBatch>().pairs.size();
  CHECK(n_glued >= 10);
  const int calls_after_first = calls;
  sim.run(5);
  sim.rebuild_neighbours();
  CHECK(calls == calls_after_first); // not called again for known pairs
  CHECK(sim.registry().size() == sim.linear().pairs.size() + n_glued);
  // Pull the top row away (prescribed velocity): the glue contacts open beyond break_gap and are
  // erased (1 m/s x 400 steps x ~1e-7 s = 40 um > 10 um).
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.fixed[i] = 1; // the bottom row held in place, the top row moving up
    p.vx[i] = 0.0, p.omega[i] = 0.0;
    p.vy[i] = p.y[i] > 0.25e-3 ? 1.0 : 0.0;
  }
  for (int s = 0; s < 400; ++s)
    sim.step();
  CHECK(sim.batch<GlueBatch>().pairs.size() == 0);
  std::size_t glue_in_registry = 0;
  sim.registry().for_each([&](PairKey, PairSlot s) { glue_in_registry += (s.batch == 1); });
  CHECK(glue_in_registry == 0);
}

TEST_CASE("batch stiffness enters the automatic timestep") {
  auto dt_with = [](double k) {
    GlueSimulation sim;
    sim.particles().add(0.0, 0.0, 0.25e-3, 2800.0);
    sim.particles().add(0.6e-3, 0.0, 0.25e-3, 2800.0); // apart: only the glue acts
    sim.batch<GlueBatch>().k = k;
    sim.batch<GlueBatch>().break_gap = 1.0;
    sim.install_contact<GlueBatch>(0, 1);
    sim.step();
    return sim.timestep();
  };
  // dt ~ 1/sqrt(K): 100x stiffer gives a 10x smaller step (1e-9: rounding).
  CHECK(dt_with(1e10) / dt_with(1e12) == doctest::Approx(10.0).epsilon(1e-9));
}

TEST_CASE("PairRegistry agrees with std::map over random sets, overwrites, erases and growth") {
  // The open-addressing table's backward-shift erase must keep every probe run unbroken; a
  // reference map checked after every operation catches an entry it loses or a stale one.
  PairRegistry reg;
  std::map<PairKey, PairSlot> ref;
  std::uint64_t s = 12345;
  auto next = [&s] { return s = s * 6364136223846793005ull + 1442695040888963407ull; };
  for (int op = 0; op < 60000; ++op) {
    // ids from a small range so that overwrites, erases of present keys and collisions are common
    const auto a = static_cast<std::uint32_t>((next() >> 33) % 300);
    const auto b = static_cast<std::uint32_t>((next() >> 33) % 300);
    if (a == b)
      continue;
    const PairKey k = make_pair_key(a, b);
    if ((next() >> 60) < 10) {
      const PairSlot v{static_cast<std::uint32_t>(op % 3), static_cast<std::uint32_t>(op)};
      reg.set(k, v);
      ref[k] = v;
    } else {
      reg.erase(k);
      ref.erase(k);
    }
    REQUIRE(reg.size() == ref.size());
    const PairSlot* found = reg.find(k);
    REQUIRE((found != nullptr) == ref.contains(k));
  }
  std::size_t n_seen = 0;
  reg.for_each([&](PairKey k, PairSlot v) {
    ++n_seen;
    REQUIRE(ref.contains(k));
    CHECK(ref[k].batch == v.batch);
    CHECK(ref[k].slot == v.slot);
  });
  CHECK(n_seen == ref.size());
  for (const auto& [k, v] : ref)
    REQUIRE(reg.find(k) != nullptr);
  reg.clear();
  CHECK(reg.size() == 0);
  CHECK(reg.find(ref.begin()->first) == nullptr);
}
