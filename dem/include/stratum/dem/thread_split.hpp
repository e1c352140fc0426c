#pragma once
// Measured load balance of the per-step parallel loops (issue 2: >= 1.8x on 2 threads).
//
// The loops run over fixed blocks (256 contacts or particles) whose results do not depend on the
// thread that computes them (per-contact outputs, per-block partial sums added in block order), so
// any assignment of blocks to threads gives bitwise the same step. With an even static split, one
// core of the shared 2-core machine finished its half of the particle pass 1.6x later than the
// other, whichever thread ran on it (docs/benchmarks.md): the other thread then waited. ThreadSplit
// keeps contiguous ranges (each thread keeps its blocks' data in its own cache, which a dynamic
// schedule loses: 35 % slower, measured) and moves the boundaries towards equal measured time.
#include <chrono>
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace stratum::dem {

class ThreadSplit {
public:
  /// Blocks [first, second) of thread t out of n_threads, for n_blocks blocks.
  std::pair<std::size_t, std::size_t> range(int t, int n_threads, std::size_t n_blocks) const;

  /// Before the loop (one thread): sizes the records for a team of n_threads (a new team size
  /// starts again from an even split).
  void prepare(int n_threads);

  /// Adds thread t's wall time [s] for `blocks` blocks in this call of the loop (thread-safe for
  /// distinct t, after prepare).
  void record(int t, double seconds, std::size_t blocks);

  /// After the loop (one thread): every `interval` calls, the shares move halfway towards the
  /// shares that would have equalised the measured times.
  void update();

  const std::vector<double>& shares() const { return share_; }

  static constexpr int interval = 16; ///< loop calls between adjustments (timer noise averages)

private:
  std::vector<double> share_;   ///< fraction of the blocks per thread (sums to 1)
  std::vector<double> seconds_; ///< per thread, since the last adjustment
  std::vector<double> blocks_;  ///< blocks per thread, since the last adjustment
  int calls_ = 0;
};

/// Below this many elements a per-element side loop of a step (the density-scaled masses, FIRE's
/// velocity mixing) stays on one thread: it then takes a few microseconds, about what starting the
/// second thread costs (an empty two-thread region: 2.8 us with a 400 ns cross-core round trip).
constexpr std::size_t threaded_loop_min_size = 4096;

/// The calling OpenMP thread's number and its team's size (0 and 1 without OpenMP).
inline std::pair<int, int> thread_in_team() {
#ifdef _OPENMP
  return {omp_get_thread_num(), omp_get_num_threads()};
#else
  return {0, 1};
#endif
}

/// Runs f(block) for every block of [0, n_blocks) on n_threads OpenMP threads, each on a
/// contiguous range chosen by `split` (nullptr: an even split), and times the threads for it.
template <class F>
void for_each_block(std::size_t n_blocks, int n_threads, ThreadSplit* split, F&& f) {
  if (n_threads <= 1 || n_blocks <= 1) {
    for (std::size_t b = 0; b < n_blocks; ++b)
      f(b);
    return;
  }
  const ThreadSplit even;
  const ThreadSplit& s = split ? *split : even;
  if (split)
    split->prepare(n_threads);
#pragma omp parallel num_threads(n_threads)
  {
    const auto [t, nt] = thread_in_team();
    const auto t0 = std::chrono::steady_clock::now();
    const auto [first, last] = s.range(t, nt, n_blocks);
    for (std::size_t b = first; b < last; ++b)
      f(b);
    if (split && nt == n_threads)
      split->record(t, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                    last - first);
  }
  if (split)
    split->update();
}

/// Runs f(group, block) for every block of several groups (group g has n_blocks[g] blocks) in one
/// parallel loop: each thread takes the same contiguous fraction of every group, the fraction
/// chosen by `split` over the groups' total block count, and is timed for the whole. For groups
/// that list the same particles in the same order (a simulation's contact batches, each in the
/// particles' storage order), each thread then works on the same particles in every group, as
/// with one for_each_block per group on equal shares. (Running the groups' blocks one after the
/// other as one range was measured slower: a thread got one batch's contacts of every particle.)
/// `split` must not be null.
template <class F>
void for_each_block_of_groups(std::span<const std::size_t> n_blocks, int n_threads,
                              ThreadSplit* split, F&& f) {
  std::size_t total = 0;
  for (std::size_t nb : n_blocks)
    total += nb;
  if (n_threads <= 1 || total <= 1) {
    for (std::size_t g = 0; g < n_blocks.size(); ++g)
      for (std::size_t b = 0; b < n_blocks[g]; ++b)
        f(g, b);
    return;
  }
  split->prepare(n_threads);
#pragma omp parallel num_threads(n_threads)
  {
    const auto [t, nt] = thread_in_team();
    const auto t0 = std::chrono::steady_clock::now();
    const auto [first, last] = split->range(t, nt, total);
    const double f0 = double(first) / double(total), f1 = double(last) / double(total);
    std::size_t done = 0;
    for (std::size_t g = 0; g < n_blocks.size(); ++g) {
      const auto at = [&](double fraction) {
        return std::min(n_blocks[g], std::size_t(std::llround(fraction * double(n_blocks[g]))));
      };
      const std::size_t b0 = t == 0 ? 0 : at(f0), b1 = t + 1 == nt ? n_blocks[g] : at(f1);
      for (std::size_t b = b0; b < b1; ++b)
        f(g, b);
      done += b1 > b0 ? b1 - b0 : 0;
    }
    if (nt == n_threads)
      split->record(t, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                    done);
  }
  split->update();
}

} // namespace stratum::dem
