// ctest-labels: unit model
// The coupler with fake participants (issue 6 "testable with fake participants"): lever-rule split,
// force balance, power balance to round-off, shared corners, exchange interval, bad interfaces.
#include "stratum/coupling/interface_coupler.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <vector>

using namespace stratum::coupling;

namespace {
struct FakeGrid : GridInterfaceView {
  std::vector<Vec2> x, v, f;
  std::vector<double> k;
  std::size_t n_interface_nodes() const override { return x.size(); }
  Vec2 node_position(std::size_t i) const override { return x[i]; }
  Vec2 node_velocity(std::size_t i) const override { return v[i]; }
  void add_node_force(std::size_t i, Vec2 force) override {
    f[i].x += force.x;
    f[i].y += force.y;
  }
  void add_node_stiffness(std::size_t i, double s) override { k[i] += s; }
};

struct FakeWalls : ParticleWallView {
  struct Seg {
    Vec2 a, b, va, vb;
    int n_moves = 0;
  };
  std::vector<Seg> seg;
  std::vector<std::vector<SegmentContact>> contacts;
  std::size_t n_segments() const override { return seg.size(); }
  void set_segment(std::size_t s, Vec2 a, Vec2 b, Vec2 va, Vec2 vb) override {
    seg[s] = {a, b, va, vb, seg[s].n_moves + 1};
  }
  std::span<const SegmentContact> segment_contacts(std::size_t s) const override {
    return contacts[s];
  }
};

// A square interface of side 2 m with 4 nodes per side (16 nodes), random node velocities.
void make_square(FakeGrid& g, FakeWalls& w, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int per_side = 4;
  const double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int side = 0; side < 4; ++side) {
    for (int q = 0; q < per_side; ++q) {
      const double t = static_cast<double>(q) / per_side;
      const auto* c0 = corners[side];
      const auto* c1 = corners[(side + 1) % 4];
      g.x.push_back({c0[0] + t * (c1[0] - c0[0]), c0[1] + t * (c1[1] - c0[1])});
      g.v.push_back({u(rng), u(rng)});
    }
  }
  g.f.assign(g.x.size(), Vec2{});
  g.k.assign(g.x.size(), 0.0);
  w.seg.assign(g.x.size(), {});
  w.contacts.assign(g.x.size(), {});
}
} // namespace

TEST_CASE("lever rule: a contact at xi = 0.25 sends 3/4 of its force to the first node") {
  CHECK(segment_parameter({0, 0}, {4, 0}, {1, 0.3}) == doctest::Approx(0.25));
  CHECK(segment_parameter({0, 0}, {4, 0}, {-1, 0}) == 0.0); // clamped to the end point
  CHECK(segment_parameter({0, 0}, {4, 0}, {9, 0}) == 1.0);
  const auto s = split_force({2.0, -4.0}, 0.25);
  CHECK(s[0].x == 1.5);
  CHECK(s[0].y == -3.0);
  CHECK(s[1].x == 0.5);
  CHECK(s[1].y == -1.0);
}

TEST_CASE("segments follow the nodes; forces and power balance to round-off") {
  std::mt19937 rng(7);
  FakeGrid g;
  FakeWalls w;
  make_square(g, w, rng);
  InterfaceCoupler c(g, w);
  c.move_segments();
  // Shared corners: segment s ends where segment s+1 starts, exactly.
  for (std::size_t s = 0; s < w.seg.size(); ++s) {
    const auto& next = w.seg[(s + 1) % w.seg.size()];
    CHECK(w.seg[s].b.x == next.a.x);
    CHECK(w.seg[s].b.y == next.a.y);
    CHECK(w.seg[s].vb.x == next.va.x);
  }
  std::uniform_real_distribution<double> u(0.0, 1.0), f(-1e6, 1e6);
  Vec2 total{};
  for (std::size_t s = 0; s < w.seg.size(); ++s) {
    for (int q = 0; q < 5; ++q) {
      const double xi = u(rng);
      const Vec2 p{w.seg[s].a.x + xi * (w.seg[s].b.x - w.seg[s].a.x),
                   w.seg[s].a.y + xi * (w.seg[s].b.y - w.seg[s].a.y)};
      const Vec2 force{f(rng), f(rng)};
      w.contacts[s].push_back({p, force, 1e9});
      total.x += force.x;
      total.y += force.y;
    }
  }
  const CouplerPower p = c.transfer_forces();
  Vec2 nodes{};
  double k_sum = 0.0;
  for (std::size_t i = 0; i < g.f.size(); ++i) {
    nodes.x += g.f[i].x;
    nodes.y += g.f[i].y;
    k_sum += g.k[i];
  }
  const double rel_power = std::fabs(p.segments - p.nodes) / std::fabs(p.segments);
  std::cout << "power on segments " << p.segments << " W/m, on nodes " << p.nodes
            << " W/m, relative difference " << rel_power << "\n";
  // Round-off: ~80 products of O(1e6) terms summed in different orders; 1e-12 is ~1e4 ulps.
  CHECK(rel_power < 1e-12);
  CHECK(nodes.x == doctest::Approx(total.x).epsilon(1e-12));
  CHECK(nodes.y == doctest::Approx(total.y).epsilon(1e-12));
  CHECK(k_sum == doctest::Approx(80 * 1e9).epsilon(1e-12));
}

TEST_CASE("exchange interval N moves the segments every N cycles only") {
  std::mt19937 rng(3);
  FakeGrid g;
  FakeWalls w;
  make_square(g, w, rng);
  InterfaceCoupler c(g, w, 3);
  for (int cycle = 0; cycle < 9; ++cycle) {
    c.move_segments();
    c.transfer_forces();
  }
  CHECK(w.seg[0].n_moves == 3);
  CHECK(c.n_cycles() == 9);
}

TEST_CASE("bad interfaces are rejected with a reason") {
  std::mt19937 rng(1);
  FakeGrid g;
  FakeWalls w;
  make_square(g, w, rng);
  w.seg.pop_back();
  CHECK_THROWS_WITH_AS(InterfaceCoupler(g, w), doctest::Contains("one segment per node"),
                       std::invalid_argument);
  w.seg.push_back({});
  g.x[5] = g.x[4]; // a zero-length edge: the interface does not close
  CHECK_THROWS_WITH_AS(InterfaceCoupler(g, w), doctest::Contains("does not close"),
                       std::invalid_argument);
  g.x[5] = {g.x[4].x + 0.1, g.x[4].y};
  CHECK_THROWS_AS(InterfaceCoupler(g, w, 0), std::invalid_argument);
}
