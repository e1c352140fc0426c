#pragma once
// The DEM step loop (spec dem.md §1.2 leapfrog, §1.3 local damping, §1.4 timestep, §11b).
//
// HOW TO ADD A CONTACT MODEL. Write a batch type that satisfies ContactBatch (contact_store.hpp):
// parameters + per-contact state as SoA + one update() over the whole batch that builds a
// PairKinematics per contact (piece 1 = pairs.i1 = the smaller stable id) and stores a
// ContactForce. Then name it in the simulation type:
//     using RockSimulation = Simulation<FlatJointBatch, SmoothJointBatch>;
// The batch list is a compile-time std::tuple (LinearBatch is always batch 0), so there is no
// virtual call per contact and no central dispatch to edit. A batch that also offers the phases
// of BlockedBatch (begin_update / update_block / end_update) has its blocks run in one parallel
// loop with the other batches' when every batch of the list offers them (the built-in ones do);
// otherwise each batch's update() runs its own loop. Contacts enter a batch
//   - by installation: sim.install_contact<FlatJointBatch>(id_a, id_b) (after packing; moves the
//     pair out of whatever batch held it), then set its state through the returned slot;
//   - from the neighbour search: a pair that first comes within the Verlet skin goes to the linear
//     batch unless the NewPairPolicy (called once per new pair, not per step) returns the index of
//     another batch (Simulation::batch_index<SmoothJointBatch>()).
// They leave a batch when the batch sets pairs.erase_flag[c] (and pairs.any_erase) in update(); the
// simulation deletes them after the step's gather. Linear pairs are re-made at every neighbour
// rebuild (history carried over by stable-id key); pairs of other batches persist until erased.
//
// One step (step()):
//   pre-step hooks -> neighbour rebuild if any particle moved or grew more than skin/2 (then maybe
//   re-sort particles in Morton order of their cells) -> timestep update (every timestep_interval
//   steps and after every rebuild, from every batch's stiffness()) -> every batch's update() (or
//   blocks, one loop for all) into per-contact force arrays, wall contacts -> per-particle gather
//   in a fixed order (CSR) -> erasures -> leapfrog with local damping -> walls move -> post-step
//   hooks.
// Results are bitwise identical for any OpenMP thread count: per-contact work is independent, the
// gather sums each particle's contacts in a fixed order, and every reduction uses block_sum.
#include "stratum/dem/contact_store.hpp"
#include "stratum/dem/models/linear.hpp"
#include "stratum/dem/particles.hpp"
#include "stratum/dem/simulation_state.hpp"
#include "stratum/dem/walls.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace stratum::dem {

/// Largest timestep safety factor S accepted (§1.4 "why it is safe"): the critical S of two equal
/// masses on one spring and of a uniform chain, for which the stiffness estimate is tight.
inline constexpr double max_safety_factor = std::numbers::sqrt2;

struct SimulationSettings {
  double local_damping =
      0.7; ///< PFC local damping alpha in [0, 1), translation and rotation (§1.3)
  /// S in (0, max_safety_factor = √2], dt = S min_i dt_i (§1.4). 0.8 is PFC's value; YADE's
  /// dt = √2·0.8·sqrt(m/K) is S = 1.13 here.
  double safety_factor = 0.8;
  double timestep = 0.0;         ///< fixed timestep [s]; 0 = automatic (§1.4)
  int timestep_interval = 100;   ///< steps between automatic timestep updates
  double timestep_growth = 1.05; ///< max growth factor of the automatic dt per update (YADE)
  /// Density scaling target dt [s] (§1.5, genesis phases only): 0 = off; > 0 scales each body's
  /// inertial mass so that the automatic timestep equals this value.
  double density_scaling_timestep = 0.0;
  double skin = 0.0;        ///< Verlet skin [m]; 0 = 0.15 x mean radius at the first step
  int resort_interval = 20; ///< re-sort particles every this many neighbour rebuilds (0 = never)
  double gravity_x = 0.0, gravity_y = 0.0; ///< [m/s^2]
  int n_threads = 1;                       ///< OpenMP threads (results do not depend on it)
  /// Energy bookkeeping: the path integrals (friction, damping, boundary work) every step, the
  /// state energies (kinetic, strain) on every step() and on the last step of every run(n).
  bool track_energy = true;
  /// A particle that moves more than this fraction of its radius in one step stops the run
  /// ("exploding" dynamics, issue 2 "Bad input").
  double max_step_displacement = 0.5;

  /// Throws InvalidParameter naming the field for any value out of range.
  void validate() const;
};

/// Energy bookkeeping [J/m] (issue 2). balance() stays constant up to O(dt^2) in a correct run:
/// kinetic + strain + friction + damping - boundary. kinetic and strain are the values of the last
/// energy snapshot: every step() call and the last step of every run(n) call (inside run(n) they
/// are not evaluated: a state energy read nowhere costs a fifth of a linear step, measured with
/// `stratum bench dem`); the other three are cumulative and exact after every step.
struct EnergyBudget {
  double kinetic = 0.0;  ///< sum m v_- . v_+ / 2 + I w_- w_+ / 2 (time-centred leapfrog form)
  double strain = 0.0;   ///< elastic energy stored in all contacts (ball-ball and ball-wall)
  double friction = 0.0; ///< cumulative slip (and bond-break) dissipation
  double damping = 0.0;  ///< cumulative local-damping dissipation
  double boundary = 0.0; ///< cumulative work done on the particles by walls, applied loads, gravity
  double balance() const { return kinetic + strain + friction + damping - boundary; }
};

/// Measurement region for the stress sigma = (1/A) sum_c F_c (x) l_c (issue 2; spec §11b).
struct StressRegion {
  enum class Kind { circle, rectangle } kind = Kind::circle;
  double cx = 0, cy = 0, radius = 0;
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  static StressRegion circle(double cx, double cy, double r);
  static StressRegion rectangle(double xmin, double ymin, double xmax, double ymax);
  double area() const;
  bool contains(double x, double y) const;
};

/// 2D stress tensor [Pa], compression positive (spec "Sign conventions").
struct Stress2D {
  double xx = 0, xy = 0, yx = 0, yy = 0;
};

/// Thrown when a run goes wrong (NaN state, exploding dynamics); the message names the step and
/// the particle.
class SimulationError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// One ball-wall contact as the wall sees it (SimulationCore::wall_contact).
struct WallContactRecord {
  std::size_t wall = 0;            ///< wall index
  std::uint32_t particle = 0;      ///< particle stable id
  double x = 0, y = 0;             ///< wall point touched (closest point of the wall) [m]
  double force_x = 0, force_y = 0; ///< force on the wall [N/m]
  double stiffness = 0;            ///< k_n + k_s [N/m/m]; 0 = not touching
};

/// A ball-ball pair within the Verlet range, as found by the neighbour search.
struct CandidatePair {
  std::uint32_t i1, i2; ///< storage indices, piece 1 = smaller stable id
  double gap;           ///< [m]
};

/// The non-template part of the simulation: particles, walls, neighbour search, gather,
/// integration, timestep, energy, stress. Simulation<...> adds the batch list.
class SimulationCore {
public:
  explicit SimulationCore(SimulationSettings settings = {});
  virtual ~SimulationCore() = default;
  SimulationCore(const SimulationCore&) = delete;
  SimulationCore& operator=(const SimulationCore&) = delete;

  ParticleStore& particles() { return particles_; }
  const ParticleStore& particles() const { return particles_; }
  WallSet& walls() { return walls_; }
  const WallSet& walls() const { return walls_; }
  /// Settings may be changed between steps; they are validated at the next step.
  SimulationSettings& settings() { return settings_; }
  const SimulationSettings& settings() const { return settings_; }
  const PairRegistry& registry() const { return registry_; }

  double time() const { return time_; }
  std::uint64_t step_count() const { return step_; }
  /// The timestep used by the last step (or to be used by the next one) [s].
  double timestep() const { return dt_; }
  const EnergyBudget& energy() const { return energy_; }

  /// Total number of ball-ball contacts in all batches (open or touching) and of wall contacts.
  std::size_t n_pairs() const { return n_pair_contacts_; }
  std::size_t n_wall_pairs() const { return wall_.i.size(); }
  /// Contacts (ball-ball + ball-wall) that carried a non-zero force in the last step.
  std::size_t n_active_contacts() const;
  /// Verlet-list rebuilds so far.
  std::size_t n_rebuilds() const { return n_rebuilds_; }
  /// Ask for a neighbour rebuild at the next step (e.g. after moving particles by hand).
  void request_rebuild() { force_rebuild_ = true; }
  /// Recompute the timestep at the next step (e.g. after changing settings().timestep; a coupled
  /// grid that needs one global dt, spec continuum_coupling.md §4.4).
  void request_timestep_update() { timestep_due_ = true; }

  /// Velocity mixing v <- keep v + c F / m of every particle (FIRE's downhill step, genesis.cpp),
  /// with F and 1/m of the present state, applied by the next step() in its particle pass (one
  /// parallel loop less per step) when nothing in that step reads the velocities or changes the
  /// masses before the pass (no hook, no neighbour rebuild, no timestep update, a contact pass
  /// that reads positions only), and at its start otherwise. Either way the state is bitwise that
  /// of mixing now (apply_velocity_mix). Until then particles() shows the unmixed velocities: a
  /// caller that reads or changes particles between steps applies the mix first.
  void defer_velocity_mix(double keep, double c) {
    apply_velocity_mix();
    velocity_mix_ = {true, keep, c};
  }
  /// Applies a deferred velocity mix now (no-op without one).
  void apply_velocity_mix();
  bool velocity_mix_pending() const { return velocity_mix_.pending; }

  /// sigma = (1/A) sum F2 (x) (x2 - x1) over ball-ball contacts whose contact point lies in the
  /// region, plus ball-wall contacts with F (on the ball) (x) (x_ball - x_c); last step's forces.
  Stress2D measure_stress(const StressRegion& region) const;
  /// sum_i |F_i + F_ext,i| / sum_c |F_c| of the last step (PFC-style unbalanced-force ratio, §1.6).
  double unbalanced_force_ratio() const;

  /// Force of the last step of contact `slot` of batch b (force on piece 2, moments on 1 and 2).
  ContactForce contact_force(std::size_t b, std::size_t slot) const {
    const double* f = cf_.data() + 4 * (offsets_[b] + slot);
    return ContactForce{f[0], f[1], f[2], f[3]};
  }
  /// Force of the last step of wall contact k (force on the particle; see wall_contact_particle).
  ContactForce wall_contact_force(std::size_t k) const {
    const double* f = cf_.data() + 4 * (n_pair_contacts_ + k);
    return ContactForce{f[0], f[1], f[2], f[3]};
  }
  /// Wall contact k as the wall sees it after the last force update (the coupling's
  /// ParticleWallView, spec continuum_coupling.md §4.3): the point q of the wall the particle
  /// touches, the force on the WALL (minus the force on the particle) and k_n + k_s; all zero when
  /// the contact does not touch.
  WallContactRecord wall_contact(std::size_t k) const {
    const double* f = cf_.data() + 4 * (n_pair_contacts_ + k);
    return WallContactRecord{wall_.wall[k], wall_.id[k], wall_.px[k],       wall_.py[k],
                             -f[0],         -f[1],       wall_.stiffness[k]};
  }
  /// Wall index and particle stable id of wall contact k.
  std::size_t wall_contact_wall(std::size_t k) const { return wall_.wall[k]; }
  std::uint32_t wall_contact_particle(std::size_t k) const { return wall_.id[k]; }

protected:
  // ---- called by Simulation<...> ----
  void prepare_first_step_();
  bool needs_rebuild_() const;
  /// The timestep settings differ from those of the last timestep update (one is then due).
  bool timestep_settings_changed_() const;
  /// A deferred velocity mix can wait for the particle pass of the next step: nothing before the
  /// pass reads velocities or changes masses. `contact_pass_reads_velocities` is the batches' say.
  bool velocity_mix_can_wait_(bool contact_pass_reads_velocities) const;
  void find_candidate_pairs_(std::vector<CandidatePair>& out);
  /// True when this rebuild re-sorts (every resort_interval rebuilds, the first one included).
  bool resort_due_() const;
  /// Re-sorts particles (Morton order of cells); returns true if storage order changed.
  bool resort_particles_();
  void refresh_indices_(ContactPairs& pairs) const;
  void rebuild_wall_contacts_();
  void finish_rebuild_();
  /// Sets offsets and array sizes from the batch sizes and builds the per-particle gather lists.
  void layout_(const std::vector<ContactPairs*>& views);
  /// Computes dt from the global stiffness arrays (filled by the batches' stiffness()).
  void update_timestep_();
  /// Ball-wall contacts; dt is the timestep of the contact increments (the last step's dt, see
  /// update_contacts_).
  void compute_wall_forces_(const UpdateContext& ctx, BatchEnergy& energy, double dt);
  /// Wall contact k: its force (cf_), stiffness, wall point and terms of the walls' sums.
  void wall_contact_force_(std::size_t k, double dt);
  /// The walls' forces and the wall contacts' energy terms, summed in contact order.
  void sum_wall_forces_(BatchEnergy& energy);
  /// The step's contact energies once the wall contacts are in (step_friction_, snapshot strain).
  void finish_contact_energy_(const BatchEnergy& total, bool snapshot);
  void gather_();
  /// Leapfrog with local damping; with gather = true it first sums each particle's contact forces
  /// (the same fixed order as gather_), fusing the two passes over the particles. With
  /// walls_pending_ (set by update_contacts_(false)) each block first computes the wall contacts
  /// of its particles, so the thread that owns a particle also computes its wall contacts.
  void integrate_(bool gather);
  void finish_step_();
  UpdateContext context_() const;
  // Checkpoint state (simulation_state.hpp, defined in simulation_state.cpp): particles, walls,
  // wall contacts, neighbour-search state, step, time, dt, energies and the last step's forces;
  // finish_load_state_ lays the contacts out again (as the straight run has them) once the batches
  // are loaded.
  void save_core_state_(StateArchive& archive) const;
  void load_core_state_(const StateArchive& archive);
  void finish_load_state_(const std::vector<ContactPairs*>& views, const StateArchive& archive);

  SimulationSettings settings_;
  ParticleStore particles_;
  WallSet walls_;
  PairRegistry registry_;
  std::vector<ContactPairs*> views_; ///< pairs of every batch, batch order (set by layout_)

  // global per-contact arrays: batches in order, then wall contacts
  std::vector<std::size_t> offsets_;
  std::size_t n_pair_contacts_ = 0;
  std::vector<double> cf_; ///< 4 per contact: fx, fy (on piece 2), m1, m2
  std::size_t n_total_contacts_ = 0;
  std::vector<double> ckn_, cks_, ckb_;
  // per-particle gather lists (CSR): entry = 2 * global contact + side (0 = piece 1, 1 = piece 2),
  // so that the moment of the entry is cf_[2 * entry + 2]
  // (layout_); a particle's piece-1 entries come before its piece-2 entries
  std::vector<std::uint32_t> gather_start_, gather_entry_;
  bool layout_dirty_ = true;

  // ball-wall contacts (SoA), rebuilt at neighbour rebuilds with history carried over
  struct WallContacts {
    std::vector<std::uint32_t> wall, i, id;
    std::vector<double> shear_force;
    std::vector<double> px, py, stiffness; ///< wall point and k_n + k_s of the last update
  } wall_;
  std::vector<double> wall_terms_; ///< per wall contact: radial force, work, strain, friction
  // Wall contacts by particle block of the particle pass (CSR over blocks, layout_): a wall
  // contact's force depends on its particle and the wall only, so the block that integrates the
  // particle computes it, on the thread whose cache holds the particle (computed apart, on either
  // thread, it took 15 us of a 210 us 2-thread step at 10,000 disks; docs/benchmarks.md).
  static constexpr std::size_t particle_block_ = 256; ///< particles per block of the particle pass
  std::vector<std::uint32_t> wall_block_start_, wall_block_entry_;
  bool walls_pending_ = false;  ///< step(): the wall contacts are computed in the particle pass
  BatchEnergy pending_energy_;  ///< the batches' energies until the wall contacts are added
  double pending_dt_ = 0.0;     ///< their increments' dt
  ThreadSplit integrate_split_; ///< block balance of the particle pass (scheduling only)
  /// Block balance of each batch's update; with BlockedBatch batches the first is that of their
  /// joint loop.
  std::vector<ThreadSplit> batch_split_;

  // neighbour search state
  std::vector<double> x_ref_, y_ref_, r_ref_;
  std::vector<double> wall_ref_; ///< per wall: |displacement| + |radius change| since rebuild
  double skin_ = 0.0;
  double max_disp2_ = 0.0; ///< largest squared displacement since the rebuild (integrate_)
  std::uint64_t radius_version_ref_ = 0; ///< particles' radius_version at the last rebuild
  /// needs_rebuild_'s largest radius growth since the rebuild, valid for radius version
  /// grow_version_ (a genesis relaxation steps thousands of times at one set of radii).
  mutable double grow_ = 0.0;
  mutable std::uint64_t grow_version_ = std::numeric_limits<std::uint64_t>::max();
  bool force_rebuild_ = true;
  std::size_t n_rebuilds_ = 0;
  /// The persistent batches are sorted after this step's pending erasures
  /// (Simulation::sort_persistent_contacts_): set by a particle re-sort and by install_contact
  /// (between steps too, so it is saved with the state).
  bool contact_sort_due_ = false;
  double cell_size_ = 0.0;

  double fallback_modulus_ = 0.0; ///< linear E*, bounds dt when no contact exists yet
  double time_ = 0.0, dt_ = 0.0;
  std::uint64_t step_ = 0;
  bool started_ = false;
  bool timestep_due_ = true;
  std::uint64_t last_timestep_update_ = 0;
  /// (timestep, density_scaling_timestep, safety_factor) of the last timestep update: changing one
  /// between steps forces an update at the next step (switching density scaling off used to run
  /// up to timestep_interval steps at the scaled dt with real masses, issue 9). Not valid before
  /// the first update (nor after loading a checkpoint: no spurious update).
  std::array<double, 3> timestep_settings_{};
  bool timestep_settings_valid_ = false;
  EnergyBudget energy_;
  std::vector<std::array<double, 5>> part_; ///< integration block sums (kept to avoid reallocation)
  double step_friction_ = 0.0;
  bool energy_snapshot_ = true; ///< this step evaluates the state energies (step(bool))
  struct VelocityMix {
    bool pending = false;
    double keep = 1.0, c = 0.0;
  } velocity_mix_; ///< defer_velocity_mix: applied in the next particle pass
};

static_assert(BlockedBatch<LinearBatch>); // every Simulation's first batch joins the joint loop

template <ContactBatch... Extra> class Simulation : public SimulationCore {
public:
  using Batches = std::tuple<LinearBatch, Extra...>;
  static constexpr std::size_t n_batches = 1 + sizeof...(Extra);
  using Hook = std::function<void(Simulation&)>;
  /// Returns the batch index for a pair that first appears in the Verlet list (0 = linear).
  using NewPairPolicy = std::function<std::uint32_t(const NewPair&, const ParticleStore&)>;

  explicit Simulation(SimulationSettings settings = {}) : SimulationCore(settings) {}

  /// Index of batch type B in the list (LinearBatch = 0).
  template <class B> static constexpr std::uint32_t batch_index() {
    return index_of_<B, LinearBatch, Extra...>();
  }
  template <class B> B& batch() { return std::get<B>(batches_); }
  template <class B> const B& batch() const { return std::get<B>(batches_); }
  LinearBatch& linear() { return std::get<0>(batches_); }
  const LinearBatch& linear() const { return std::get<0>(batches_); }
  /// The linear model used for new ball-ball contacts (same as linear().model).
  LinearModel& linear_model() { return linear().model; }

  void set_new_pair_policy(NewPairPolicy policy) { policy_ = std::move(policy); }
  void add_pre_step_hook(Hook h) { pre_hooks_.push_back(std::move(h)); }
  void add_post_step_hook(Hook h) { post_hooks_.push_back(std::move(h)); }

  /// Puts the pair (id_a, id_b) into batch B (removing it from the batch that held it) and returns
  /// its slot in B, where the caller sets its per-contact state. Throws std::invalid_argument for
  /// equal or unknown ids.
  template <class B> std::uint32_t install_contact(std::uint32_t id_a, std::uint32_t id_b) {
    const std::uint32_t n = static_cast<std::uint32_t>(particles_.size());
    if (id_a == id_b || id_a >= n || id_b >= n)
      throw std::invalid_argument("install_contact: invalid particle ids " + std::to_string(id_a) +
                                  ", " + std::to_string(id_b));
    const PairKey key = make_pair_key(id_a, id_b);
    if (const PairSlot* old = registry_.find(key)) {
      ContactPairs& op = *pair_views_()[old->batch];
      op.erase_flag[old->slot] = 1;
      op.any_erase = true;
    }
    NewPair np = new_pair_(key);
    B& b = batch<B>();
    b.add_contact(np, particles_);
    const auto slot = static_cast<std::uint32_t>(b.pairs.size() - 1);
    registry_.set(key, PairSlot{batch_index<B>(), slot});
    layout_dirty_ = true;
    timestep_due_ = true;
    // The installations add contacts in stable-id order, which is scattered in storage order, and
    // a run that installs bonds mid-way (the tunnel) may not re-sort its particles for a long
    // time: the next step sorts the persistent batches (sort_persistent_contacts_).
    if constexpr (batch_index<B>() != 0)
      contact_sort_due_ = true;
    return slot;
  }

  /// One leapfrog step (see the top of this file). energy_snapshot = false skips the state
  /// energies (EnergyBudget::kinetic, strain keep their last values; see EnergyBudget).
  void step(bool energy_snapshot = true) {
    energy_snapshot_ = energy_snapshot;
    if (velocity_mix_.pending &&
        (!pre_hooks_.empty() || !velocity_mix_can_wait_(contact_pass_reads_velocities_())))
      apply_velocity_mix();
    for (auto& h : pre_hooks_)
      h(*this);
    update_contacts_(false); // wall contacts: in the particle pass
    integrate_(true);        // gathers each particle's contact forces, then advances it
    apply_erasures_();
    finish_step_();
    for (auto& h : post_hooks_)
      h(*this);
  }

  /// The force half of a step: neighbour rebuild if needed, timestep update if due, every batch's
  /// update and the wall contacts, then the per-particle gather (particles().fx ...). Positions and
  /// velocities are not advanced, but contact history is (shear increments use v dt), so call it
  /// once per state: step() calls it; tests call it alone to evaluate forces of a given state.
  void compute_forces() {
    update_contacts_();
    gather_();
  }

  /// n_steps leapfrog steps; the state energies are evaluated on the last one only.
  void run(std::uint64_t n_steps) {
    for (std::uint64_t s = 0; s < n_steps; ++s)
      step(s + 1 == n_steps);
  }

  /// Writes the complete state (simulation_state.hpp) into `archive`, between steps.
  void save_state(StateArchive& archive) const {
    save_core_state_(archive);
    std::string keywords;
    for_each_batch_([&](auto I, const auto& b) {
      b.save_state(batch_prefix_(decltype(I)::value, b.keyword), archive);
      keywords += std::string(b.keyword) + "\n";
    });
    archive.put_text("batch/keywords", keywords);
  }

  /// Replaces the state by that of `archive` (written by save_state of a simulation of the same
  /// batch list, built from the same case: model parameters, settings and the new-pair policy are
  /// this simulation's). The next step() then continues the saved run bitwise. Throws StateError
  /// naming the entry for a missing, mistyped or inconsistent entry or another batch list.
  void load_state(const StateArchive& archive) {
    std::string keywords;
    for_each_batch_([&](auto, const auto& b) { keywords += std::string(b.keyword) + "\n"; });
    if (archive.text("batch/keywords") != keywords)
      throw StateError("state archive: batch list '" + archive.text("batch/keywords") +
                       "' differs from this simulation's '" + keywords + "'");
    load_core_state_(archive);
    const std::size_t n = particles_.size();
    for_each_batch_([&](auto I, auto& b) {
      b.load_state(batch_prefix_(decltype(I)::value, b.keyword), archive, n);
    });
    // The registry is a lookup table: rebuilt from the batches (a pair flagged for erasure has
    // been re-installed elsewhere, see install_contact).
    registry_.clear();
    for_each_batch_([&](auto I, const auto& b) {
      for (std::size_t k = 0; k < b.pairs.size(); ++k)
        if (!b.pairs.erase_flag[k])
          registry_.set(b.pairs.key(k),
                        PairSlot{std::uint32_t(decltype(I)::value), std::uint32_t(k)});
    });
    finish_load_state_(pair_views_(), archive);
  }

  /// Reorders particle storage (new slot k holds old slot new_to_old[k]) and refreshes every
  /// batch's cached storage indices; contact history is keyed by stable ids and is unaffected.
  void permute_particles(const std::vector<std::uint32_t>& new_to_old) {
    particles_.apply_permutation(new_to_old);
    for_each_batch_([&](auto, auto& b) { refresh_indices_(b.pairs); });
    force_rebuild_ = true;
    layout_dirty_ = true;
  }

  /// Forces a neighbour rebuild now (normally automatic).
  void rebuild_neighbours() {
    if (!started_)
      prepare_first_step_();
    rebuild_neighbours_();
    if (contact_sort_due_)
      sort_persistent_contacts_();
    layout_(pair_views_());
  }

private:
  /// Whether this step's contact pass reads particle velocities (shear and bend increments): the
  /// bonded batches always do, the linear batch unless it takes its frictionless pass.
  bool contact_pass_reads_velocities_() const {
    if constexpr (sizeof...(Extra) > 0)
      return true;
    else
      return linear().reads_velocities(context_());
  }

  void update_contacts_(bool with_walls = true) {
    if (!started_) {
      linear().model.validate("linear");
      prepare_first_step_();
    }
    if (needs_rebuild_())
      rebuild_neighbours_();
    apply_erasures_(); // from installations
    if (contact_sort_due_)
      sort_persistent_contacts_();
    if (layout_dirty_)
      layout_(pair_views_());
    // The contact increments are v(t - dt/2) times the dt that took the positions from t - dt to
    // t, i.e. the last step's dt, not the one about to be used: with the new dt, every timestep
    // change (an automatic update, switching density scaling on) shifted the shear springs and
    // bend rotations away from the positions, so the static equilibrium depended on the dt
    // history (issue 9 hard case 4). Before the first step there is no last step.
    const double dt_last = dt_;
    if (timestep_settings_changed_())
      timestep_due_ = true;
    if (timestep_due_) {
      fallback_modulus_ = linear().model.effective_modulus;
      collect_stiffness_();
      update_timestep_();
    }
    const double dt_inc = dt_last > 0.0 ? dt_last : dt_;
    UpdateContext ctx = context_();
    BatchEnergy total;
    batch_split_.resize(n_batches);
    if constexpr ((BlockedBatch<Extra> && ...)) {
      // Every batch's blocks in one parallel loop on one measured split (BlockedBatch): one
      // fork and barrier per step for all batches. The blocks, and the combination of each
      // batch's blocks in block order and batch order, are those of the batches' own update():
      // the same forces, breaks, crack log order and energies.
      std::array<std::size_t, n_batches> n_blocks{};
      for_each_batch_([&](auto I, auto& b) {
        constexpr std::size_t i = decltype(I)::value;
        ForceSpan out{cf_.data() + 4 * offsets_[i], b.pairs.size()};
        n_blocks[i] = b.begin_update(particles_, dt_inc, ctx, out);
      });
      for_each_block_of_groups(n_blocks, ctx.n_threads, &batch_split_[0],
                               [&](std::size_t g, std::size_t k) {
                                 for_each_batch_([&](auto I, auto& b) {
                                   if (decltype(I)::value == g)
                                     b.update_block(k);
                                 });
                               });
      for_each_batch_([&](auto, auto& b) {
        BatchEnergy e;
        b.end_update(ctx, e);
        total.strain += e.strain;
        total.friction += e.friction;
      });
    } else {
      for_each_batch_([&](auto I, auto& b) {
        const std::size_t off = offsets_[decltype(I)::value];
        ForceSpan out{cf_.data() + 4 * off, b.pairs.size()};
        BatchEnergy e;
        ctx.split = &batch_split_[decltype(I)::value];
        b.update(particles_, dt_inc, ctx, out, e);
        total.strain += e.strain;
        total.friction += e.friction;
      });
    }
    if (with_walls) {
      compute_wall_forces_(ctx, total, dt_inc);
      finish_contact_energy_(total, ctx.energy_snapshot);
      return;
    }
    walls_pending_ = true;
    pending_energy_ = total;
    pending_dt_ = dt_inc;
  }

  template <class B, class First, class... Rest> static constexpr std::uint32_t index_of_() {
    if constexpr (std::is_same_v<B, First>)
      return 0;
    else
      return 1 + index_of_<B, Rest...>();
  }

  template <class F> void for_each_batch_(F&& f) {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (f(std::integral_constant<std::size_t, I>{}, std::get<I>(batches_)), ...);
    }
    (std::make_index_sequence<n_batches>{});
  }
  template <class F> void for_each_batch_(F&& f) const {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (f(std::integral_constant<std::size_t, I>{}, std::get<I>(batches_)), ...);
    }
    (std::make_index_sequence<n_batches>{});
  }
  static std::string batch_prefix_(std::size_t index, std::string_view keyword) {
    return "batch/" + std::to_string(index) + "_" + std::string(keyword) + "/";
  }

  std::vector<ContactPairs*> pair_views_() {
    std::vector<ContactPairs*> v;
    v.reserve(n_batches);
    for_each_batch_([&](auto, auto& b) { v.push_back(&b.pairs); });
    return v;
  }

  NewPair new_pair_(PairKey key) const {
    NewPair np{};
    np.id1 = pair_key_lo(key);
    np.id2 = pair_key_hi(key);
    np.i1 = particles_.index_of(np.id1);
    np.i2 = particles_.index_of(np.id2);
    const double dx = particles_.x[np.i2] - particles_.x[np.i1];
    const double dy = particles_.y[np.i2] - particles_.y[np.i1];
    np.gap = std::sqrt(dx * dx + dy * dy) - particles_.radius[np.i1] - particles_.radius[np.i2];
    return np;
  }

  void collect_stiffness_() {
    const std::size_t total = n_total_contacts_;
    for (auto* v : {&ckn_, &cks_, &ckb_})
      v->assign(total, 0.0);
    for_each_batch_([&](auto I, auto& b) {
      const std::size_t off = offsets_[decltype(I)::value];
      b.stiffness(particles_, StiffnessSpan{ckn_.data() + off, cks_.data() + off, ckb_.data() + off,
                                            b.pairs.size()});
    });
  }

  // Puts the contacts of every batch but the linear one (which the rebuild re-makes in the
  // particles' order) in the storage order of their particles, by (min, max) of (i1, i2), after
  // every particle re-sort and installation (install_contact), once the erasures pending from
  // installations are applied (installing the smooth joints erases the flat joints they replace,
  // and the compaction moves the last contacts into the holes). A batch keeps its contacts in
  // installation order otherwise, and the installation runs in stable-id order, which the Morton
  // re-sort scatters: a contiguous half of a 50 mm disc's flat joints then touched the other
  // thread's particles for half of its references (docs/benchmarks.md, session 12), so each step
  // moved those cache lines between the cores. The gather sums follow the contact order (layout_),
  // so the order is a function of the state alone: deterministic, for any thread count. A batch
  // with erasures still pending (only through the public rebuild_neighbours()) waits for the next
  // re-sort (keep_only clears flags).
  void sort_persistent_contacts_() {
    contact_sort_due_ = false;
    for_each_batch_([&](auto I, auto& b) {
      constexpr std::uint32_t bi = decltype(I)::value;
      if constexpr (bi != 0) {
        ContactPairs& p = b.pairs;
        if (p.any_erase)
          return;
        auto key = [&p](std::uint32_t c) {
          const std::uint32_t a = p.i1[c], d = p.i2[c];
          return (std::uint64_t(std::min(a, d)) << 32) | std::max(a, d);
        };
        std::vector<std::uint32_t> order(p.size());
        for (std::size_t c = 0; c < order.size(); ++c)
          order[c] = std::uint32_t(c);
        // Keys are unique (one contact per pair), so the order is total.
        auto before = [&](std::uint32_t x, std::uint32_t y) { return key(x) < key(y); };
        if (std::is_sorted(order.begin(), order.end(), before))
          return;
        std::sort(order.begin(), order.end(), before);
        b.keep_only(std::span<const std::uint32_t>(order));
        for (std::size_t k = 0; k < p.size(); ++k)
          registry_.set(p.key(k), PairSlot{bi, std::uint32_t(k)});
        layout_dirty_ = true;
      }
    });
  }

  // Deletes flagged contacts of every batch: each erased slot is filled by the last contact
  // (keep[k] >= k, so the keep_only helpers copy in place), and the registry follows the moves.
  void apply_erasures_() {
    for_each_batch_([&](auto I, auto& b) {
      constexpr std::uint32_t bi = decltype(I)::value;
      ContactPairs& p = b.pairs;
      if (!p.any_erase)
        return;
      auto forget = [&](std::size_t k) {
        // keep the registry entry if the pair was re-installed in another batch
        const PairKey key = p.key(k);
        if (const PairSlot* s = registry_.find(key); s && s->batch == bi && s->slot == k)
          registry_.erase(key);
      };
      std::vector<std::uint32_t> keep, moved;
      keep.reserve(p.size());
      std::size_t lo = 0, hi = p.size(); // invariant: keep.size() == lo
      while (lo < hi) {
        if (!p.erase_flag[lo]) {
          keep.push_back(static_cast<std::uint32_t>(lo++));
          continue;
        }
        forget(lo);
        --hi;
        while (hi > lo && p.erase_flag[hi])
          forget(hi--);
        if (hi == lo)
          break;
        keep.push_back(static_cast<std::uint32_t>(hi)); // the last live contact fills slot lo
        moved.push_back(static_cast<std::uint32_t>(lo++));
      }
      b.keep_only(std::span<const std::uint32_t>(keep));
      for (std::uint32_t k : moved)
        registry_.set(p.key(k), PairSlot{bi, k});
      layout_dirty_ = true;
    });
  }

  void rebuild_neighbours_() {
    if (resort_due_()) {
      if (resort_particles_())
        for_each_batch_([&](auto, auto& b) { refresh_indices_(b.pairs); });
      contact_sort_due_ = true; // after the erasures pending from installations (update_contacts_)
    }
    std::vector<CandidatePair> cand;
    find_candidate_pairs_(cand);
    LinearBatch& lin = linear();
    ContactPairs new_pairs;
    std::vector<double> new_shear;
    new_pairs.id1.reserve(cand.size());
    new_shear.reserve(cand.size());
    // The registry's linear entries are updated in place: a kept pair's entry gets its new slot,
    // a new pair an entry, and only the old pairs no candidate kept are erased afterwards (most
    // pairs persist from one rebuild to the next).
    std::vector<std::uint8_t> kept(lin.pairs.size(), 0);
    for (const CandidatePair& c : cand) {
      const std::uint32_t id1 = particles_.id[c.i1], id2 = particles_.id[c.i2];
      const PairKey key = make_pair_key(id1, id2);
      PairSlot* s = registry_.find(key);
      if (s && s->batch != 0)
        continue; // held by another batch, persists there
      const auto new_slot = static_cast<std::uint32_t>(new_pairs.size());
      double fs = 0.0;
      if (s) {
        fs = lin.shear_force[s->slot];
        kept[s->slot] = 1;
        s->slot = new_slot;
      } else if (policy_) {
        const NewPair np{id1, id2, c.i1, c.i2, c.gap};
        const std::uint32_t target = policy_(np, particles_);
        if (target >= n_batches)
          throw std::out_of_range("new-pair policy returned batch " + std::to_string(target) +
                                  " of " + std::to_string(n_batches));
        if (target != 0) {
          for_each_batch_([&](auto I, auto& b) {
            constexpr std::uint32_t bi = decltype(I)::value;
            if constexpr (bi != 0) {
              if (bi == target) {
                b.add_contact(np, particles_);
                registry_.set(key, PairSlot{bi, static_cast<std::uint32_t>(b.pairs.size() - 1)});
              }
            }
          });
          continue;
        }
      }
      if (!s)
        registry_.set(key, PairSlot{0, new_slot});
      new_pairs.push_back(id1, id2, c.i1, c.i2);
      new_shear.push_back(fs);
    }
    for (std::size_t k = 0; k < kept.size(); ++k) {
      if (kept[k])
        continue;
      const PairKey key = lin.pairs.key(k);
      if (const PairSlot* s = registry_.find(key); s && s->batch == 0 && s->slot == k)
        registry_.erase(key);
    }
    lin.pairs = std::move(new_pairs);
    lin.shear_force = std::move(new_shear);
    rebuild_wall_contacts_();
    finish_rebuild_();
    layout_dirty_ = true;
    timestep_due_ = true;
  }

  Batches batches_;
  NewPairPolicy policy_;
  std::vector<Hook> pre_hooks_, post_hooks_;
};

/// The linear-only simulation.
using LinearSimulation = Simulation<>;

} // namespace stratum::dem
