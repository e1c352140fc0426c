#pragma once
// Persistent contact storage shared by all contact models (issue 2 "DEM core"; STYLE "Data and hot
// loops"). A contact model's contacts live in one *batch* (a plain type, see the ContactBatch
// concept below). Every batch holds a ContactPairs (stable ids + cached storage indices) plus its
// own per-contact state as SoA; the simulation keeps a PairRegistry that says which batch holds a
// pair, so a pair is never in two batches and its history survives neighbour rebuilds and
// re-sorting.
#include "stratum/dem/contact_kernel.hpp"
#include "stratum/dem/particles.hpp"
#include "stratum/dem/thread_split.hpp"

#include <algorithm>
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace stratum::dem {

/// Key of an unordered pair of stable ids: (id_lo << 32) | id_hi.
using PairKey = std::uint64_t;

inline PairKey make_pair_key(std::uint32_t id_a, std::uint32_t id_b) {
  const std::uint32_t lo = std::min(id_a, id_b), hi = std::max(id_a, id_b);
  return (static_cast<PairKey>(lo) << 32) | hi;
}
inline std::uint32_t pair_key_lo(PairKey k) {
  return static_cast<std::uint32_t>(k >> 32);
}
inline std::uint32_t pair_key_hi(PairKey k) {
  return static_cast<std::uint32_t>(k & 0xffffffffu);
}

/// Where a pair lives: batch index in the simulation's batch list (0 = linear) and slot in it.
struct PairSlot {
  std::uint32_t batch = 0;
  std::uint32_t slot = 0;
};

/// Which batch holds each ball-ball contact, keyed by stable-id pair. Maintained by the simulation
/// (neighbour rebuild, installation through Simulation::install_contact, erasure); consulted only
/// at rebuilds and installations, never in the per-step force loop.
///
/// An open-addressing table (linear probing, backward-shift deletion, load <= 1/2): a neighbour
/// rebuild looks up every candidate pair, and std::unordered_map's node per entry made that the
/// largest serial part of a rebuild (1.7 ms of 4-5 ms at 10,000 disks, docs/benchmarks.md
/// "Session 8"). A pointer from find() is valid until the next set() or erase().
class PairRegistry {
public:
  const PairSlot* find(PairKey k) const {
    const std::size_t h = locate_(k);
    return h == npos_ ? nullptr : &table_[h].slot;
  }
  PairSlot* find(PairKey k) {
    const std::size_t h = locate_(k);
    return h == npos_ ? nullptr : &table_[h].slot;
  }
  void set(PairKey k, PairSlot s) {
    if (2 * (size_ + 1) > table_.size())
      rehash_(std::max<std::size_t>(16, 2 * table_.size()));
    std::size_t h = home_(k);
    while (table_[h].key != empty_ && table_[h].key != k)
      h = (h + 1) & mask_;
    if (table_[h].key == empty_) {
      table_[h].key = k;
      ++size_;
    }
    table_[h].slot = s;
  }
  void erase(PairKey k) {
    std::size_t hole = locate_(k);
    if (hole == npos_)
      return;
    // Backward shift: an entry further along the probe run moves into the hole when the hole lies
    // between its home slot and its slot (cyclically), so every run stays unbroken.
    for (std::size_t j = (hole + 1) & mask_; table_[j].key != empty_; j = (j + 1) & mask_) {
      const std::size_t home = home_(table_[j].key);
      if (((j - home) & mask_) >= ((j - hole) & mask_)) {
        table_[hole] = table_[j];
        hole = j;
      }
    }
    table_[hole].key = empty_;
    --size_;
  }
  std::size_t size() const { return size_; }
  void clear() {
    for (Entry& e : table_)
      e.key = empty_;
    size_ = 0;
  }
  void reserve(std::size_t n) {
    std::size_t cap = 16;
    while (cap < 2 * n)
      cap *= 2;
    if (cap > table_.size())
      rehash_(cap);
  }
  template <class F> void for_each(F&& f) const {
    for (const Entry& e : table_)
      if (e.key != empty_)
        f(e.key, e.slot);
  }

private:
  struct Entry {
    PairKey key;
    PairSlot slot;
  };
  // No pair key has equal halves (make_pair_key of two distinct ids), so this one marks a free
  // slot.
  static constexpr PairKey empty_ = ~PairKey{0};
  static constexpr std::size_t npos_ = ~std::size_t{0};

  std::size_t home_(PairKey k) const {
    // Fibonacci hashing: the high bits of k times 2^64 / golden ratio.
    return std::size_t((k * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  std::size_t locate_(PairKey k) const {
    if (size_ == 0)
      return npos_;
    for (std::size_t h = home_(k);; h = (h + 1) & mask_) {
      if (table_[h].key == k)
        return h;
      if (table_[h].key == empty_)
        return npos_;
    }
  }
  void rehash_(std::size_t capacity) { // capacity: a power of two
    std::vector<Entry> old(capacity, Entry{empty_, PairSlot{}});
    old.swap(table_);
    mask_ = capacity - 1;
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c >>= 1)
      --shift_;
    size_ = 0;
    for (const Entry& e : old)
      if (e.key != empty_)
        set(e.key, e.slot);
  }

  std::vector<Entry> table_;
  std::size_t mask_ = 0;
  unsigned shift_ = 64;
  std::size_t size_ = 0;
};

/// The pair part of a batch: piece 1 = smaller stable id (spec "Sign conventions").
/// id1/id2 are stable ids; i1/i2 are storage indices, refreshed by the simulation after every
/// re-sort (a batch must not cache storage indices anywhere else).
struct ContactPairs {
  std::vector<std::uint32_t> id1, id2; ///< stable ids, id1 < id2
  std::vector<std::uint32_t> i1, i2;   ///< storage indices of id1, id2
  /// Set erase_flag[c] = 1 during update() to ask the simulation to delete contact c after this
  /// step's forces are gathered (e.g. a broken flat joint opened beyond its gap, spec §3.7); also
  /// set any_erase = true. The simulation then calls the batch's keep_only() and clears the flags.
  std::vector<std::uint8_t> erase_flag;
  bool any_erase = false;

  std::size_t size() const { return id1.size(); }
  void push_back(std::uint32_t a_id1, std::uint32_t a_id2, std::uint32_t a_i1, std::uint32_t a_i2) {
    id1.push_back(a_id1);
    id2.push_back(a_id2);
    i1.push_back(a_i1);
    i2.push_back(a_i2);
    erase_flag.push_back(0);
  }
  PairKey key(std::size_t c) const { return make_pair_key(id1[c], id2[c]); }
  void clear() {
    id1.clear(), id2.clear(), i1.clear(), i2.clear(), erase_flag.clear();
    any_erase = false;
  }
};

/// True if keep[k] >= k for every k: then keep_only can copy in place (each source is read before
/// it is overwritten). The compaction of Simulation::apply_erasures_ is such a list; a reordering
/// (Simulation::sort_persistent_contacts_) is not.
inline bool keeps_in_place(std::span<const std::uint32_t> keep) {
  for (std::size_t k = 0; k < keep.size(); ++k)
    if (keep[k] < k)
      return false;
  return true;
}

/// Keeps v[keep[0] * n .. keep[0] * n + n), v[keep[1] * n ..), ... in that order: n values per
/// contact (e.g. one per flat-joint element). keep is a compaction list or a permutation.
template <class T>
void keep_only(std::vector<T>& v, std::span<const std::uint32_t> keep, std::size_t n) {
  if (keeps_in_place(keep)) {
    for (std::size_t k = 0; k < keep.size(); ++k)
      for (std::size_t e = 0; e < n; ++e)
        v[k * n + e] = v[keep[k] * n + e];
    v.resize(keep.size() * n);
    return;
  }
  std::vector<T> out;
  out.reserve(keep.size() * n);
  for (const std::uint32_t c : keep)
    for (std::size_t e = 0; e < n; ++e)
      out.push_back(v[c * n + e]);
  v.swap(out);
}

/// Keeps v[keep[0]], v[keep[1]], ... in that order. For batch compaction and reordering.
template <class T> void keep_only(std::vector<T>& v, std::span<const std::uint32_t> keep) {
  keep_only(v, keep, 1);
}
inline void keep_only(ContactPairs& p, std::span<const std::uint32_t> keep) {
  keep_only(p.id1, keep), keep_only(p.id2, keep), keep_only(p.i1, keep), keep_only(p.i2, keep);
  keep_only(p.erase_flag, keep);
  std::fill(p.erase_flag.begin(), p.erase_flag.end(), std::uint8_t{0});
  p.any_erase = false;
}

/// Per-contact output slice of one batch: store(c, ...) records contact c's ContactForce (force
/// on piece 2 [N/m], moments with lever arms on 1 and 2 [N m/m]; contact_kernel.hpp). The four
/// values of a contact are stored together (fx, fy, m1, m2) so that the per-particle gather reads
/// one cache line per contact.
struct ForceSpan {
  double* data; ///< 4 doubles per contact
  std::size_t n;
  void store(std::size_t c, double fx, double fy, double m1, double m2) const {
    double* f = data + 4 * c;
    f[0] = fx, f[1] = fy, f[2] = m1, f[3] = m2;
  }
  void store(std::size_t c, const ContactForce& f) const { store(c, f.fx, f.fy, f.m1, f.m2); }
};

/// Per-contact timestep stiffnesses (spec §1.4): normal K_n [N/m/m], shear K_s [N/m/m], bending
/// K_b [N m/rad/m] (0 for models without a contact couple).
struct StiffnessSpan {
  double* kn;
  double* ks;
  double* kb;
  std::size_t n;
};

/// Energy terms a batch reports from one update() call (issue 2 "Energy bookkeeping").
struct BatchEnergy {
  double strain = 0.0;   ///< elastic energy stored in the batch's contacts after the update [J/m]
                         ///< (filled when UpdateContext::energy_snapshot)
  double friction = 0.0; ///< energy dissipated by slip (and breakage) during this update [J/m]
};

/// What a batch update may use besides particles and dt.
struct UpdateContext {
  int n_threads = 1;        ///< OpenMP threads; results must not depend on it
  bool track_energy = true; ///< fill BatchEnergy (may be skipped for speed when false)
  /// With track_energy: also evaluate the state energy (BatchEnergy::strain) in this update. The
  /// path integral (friction) is needed every step; the stored strain energy is a function of the
  /// state, needed only on the steps whose energies are read (Simulation::run evaluates it on its
  /// last step only). A batch may always fill strain; it must fill friction whenever tracking.
  bool energy_snapshot = true;
  std::uint64_t step = 0; ///< current step number (for event logs)
  double time = 0.0;      ///< current time [s]
  /// This batch's block-to-thread balance (thread_split.hpp; nullptr: even split). Scheduling
  /// only: the update's results must not depend on it.
  ThreadSplit* split = nullptr;
};

/// A new ball-ball pair handed to a batch (by the neighbour search's policy or by installation).
struct NewPair {
  std::uint32_t id1, id2; ///< stable ids, id1 < id2
  std::uint32_t i1, i2;   ///< storage indices
  double gap;             ///< |x2 - x1| - (r1 + r2) at the time of creation [m]
};

/// Deterministic parallel sum over fixed blocks: f(begin, end, acc) adds into acc[0..N-1] for the
/// contacts/particles [begin, end); blocks have a fixed size independent of the thread count, and
/// the block partial sums are added in block order, so the totals are bitwise the same for any
/// thread count (issue 2 "Parallel ... deterministic").
/// The blocks go to the threads in contiguous ranges chosen by `split` (nullptr: even).
template <std::size_t N, class F>
std::array<double, N> block_sum(std::size_t n, int n_threads, ThreadSplit* split, F&& f) {
  // 256: enough blocks to balance the threads; the size is fixed, so sums do not depend on them.
  constexpr std::size_t block = 256;
  const std::size_t n_blocks = (n + block - 1) / block;
  std::vector<std::array<double, N>> partial(n_blocks);
  for_each_block(n_blocks, n_threads, split, [&](std::size_t b) {
    std::array<double, N> acc{};
    const std::size_t begin = b * block, end = std::min(n, begin + block);
    f(begin, end, acc.data());
    partial[b] = acc;
  });
  std::array<double, N> total{};
  for (const auto& p : partial)
    for (std::size_t k = 0; k < N; ++k)
      total[k] += p[k];
  return total;
}

/// What a contact-model batch provides (a plain type: no virtual calls; the simulation calls each
/// member once per step for the whole batch):
///  - `static constexpr std::string_view keyword` (the model keyword, e.g. "flat_joint");
///  - `ContactPairs pairs` (public member);
///  - `void update(const ParticleStore&, double dt, const UpdateContext&, ForceSpan, BatchEnergy&)`
///    computes every contact's ContactForce from a PairKinematics (piece 1 = pairs.i1) and stores
///    it with ForceSpan::store(c, ...), for *all* c < pairs.size() (zero force for open contacts);
///  - `void stiffness(const ParticleStore&, StiffnessSpan) const` fills per-contact K_n, K_s, K_b;
///  - `void add_contact(const NewPair&, const ParticleStore&)` appends a contact (pairs.push_back +
///    its own state);
///  - `void keep_only(std::span<const std::uint32_t> keep)` compacts or reorders pairs and state
///    (use the keep_only helpers above; keep is a compaction list or a permutation).
template <class B>
concept ContactBatch = requires(B b, const B cb, const ParticleStore& p, double dt,
                                const UpdateContext& ctx, ForceSpan f, StiffnessSpan s,
                                BatchEnergy& e, const NewPair& np,
                                std::span<const std::uint32_t> keep) {
  { B::keyword } -> std::convertible_to<std::string_view>;
  { b.pairs } -> std::convertible_to<ContactPairs&>;
  b.update(p, dt, ctx, f, e);
  cb.stiffness(p, s);
  b.add_contact(np, p);
  b.keep_only(keep);
};

/// The inputs of one update that a BlockedBatch keeps from begin_update to end_update.
struct BlockedPass {
  const ParticleStore* particles = nullptr;
  double dt = 0.0;
  ForceSpan out{nullptr, 0}; ///< out.n: the batch's contacts
  bool track_energy = false, energy_snapshot = false;

  BlockedPass() = default;
  BlockedPass(const ParticleStore& p, double step_dt, const UpdateContext& ctx, ForceSpan forces)
      : particles(&p), dt(step_dt), out(forces), track_energy(ctx.track_energy),
        energy_snapshot(ctx.energy_snapshot) {}
  /// Blocks of `block` contacts that cover the batch.
  std::size_t n_blocks(std::size_t block) const { return (out.n + block - 1) / block; }
  /// The contacts [first, last) of block b.
  std::size_t first(std::size_t b, std::size_t block) const { return b * block; }
  std::size_t last(std::size_t b, std::size_t block) const {
    return std::min(out.n, (b + 1) * block);
  }
};

/// A batch whose update also runs in three phases, so that the simulation can run the blocks of
/// every batch in one parallel loop (Simulation::update_contacts_): one fork and barrier per step
/// for all batches, on one measured split, instead of one per batch (a fork and join cost 2.8 us
/// with the host's 400 ns cross-core round trip, and the batches' imbalances add up).
///  - `std::size_t begin_update(const ParticleStore&, double dt, const UpdateContext&, ForceSpan)`
///    (one thread) keeps the inputs and returns the number of blocks;
///  - `void update_block(std::size_t block)` computes one block (any thread, blocks concurrently);
///  - `void end_update(const UpdateContext&, BatchEnergy&)` (one thread) combines the blocks in
///    block order.
/// update() must be begin_update, update_block for every block, end_update: the same results.
template <class B>
concept BlockedBatch = requires(B b, const ParticleStore& p, double dt, const UpdateContext& ctx,
                                ForceSpan f, BatchEnergy& e, std::size_t k) {
  { b.begin_update(p, dt, ctx, f) } -> std::convertible_to<std::size_t>;
  b.update_block(k);
  b.end_update(ctx, e);
};

/// A BlockedBatch's update() on its own: begin_update, its blocks on ctx.n_threads threads by
/// ctx.split, end_update.
template <class B>
void run_blocked_update(B& batch, const ParticleStore& p, double dt, const UpdateContext& ctx,
                        ForceSpan out, BatchEnergy& energy) {
  const std::size_t n_blocks = batch.begin_update(p, dt, ctx, out);
  for_each_block(n_blocks, ctx.n_threads, ctx.split, [&](std::size_t b) { batch.update_block(b); });
  batch.end_update(ctx, energy);
}

} // namespace stratum::dem
