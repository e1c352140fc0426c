#pragma once
// Checkpoint and restart of the tunnel scenario (issue 7 "Checkpoints"; scenario_tunnel.cpp).
//
// The file DIR/tunnel/checkpoint.h5 (index DIR/checkpoint.h5, checkpoint_state.hpp) holds, at the
// start of a cycle of any stage after the genesis:
//   state/     the DEM simulation (stratum/dem/simulation_state.hpp): particles, contacts with
//              their history and bond states, walls (the interface segments with their geometry
//              and end-point velocities), wall contacts, neighbour search, step, time, dt;
//   cracks/    the crack log;
//   packing/   the packing the run started from (the genesis is not run again: the restarted run
//              builds its simulation from it, exactly as the straight run did, and then loads
//              state/);
//   servo/     the BoxServo (coupling_state.hpp) or, for the ring region, the RingServo;
//   grid/      from the coupled stages on: the grid (stratum/continuum/grid_state.hpp);
//   coupling/  from the coupled stages on: the coupled system (coupling_state.hpp);
//   tunnel/    the scenario's stage ("phase") and every loop counter, window and record the later
//              stages and summary.json read (registered with TunnelCheckpoint::track): the
//              installation and bond-hold step counts, the installation cracks and stress error,
//              the box the grid was built on, the equilibrium cycles, the excavation's core
//              particles, relaxation forces and reference positions, the crack-window counters,
//              the VTK snapshot count and the wall time so far.
// There is no random-number state to store: the genesis is the only random stage.
// Written every output.checkpoint_interval wall seconds and on SIGINT/SIGTERM (the run then stops
// with the resume message), removed when summary.json is written.
//
// Stages are resumed where the checkpoint was taken: the scenario runs its one-shot set-up code
// (bond installation, grid construction, excavation) only for stages the checkpoint had not
// reached, and the registered variables are restored when they are registered, so each stage's
// loop continues with exactly the values of the straight run.
#include "checkpoint_state.hpp"

#include "stratum/continuum/continuum_model.hpp"
#include "stratum/coupling/box_servo.hpp"
#include "stratum/coupling/coupled_system.hpp"
#include "stratum/coupling/ring_servo.hpp"
#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/crack_log.hpp"
#include "stratum/dem/genesis.hpp"
#include "stratum/dem/simulation_state.hpp"

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace stratum::driver {

/// The stages of the tunnel run that hold a checkpoint point (spec continuum_coupling.md §5.1).
enum class TunnelPhase : std::int64_t {
  installation = 0,        ///< servo box loading to the in-situ stress
  bond_hold = 1,           ///< bonds installed at the in-situ stress, servo holding
  coupled_equilibrium = 2, ///< grid built, coupled cycling to equilibrium
  excavation = 3,          ///< core removed, relaxation and cycling to the final equilibrium
};
const char* tunnel_phase_name(TunnelPhase p);

namespace tunnel_detail {
// Archive mapping of the registered variables (tunnel_checkpoint.cpp).
void put(dem::StateArchive& a, const std::string& n, bool v);
void put(dem::StateArchive& a, const std::string& n, double v);
void put(dem::StateArchive& a, const std::string& n, const std::string& v);
void put(dem::StateArchive& a, const std::string& n, const std::vector<double>& v);
void put(dem::StateArchive& a, const std::string& n, const std::vector<char>& v);
void put_integer(dem::StateArchive& a, const std::string& n, std::int64_t v);
void get(const dem::StateArchive& a, const std::string& n, bool& v);
void get(const dem::StateArchive& a, const std::string& n, double& v);
void get(const dem::StateArchive& a, const std::string& n, std::string& v);
void get(const dem::StateArchive& a, const std::string& n, std::vector<double>& v);
void get(const dem::StateArchive& a, const std::string& n, std::vector<char>& v);
std::int64_t get_integer(const dem::StateArchive& a, const std::string& n);

template <class T>
requires(std::is_integral_v<T> && !std::is_same_v<T, bool>) void put(dem::StateArchive& a,
                                                                     const std::string& n, T v) {
  put_integer(a, n, static_cast<std::int64_t>(v));
}
template <class T>
requires(std::is_integral_v<T> && !std::is_same_v<T, bool>) void get(const dem::StateArchive& a,
                                                                     const std::string& n, T& v) {
  const std::int64_t x = get_integer(a, n);
  if (x < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
      (x > 0 &&
       static_cast<std::uint64_t>(x) > static_cast<std::uint64_t>(std::numeric_limits<T>::max())))
    throw dem::StateError("'" + n + "' = " + std::to_string(x) + " is out of range");
  v = static_cast<T>(x);
}
template <class T, std::size_t N>
void put(dem::StateArchive& a, const std::string& n, const std::array<T, N>& v) {
  for (std::size_t k = 0; k < N; ++k)
    put(a, n + "/" + std::to_string(k), v[k]);
}
template <class T, std::size_t N>
void get(const dem::StateArchive& a, const std::string& n, std::array<T, N>& v) {
  for (std::size_t k = 0; k < N; ++k)
    get(a, n + "/" + std::to_string(k), v[k]);
}
} // namespace tunnel_detail

class TunnelCheckpoint {
public:
  /// `ck`: the run's checkpoint settings for the specimen "tunnel" (RunCheckpoint::for_specimen).
  /// With ck.restart and an existing ck.file, loads and checks it (Hdf5Error naming the file for a
  /// corrupt, foreign or mismatched checkpoint); without a file the run starts from the genesis.
  /// stop_at_step: tests, as RunOptions::stop_at_step.
  TunnelCheckpoint(SpecimenCheckpoint ck, std::int64_t stop_at_step);

  bool resumed() const { return loaded_.has_value(); }
  TunnelPhase phase() const { return phase_; }
  /// Moves on to stage p (never back: a resumed run passes the earlier stages' ends too).
  void advance(TunnelPhase p);
  /// DEM step and stage the run was resumed at (for the progress line).
  std::int64_t resumed_step() const { return resumed_step_; }

  /// The packing of a resumed run (in.genesis completed by the saved box size, particles and
  /// genesis report).
  dem::Packing packing(const dem::GenesisParameters& genesis) const;
  /// The packing the run started from, stored with every checkpoint.
  void set_packing(const dem::Packing& pk) { packing_ = &pk; }

  /// Registers a variable of the run under tunnel/<name>: saved with every later checkpoint, and
  /// restored now when the loaded checkpoint has it (it was registered before that checkpoint was
  /// written). Types: bool, integers, double, std::string, std::vector<double>, std::vector<char>,
  /// std::array of those. The variable must outlive this object.
  template <class T> void track(const std::string& name, T& value) {
    Tracked t;
    t.name = name;
    t.save = [&value](dem::StateArchive& a, const std::string& n) {
      tunnel_detail::put(a, n, value);
    };
    t.load = [&value](const dem::StateArchive& a, const std::string& n) {
      tunnel_detail::get(a, n, value);
    };
    add_(std::move(t));
  }

  /// The in-situ stress servo of the region: the square's BoxServo or the ring's RingServo (one
  /// of the two). Their states are stored under different names, so a checkpoint of one shape
  /// does not load into the other.
  struct Servo {
    coupling::BoxServo* box = nullptr;
    coupling::RingServo* ring = nullptr;
  };
  /// The simulation, its crack log and the servo (built exactly as the straight run built them);
  /// a resumed run loads their states here.
  void attach(dem::RockSimulation& sim, dem::CrackLog& log, Servo servo);
  /// The grid (built on the box of the straight run); loads its state when the checkpoint has one.
  void attach_grid(continuum::ContinuumModel& grid);
  /// The coupled system's state when the checkpoint has one (construct the CoupledSystem with it).
  const coupling::CouplingState* coupling_state() const;
  void attach_system(coupling::CoupledSystem& system);

  /// A checkpoint point: call at the start of a cycle, when every registered variable is that of
  /// the cycle about to run. Writes the checkpoint when it is due (every interval_s of wall time)
  /// or when the run must stop (SIGINT/SIGTERM or stop_at_step); returns true when it must stop.
  bool point();
  /// Wall seconds of the run before this (re)start.
  double wall_before() const { return wall_before_; }
  /// The run is complete (summary.json written): removes the checkpoint.
  void finish();

private:
  struct Tracked {
    std::string name;
    std::function<void(dem::StateArchive&, const std::string&)> save;
    std::function<void(const dem::StateArchive&, const std::string&)> load;
  };
  void add_(Tracked t);
  void write_();
  double wall_now_() const;
  template <class F> void restoring_(const char* what, F&& f) const;

  SpecimenCheckpoint ck_;
  std::int64_t stop_at_step_ = -1;
  std::optional<dem::StateArchive> loaded_; ///< the checkpoint's entries, prefix removed
  std::vector<std::string> saved_names_;    ///< tunnel/ names the loaded checkpoint registered
  std::optional<coupling::CouplingState> loaded_coupling_;
  TunnelPhase phase_ = TunnelPhase::installation;
  std::int64_t resumed_step_ = 0;
  std::vector<Tracked> tracked_;
  const dem::Packing* packing_ = nullptr;
  dem::RockSimulation* sim_ = nullptr;
  dem::CrackLog* log_ = nullptr;
  Servo servo_;
  continuum::ContinuumModel* grid_ = nullptr;
  coupling::CoupledSystem* system_ = nullptr;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double wall_before_ = 0.0, last_write_ = 0.0;
  std::uint64_t n_points_ = 0;
};

} // namespace stratum::driver
