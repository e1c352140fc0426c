// ctest-labels: unit
// ThreadSplit (thread_split.hpp): the per-thread block ranges tile [0, n) without gap or overlap
// for any shares, the shares move towards equal measured time, and for_each_block visits every
// block exactly once on any thread count.
#include "stratum/dem/thread_split.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <vector>

using namespace stratum::dem;

namespace {
// The ranges of all threads, checked to tile [0, n_blocks) in thread order.
void check_tiling(const ThreadSplit& s, int n_threads, std::size_t n_blocks) {
  std::size_t next = 0;
  for (int t = 0; t < n_threads; ++t) {
    const auto [first, last] = s.range(t, n_threads, n_blocks);
    CHECK(first == next);
    CHECK(last >= first);
    next = last;
  }
  CHECK(next == n_blocks);
}
} // namespace

TEST_CASE("an unmeasured split is even and tiles the blocks") {
  const ThreadSplit s;
  for (int nt = 1; nt <= 4; ++nt)
    for (std::size_t n : {0, 1, 2, 3, 40, 41, 1000})
      check_tiling(s, nt, n);
  CHECK(s.range(0, 2, 40) == std::pair<std::size_t, std::size_t>{0, 20});
  CHECK(s.range(1, 2, 40) == std::pair<std::size_t, std::size_t>{20, 40});
}

TEST_CASE("the shares move towards equal time and keep tiling the blocks") {
  ThreadSplit s;
  const std::size_t n_blocks = 120;
  // Thread 0 needs 2 time units per block, thread 1 one: equal times need shares 1/3 and 2/3.
  for (int call = 0; call < 40 * ThreadSplit::interval; ++call) {
    s.prepare(2);
    for (int t = 0; t < 2; ++t) {
      const auto [first, last] = s.range(t, 2, n_blocks);
      s.record(t, (t == 0 ? 2.0 : 1.0) * double(last - first), last - first);
    }
    s.update();
    check_tiling(s, 2, n_blocks);
  }
  // Halfway steps converge geometrically; after 40 adjustments only the rounding of the block
  // boundary (1/120 of the blocks) is left.
  REQUIRE(s.shares().size() == 2);
  CHECK(s.shares()[0] == doctest::Approx(1.0 / 3.0).epsilon(0.02));
  CHECK(s.shares()[1] == doctest::Approx(2.0 / 3.0).epsilon(0.02));
  // A new team size starts again from an even split.
  s.prepare(3);
  CHECK(s.shares()[0] == doctest::Approx(1.0 / 3.0));
  check_tiling(s, 3, n_blocks);
}

TEST_CASE("a stalled thread keeps a floor share, so it is still measured") {
  ThreadSplit s;
  for (int call = 0; call < 20 * ThreadSplit::interval; ++call) {
    s.prepare(2);
    for (int t = 0; t < 2; ++t) {
      const auto [first, last] = s.range(t, 2, 100);
      s.record(t, (t == 0 ? 1000.0 : 1.0) * double(last - first), last - first);
    }
    s.update();
  }
  CHECK(s.shares()[0] >= 0.125 - 1e-12); // a quarter of an even share
  check_tiling(s, 2, 100);
}

TEST_CASE("for_each_block visits every block once, with or without a split") {
  for (int nt = 1; nt <= 3; ++nt) {
    ThreadSplit split;
    for (ThreadSplit* sp : {static_cast<ThreadSplit*>(nullptr), &split})
      for (int rep = 0; rep < 3 * ThreadSplit::interval; ++rep) {
        std::vector<std::atomic<int>> seen(257);
        for_each_block(seen.size(), nt, sp, [&](std::size_t b) { ++seen[b]; });
        for (const auto& v : seen)
          REQUIRE(v.load() == 1);
      }
  }
}

TEST_CASE("for_each_block_of_groups visits every block of every group once, and each thread the "
          "same fraction of every group") {
  // Groups as a simulation's batches have them: many blocks, few, one, none.
  const std::vector<std::size_t> n_blocks{71, 9, 1, 0, 30};
  for (int nt = 1; nt <= 3; ++nt) {
    ThreadSplit split;
    for (int rep = 0; rep < 3 * ThreadSplit::interval; ++rep) {
      std::vector<std::vector<std::atomic<int>>> seen;
      std::vector<std::vector<int>> owner;
      for (std::size_t nb : n_blocks) {
        seen.emplace_back(nb);
        owner.emplace_back(nb, -1);
      }
      const std::vector<double> shares = split.shares(); // the call's update() may move them
      for_each_block_of_groups(n_blocks, nt, &split, [&](std::size_t g, std::size_t b) {
        ++seen[g][b];
#ifdef _OPENMP
        owner[g][b] = omp_get_thread_num();
#else
        owner[g][b] = 0;
#endif
      });
      for (std::size_t g = 0; g < n_blocks.size(); ++g) {
        for (std::size_t b = 0; b < n_blocks[g]; ++b) {
          INFO("threads " << nt << ", group " << g << ", block " << b);
          REQUIRE(seen[g][b].load() == 1);
          // Contiguous per thread, in thread order: the owner never decreases along a group.
          if (b > 0)
            CHECK(owner[g][b] >= owner[g][b - 1]);
        }
      }
      // The first group (71 blocks) follows the split's shares to within a block per thread.
      if (nt > 1 && shares.size() == std::size_t(nt)) {
        std::vector<int> count(std::size_t(nt), 0);
        for (int o : owner[0])
          ++count[std::size_t(o)];
        for (int t = 0; t < nt; ++t)
          CHECK(std::abs(count[std::size_t(t)] - shares[std::size_t(t)] * 71.0) <= 2.0);
      }
    }
  }
}
