#pragma once
// Loading a bonded specimen between two rigid platens: the part shared by the Brazilian disc
// (spec dem.md §7.1–7.3) and the uniaxial test (§8). Both platens are segment walls that move
// toward each other at a velocity ramped from 0 to v over `ramp_travel` (§1.6: no start-up stress
// wave); the force is F = ½(F_top + F_bot) and its moving average (PeakTracker) gives the peak; the
// run stops at f_stop·F_peak after the peak or at a travel limit. Quasi-static checks of §1.6 are
// measured on the pre-peak branch above half the peak (platen force balance, unbalanced-force
// ratio, kinetic/strain energy) and turned into warnings. In-memory state captures at 0.5 F_peak
// (pre-peak), at the peak and at the stop are kept for the VTK snapshots, because the peak is known
// only afterwards.
#include "case_file.hpp"
#include "checkpoint_state.hpp"
#include "dem_vtk.hpp"
#include "progress.hpp"

#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/crack_log.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace stratum::driver {

/// Loading and monitoring parameters (case table [loading] and [monitor]).
struct PlatenLoading {
  double platen_velocity = 0.05; ///< speed of each platen after the ramp [m/s] (spec §7.2)
  bool adaptive_speed = false;   ///< loading.platen_speed_control = "adaptive" (platen_test_speed)
  double platen_velocity_max = 0.5; ///< adaptive: highest speed before the first crack [m/s]
  double ramp_travel = 2e-6;        ///< travel of each platen during the velocity ramp [m] (§1.6)
  double platen_modulus = 30e9;     ///< E* of the frictionless platen contacts [Pa] (§2.3)
  double platen_friction = 0.0;     ///< platen friction coefficient (spec §2.3, §8: frictionless)
  double f_stop = 0.7;              ///< stop at f_stop·F_peak after the peak (spec §7.3)
  double max_travel = 1e-3;         ///< stop when the platens have closed this much in total [m]
  int filter_window = 200;          ///< moving-average window of the force [steps] (spec §7.3)
  int stop_confirm_steps = 1000;    ///< the filtered force must stay below f_stop·F_peak this long
  double stop_confirm_travel = 0.0; ///< ... and over this much platen closure [m]
  int sample_interval = 20;         ///< steps between rows of load_curve.csv / history.csv
  std::int64_t max_steps = 2'000'000;
  bool track_energy = true; ///< kinetic/strain energy monitoring (costs a little)
  /// DEM timestep safety factor S of the loading (run.timestep_safety; dem.md §1.4). Default
  /// YADE's dt = √2·0.8·sqrt(m/K), S = 1.13 (PFC's 0.8 drops the √2 of the two-mass bound).
  /// Measured (docs/cases.md): four 50 mm discs gave σ_t within 0.5 % of S = 0.8 in 29 % fewer
  /// steps. The genesis keeps its own 0.8, so both factors load the same packing.
  double timestep_safety = 1.13;
  double balance_tolerance = 0.02; ///< |F_top − F_bot|/F before the peak (spec §1.6 check 1)
  double ratio_tolerance = 1e-2;   ///< mean unbalanced-force ratio (spec §1.6 check 2)
  double kinetic_tolerance = 0.05; ///< kinetic/strain energy (spec §1.6 check 3: "≪")
};

/// Reads the case tables [loading] and [monitor] and run.timestep_safety (the keys are the
/// PlatenLoading fields; the Brazilian and uniaxial tests share them). `defaults` gives each key's
/// default; the default of loading.stop_confirm_steps is 5 filter windows, that of
/// loading.platen_velocity_max 10 platen_velocity. platen_friction is not a case key.
PlatenLoading read_platen_loading(Case& c, const PlatenLoading& defaults);

/// One row of the load curve.
struct LoadSample {
  std::int64_t step = 0;
  double time = 0.0, travel = 0.0; ///< [s], total platen closure [m]
  double force_top = 0.0, force_bottom = 0.0, force_filtered = 0.0; ///< [N/m], compression > 0
  double force_top_filtered = 0.0, force_bottom_filtered = 0.0;     ///< moving averages [N/m]
  double unbalanced_ratio = 0.0, kinetic = 0.0, strain = 0.0;       ///< [-], [J/m], [J/m]
  double lateral = 0.0; ///< optional per-test extra (UCS: lateral strain) [-]
  std::size_t n_cracks = 0;
};

/// A copy of the state worth a VTK snapshot.
struct StateCapture {
  bool valid = false;
  double force = 0.0, travel = 0.0, time = 0.0;
  std::int64_t step = 0;
  dem::ParticleStore particles;
  ContactSnapshot contacts;
  dem::WallSet walls;
  std::size_t n_cracks = 0;
  dem::Stress2D centre_stress; ///< stress in the measurement circle (compression positive) [Pa]
};

/// Quasi-static error measures on the pre-peak branch with F ≥ ½ F_peak (spec §1.6); the force
/// balance compares the moving averages of the two platen forces.
struct QuasiStaticMeasures {
  double force_balance_error_max = 0.0; ///< max |F_top − F_bot| / ½(F_top + F_bot)
  double unbalanced_ratio_mean = 0.0;   ///< mean Σ|F_i|/Σ|F_c|
  double kinetic_to_strain_max = 0.0;   ///< max kinetic / strain energy (0 without energy)
  std::vector<std::string> warnings;
};

struct PlatenTestResult {
  std::vector<LoadSample> curve;
  double peak_force = 0.0;  ///< filtered peak [N/m]
  double peak_travel = 0.0; ///< total platen closure at the peak [m]
  std::int64_t steps = 0;
  /// "f_stop", "max_travel", "max_steps", "interrupted". With checkpoints enabled an interrupted
  /// run has written its checkpoint and holds no results (only steps, wall_s, checkpoint_step).
  std::string stop_reason;
  std::int64_t checkpoint_step = -1; ///< loading step of the last checkpoint written (-1: none)
  std::int64_t resumed_at_step = -1; ///< loading step the run continued from (-1: a fresh start)
  double platen_velocity_peak = 0.0; ///< highest platen speed used [m/s]
  /// Adaptive speed: closure at which the speed returned to platen_velocity for good (-1: never).
  double quasi_static_from_travel = -1.0;
  QuasiStaticMeasures quasi_static;
  StateCapture half_peak, at_peak, at_stop;
  ReferencePositions reference;
  double wall_s = 0.0;
};

/// Extra per-sample quantity (e.g. the UCS lateral strain) from the current state.
using SampleExtra = std::function<double(const dem::RockSimulation&)>;

/// Adds the two platens (segments of half-length `half_width` about x = cx, touching the highest
/// and lowest particle) and loads the specimen (see the top of this file). `stress_region` is
/// measured at every capture. `progress` (may be null) is called every ~1000 steps with the sample.
///
/// Checkpoints (checkpoint_state.hpp, when `checkpoint.enabled`): at the start of a loading step,
/// every checkpoint.interval_s wall seconds and on SIGINT/SIGTERM, the simulation, the crack log
/// and the loop state (moving averages, samples, captures, counters) go to checkpoint.file; an
/// interrupt then returns at once with stop_reason "interrupted". With checkpoint.restart and an
/// existing file, `sim` (built from the same case) and `log` are replaced by the checkpoint's
/// state and the loading continues bitwise as the uninterrupted run would have; a checkpoint of
/// another specimen or case (unless allowed) or a damaged one throws Hdf5Error naming the file.
PlatenTestResult run_platen_test(dem::RockSimulation& sim, dem::CrackLog& log,
                                 const PlatenLoading& loading, double cx, double half_width,
                                 const dem::StressRegion& stress_region, const SampleExtra& extra,
                                 const std::function<void(const LoadSample&)>& progress,
                                 const SpecimenCheckpoint& checkpoint = {},
                                 const std::function<int()>& dem_threads_now = {});

/// What results.h5 records about the run besides the results (its /meta group).
struct ResultsMeta {
  std::string resolved_case; ///< the case with every default filled in
  std::uint64_t seed = 0;    ///< the specimen's packing seed
};

/// Writes load_curve.csv, history.csv, cracks.csv, results.h5 (histories and the final state with
/// units, docs/output.md) and (with vtk) particles/contacts/cracks/walls .vtp + .pvd of the three
/// captures into dir. `crack_length` is the crack segment length [m].
void write_platen_outputs(const std::filesystem::path& dir, const PlatenTestResult& r,
                          const dem::CrackLog& log, bool vtk, double crack_length,
                          const ResultsMeta& meta = {});

} // namespace stratum::driver
