// `stratum calibrate` stages, specimens and outputs (issue 8; spec dem.md §7, §8; paper [P] §5,
// Fig. 12, Tables 1, 4, 5). See calibration_stages.hpp for the sequence and docs/calibration.md for
// the targets file.
#include "calibration_stages.hpp"
#include "specimen_scheduler.hpp"

#include "atomic_file.hpp"
#include "json_writer.hpp"
#include "load_curve.hpp"
#include "progress.hpp"

#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/parameter_check.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

namespace stratum::driver {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kHalfPi = std::numbers::pi / 2;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (!(f >> a >> b >> c))
    return "n/a";
  return a + " " + b + " " + c;
}

// Only the speed and the stop level of the platens are case keys here; the other loading values
// are those of the ucs / brazilian scenarios (scenario_ucs.cpp, scenario_brazilian.cpp), so a
// calibration run equals a `stratum run` of those scenarios with the same specimen.
void read_loading(Case& c, const std::string& table, PlatenLoading& L, double default_f_stop,
                  bool& modulus_follows) {
  L.platen_velocity =
      c.quantity(table + ".platen_velocity", Dim::velocity, 0.05, Range::positive());
  L.f_stop = c.quantity(table + ".f_stop", Dim::dimensionless, default_f_stop,
                        Range{0.0, 1.0, true, true});
  modulus_follows = !c.has(table + ".platen_modulus");
  if (!modulus_follows)
    L.platen_modulus = c.quantity(table + ".platen_modulus", Dim::stress, {}, Range::positive());
}

std::vector<std::int64_t> read_seeds(Case& c, const std::string& key) {
  auto s = c.integer_list(key, std::vector<std::int64_t>{1}, 1, 1'000'000'000);
  if (s.empty())
    c.fail(key, "needs at least one seed");
  return s;
}

} // namespace

bool CalibrationParameters::operator<(const CalibrationParameters& o) const {
  return std::tie(fj_modulus, sj_stiffness, fj_strength, sj_tensile, sj_cohesion) <
         std::tie(o.fj_modulus, o.sj_stiffness, o.fj_strength, o.sj_tensile, o.sj_cohesion);
}

CalibrationParameters parameters_of(const RockDefinition& rock) {
  CalibrationParameters p;
  p.fj_modulus = rock.flat_joint.effective_modulus;
  p.sj_stiffness = rock.smooth_joint.normal_stiffness;
  p.fj_strength = rock.installation.tensile_strength_mean;
  p.sj_tensile = rock.smooth_joint.tensile_strength;
  p.sj_cohesion = rock.smooth_joint.cohesion;
  return p;
}

RockDefinition apply_parameters(const RockDefinition& start, const CalibrationParameters& p) {
  RockDefinition r = start;
  // [P] §5 sets E_c = Ē_c, k̄_n = k̄_s and σ̄_c = τ̄_c: scaling the partner with the same factor
  // keeps those equalities (and any other ratio the starting rock has); the sd stays proportional
  // to the mean (Table 5 lists m ± sd with sd/m ≈ 0.1–0.25).
  const double se = p.fj_modulus / start.flat_joint.effective_modulus;
  r.flat_joint.effective_modulus = p.fj_modulus;
  r.particle_contact.effective_modulus = start.particle_contact.effective_modulus * se;
  const double sk = p.sj_stiffness / start.smooth_joint.normal_stiffness;
  r.smooth_joint.normal_stiffness = p.sj_stiffness;
  r.smooth_joint.shear_stiffness = start.smooth_joint.shear_stiffness * sk;
  const double ss = p.fj_strength / start.installation.tensile_strength_mean;
  r.installation.tensile_strength_mean = p.fj_strength;
  r.installation.tensile_strength_sd = start.installation.tensile_strength_sd * ss;
  r.installation.cohesion_mean = start.installation.cohesion_mean * ss;
  r.installation.cohesion_sd = start.installation.cohesion_sd * ss;
  r.smooth_joint.tensile_strength = p.sj_tensile;
  r.smooth_joint.cohesion = p.sj_cohesion;
  return r;
}

CalibrationInputs read_calibration_inputs(Case& c) {
  CalibrationInputs in;
  in.targets_file = c.name();
  in.start = read_rock(c);
  in.calibrated_name = c.string("calibration.name", in.start.name + "_calibrated");

  // Targets.
  auto& t = in.targets;
  auto opt_stress = [&](const char* key) -> std::optional<double> {
    if (!c.has(key))
      return std::nullopt;
    return c.quantity(key, Dim::stress, std::nullopt, Range::positive());
  };
  t.e0 = opt_stress("targets.E0");
  t.e90 = opt_stress("targets.E90");
  t.sigma_t_90 = opt_stress("targets.sigma_t_90");
  if (c.has("targets.nfs.angles")) {
    t.nfs_angles = c.quantity_list("targets.nfs.angles", Dim::angle, std::nullopt,
                                   Range::closed(0.0, kHalfPi + 1e-12));
    const bool hs = c.has("targets.nfs.strengths"), hv = c.has("targets.nfs.values");
    if (hs == hv)
      c.fail("targets.nfs", "give exactly one of `strengths` (failure strengths per angle, e.g. "
                            "[P] Table 1) or `values` (NFS per angle)");
    if (t.nfs_angles.size() < 2)
      c.fail("targets.nfs.angles", "an NFS curve needs at least 2 angles");
    for (std::size_t i = 0; i < t.nfs_angles.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (std::abs(t.nfs_angles[i] - t.nfs_angles[j]) < 1e-9)
          c.fail("targets.nfs.angles",
                 "angle " + fmt("%.4g", t.nfs_angles[i] * kDeg) + " deg appears twice");
    if (hs) {
      t.nfs_strengths =
          c.quantity_list("targets.nfs.strengths", Dim::stress, std::nullopt, Range::positive());
      if (t.nfs_strengths.size() != t.nfs_angles.size())
        c.fail("targets.nfs.strengths", "needs one strength per angle of targets.nfs.angles");
      t.nfs = normalised_strength(t.nfs_strengths);
    } else {
      t.nfs = c.quantity_list("targets.nfs.values", Dim::dimensionless);
      if (t.nfs.size() != t.nfs_angles.size())
        c.fail("targets.nfs.values", "needs one NFS per angle of targets.nfs.angles");
      double mx = 0.0;
      for (double v : t.nfs) {
        if (!(v > 0.0))
          c.fail("targets.nfs.values",
                 "NFS " + fmt("%.4g", v) + " must be > 0 (a strength ratio, [P] Eq. 2)");
        // 1e-3: the tabulated NFS of a paper carry 2-3 digits.
        if (v > 1.0 + 1e-3)
          c.fail("targets.nfs.values",
                 "NFS " + fmt("%.4g", v) +
                     " > 1 cannot be met: NFS = sigma_beta / max sigma_beta ([P] Eq. 2) is at "
                     "most 1; the closest achievable is 1");
        mx = std::max(mx, v);
      }
      if (mx < 1.0 - 1e-3)
        c.fail("targets.nfs.values",
               "the largest NFS is " + fmt("%.4g", mx) +
                   ", but NFS = sigma_beta / max sigma_beta ([P] Eq. 2) is 1 at the strongest "
                   "angle, so this curve cannot be met; divide the values by " +
                   fmt("%.4g", mx));
    }
  }
  if (c.has("targets.nfs") && t.nfs_angles.empty())
    c.fail("targets.nfs.angles", "an NFS target needs its angles");
  // σ_t(90°) and a 90° strength of the NFS curve must agree: they are the same measurement.
  if (!t.nfs_strengths.empty()) {
    for (std::size_t i = 0; i < t.nfs_angles.size(); ++i)
      if (std::abs(t.nfs_angles[i] - kHalfPi) < 1e-6) {
        if (!t.sigma_t_90)
          t.sigma_t_90 = t.nfs_strengths[i];
        else if (std::abs(*t.sigma_t_90 / t.nfs_strengths[i] - 1.0) > 1e-6)
          c.fail("targets.sigma_t_90",
                 fmt("%.4g", *t.sigma_t_90 * 1e-6) + " MPa contradicts the 90 deg strength " +
                     fmt("%.4g", t.nfs_strengths[i] * 1e-6) +
                     " MPa of targets.nfs.strengths (both are sigma_t at beta = 90 deg); give one");
      }
  }
  if (!t.e0 && !t.e90 && !t.sigma_t_90 && t.nfs.empty())
    c.fail("targets", "no target: give at least one of E0, E90, sigma_t_90, nfs");

  // Tolerances (issue 8 defaults).
  in.tolerance.modulus =
      c.quantity("tolerance.modulus", Dim::dimensionless, 0.02, Range::left_open(0.0, 1.0));
  in.tolerance.strength =
      c.quantity("tolerance.strength", Dim::dimensionless, 0.02, Range::left_open(0.0, 1.0));
  in.tolerance.nfs_rms =
      c.quantity("tolerance.nfs_rms", Dim::dimensionless, 0.05, Range::left_open(0.0, 1.0));
  if (t.e0 && t.e90 && *t.e90 > *t.e0 * (1.0 + in.tolerance.modulus))
    c.fail("targets.E90",
           fmt("%.4g", *t.e90 * 1e-9) + " GPa > E0 = " + fmt("%.4g", *t.e0 * 1e-9) +
               " GPa cannot be met: at beta = 90 deg the weak planes add their compliance in "
               "series to the matrix ([P] §5, spec dem.md §10.9), so E90 <= E0 for joints weaker "
               "than the matrix; the closest achievable is E90 = E0");

  // Search budget.
  auto& s = in.search;
  std::vector<std::string> one_d;
  if (t.e0)
    one_d.emplace_back("E0");
  if (t.e90)
    one_d.emplace_back("E90");
  if (t.sigma_t_90)
    one_d.emplace_back("sigma_t_90");
  std::string names;
  for (const auto& n : one_d)
    names += (names.empty() ? "" : ", ") + n;
  s.max_runs = static_cast<int>(c.integer("search.max_runs", 8, 0, 1000));
  if (s.max_runs == 0 && !one_d.empty())
    c.fail("search.max_runs", "a budget of zero runs cannot meet the targets " + names +
                                  ": no run is made, so nothing is achieved; give at least 1");
  s.max_runs_nfs = static_cast<int>(c.integer("search.max_runs_nfs", 10, 0, 1000));
  if (!t.nfs.empty() && s.max_runs_nfs < 3)
    c.fail("search.max_runs_nfs",
           std::to_string(s.max_runs_nfs) +
               (s.max_runs_nfs == 0 ? ": a budget of zero runs cannot meet the target nfs (no "
                                      "run is made, so nothing is achieved)"
                                    : " cannot meet the target nfs") +
               "; the 2D search needs at least 3 runs (a point and two finite differences)");
  s.max_passes = static_cast<int>(c.integer("search.max_passes", 2, 1, 20));
  s.bound_factor =
      c.quantity("search.bound_factor", Dim::dimensionless, 20.0, Range::left_open(1.0, 1e6));
  s.stage_tolerance_factor = c.quantity("search.stage_tolerance_factor", Dim::dimensionless, 0.5,
                                        Range::left_open(0.0, 1.0));

  // Specimens: the packing keys are shared, sizes, seeds and loading per family.
  const double density = in.start.density;
  const double genesis_modulus =
      c.quantity("specimen.genesis_modulus", Dim::stress,
                 in.start.particle_contact.effective_modulus, Range::positive());
  in.joint_offset = c.quantity("specimen.joint_offset", Dim::length, 0.0);
  in.max_release_steps =
      static_cast<int>(c.integer("specimen.max_release_steps", 3000, 0, 10'000'000));
  auto& ug = in.uniaxial.genesis;
  ug.shape = dem::VesselShape::rectangle;
  in.uniaxial.genesis_keys = read_specimen_packing(c, ug, density, genesis_modulus);
  ug.width = c.quantity("uniaxial.width", Dim::length, 50e-3, Range::positive());
  ug.height = c.quantity("uniaxial.height", Dim::length, 100e-3, Range::positive());
  check_rectangle_fits(c, "uniaxial.width", "uniaxial.height", ug);
  in.uniaxial.seeds = read_seeds(c, "uniaxial.seeds");
  // Loading defaults of scenario_ucs.cpp.
  auto& ul = in.uniaxial.loading;
  ul.ramp_travel = 5e-6;
  ul.platen_friction = 0.0;
  ul.max_travel = 0.01 * ug.height;
  ul.stop_confirm_travel = 2.5e-4 * ug.height;
  ul.max_steps = 3'000'000;
  read_loading(c, "uniaxial", ul, 0.8, in.uniaxial.platen_modulus_follows_rock);

  auto& dg = in.disc.genesis;
  dg.shape = dem::VesselShape::circle;
  in.disc.genesis_keys = read_specimen_packing(c, dg, density, genesis_modulus);
  dg.diameter = c.quantity("brazilian.diameter", Dim::length, 50e-3, Range::positive());
  check_grains_fit(c, "brazilian.diameter", dg.diameter, dg, "the disc");
  in.disc.seeds = read_seeds(c, "brazilian.seeds");
  // Loading defaults of scenario_brazilian.cpp.
  auto& dl = in.disc.loading;
  dl.ramp_travel = 2e-6;
  dl.max_travel = 0.02 * dg.diameter;
  dl.stop_confirm_travel = 5e-4 * dg.diameter;
  dl.max_steps = 3'000'000;
  read_loading(c, "brazilian", dl, 0.7, in.disc.platen_modulus_follows_rock);
  const double mean_r = 0.5 * dg.min_radius * (1.0 + dg.radius_ratio);
  in.disc_stress_radius = 5.0 * mean_r;
  c.finish();
  for (auto* g : {&ug, &dg}) {
    try {
      g->validate();
    } catch (const dem::InvalidParameter& e) {
      c.fail("specimen", e.what());
    }
  }
  return in;
}

namespace {

// Thrown when SIGINT/SIGTERM arrives between (or during) runs.
struct Interrupted {};

enum Family { kUniaxial = 0, kDisc = 1 };

// One specimen test to make: family, angle, seed index, parameters.
struct Task {
  Family family;
  double beta;
  std::size_t seed_index;
  CalibrationParameters p;
};

// Runs f(0..n-1) on min(threads, n) OpenMP threads (dynamic: specimens differ in cost), like the
// scenarios' for_specimens.
template <class F> void parallel_tasks(std::size_t n, F&& f) {
  const int nt =
      static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(omp_get_max_threads()), n));
  std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, nt))
  for (std::size_t k = 0; k < n; ++k) {
    try {
      f(k);
    } catch (...) {
#pragma omp critical(stratum_calibration_error)
      if (!error)
        error = std::current_exception();
    }
  }
  if (error)
    std::rethrow_exception(error);
}

// Genesis once per seed and family; memoised specimen results per (family, β, seed, parameters).
class Evaluator {
public:
  Evaluator(const CalibrationInputs& in, bool quiet, const PackingCache& packing_cache)
      : in_(in), quiet_(quiet), packing_cache_(packing_cache) {}

  int n_specimen_tests() const { return n_tests_; }
  double genesis_wall_s() const { return genesis_wall_; }

  /// Runs every (request × seed) not yet measured, all in one parallel loop; returns the number of
  /// new specimen tests per request.
  std::vector<int> run(const std::vector<std::tuple<Family, double, CalibrationParameters>>& reqs) {
    std::vector<Task> tasks;
    std::vector<int> n_new(reqs.size(), 0);
    std::set<Key> planned;
    for (std::size_t r = 0; r < reqs.size(); ++r) {
      const auto& [fam, beta, p] = reqs[r];
      ensure_packings(fam);
      for (std::size_t s = 0; s < setup(fam).seeds.size(); ++s) {
        const Key k{fam, angle_key(beta), s, p};
        if (cache_.count(k) || planned.count(k))
          continue;
        planned.insert(k);
        tasks.push_back({fam, beta, s, p});
        ++n_new[r];
      }
    }
    // The specimen tests of one search step are independent: they go through the specimen
    // scheduler (issue 10), over the MPI ranks under mpirun and over the OpenMP threads of each
    // rank. Every rank gets every value (results_on_every_rank) and so takes the same next search
    // step; a value travels as %.17g text, which reads back to the same double.
    std::vector<double> values(tasks.size(), 0.0);
    SpecimenSchedule sched;
    sched.n_jobs = tasks.size();
    sched.results_on_every_rank = true;
    sched.run = [&](const SpecimenTask& t) -> std::optional<std::string> {
      const double v = test(tasks[t.index]);
      if (interrupt_requested())
        return std::nullopt;
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", v);
      return std::string(buf);
    };
    sched.label = [&](std::size_t k) {
      const Task& t = tasks[k];
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s beta = %.1f deg seed %lld",
                    t.family == kUniaxial ? "uniaxial" : "disc", t.beta * 180.0 / std::numbers::pi,
                    static_cast<long long>(setup(t.family).seeds[t.seed_index]));
      return std::string(buf);
    };
    const ScheduleOutcome outcome = run_specimens(sched);
    if (outcome.interrupted || interrupt_requested())
      throw Interrupted{};
    if (!outcome.failures.empty()) {
      const SpecimenFailure& f = outcome.failures.front();
      throw std::runtime_error("calibration specimen " + f.label + " (rank " +
                               std::to_string(f.rank) + ") failed: " + f.message);
    }
    for (std::size_t k = 0; k < tasks.size(); ++k)
      values[k] = std::strtod(outcome.results[k].value().c_str(), nullptr);
    for (std::size_t k = 0; k < tasks.size(); ++k)
      cache_[{tasks[k].family, angle_key(tasks[k].beta), tasks[k].seed_index, tasks[k].p}] =
          values[k];
    n_tests_ += static_cast<int>(tasks.size());
    return n_new;
  }

  /// Mean over the seeds of a measured value: E50 [Pa] (uniaxial) or σ_t [Pa] (disc).
  double value(Family fam, double beta, const CalibrationParameters& p) const {
    double s = 0.0;
    const auto& seeds = setup(fam).seeds;
    for (std::size_t i = 0; i < seeds.size(); ++i)
      s += cache_.at({fam, angle_key(beta), i, p});
    return s / static_cast<double>(seeds.size());
  }

private:
  using Key = std::tuple<int, long long, std::size_t, CalibrationParameters>;
  static long long angle_key(double beta) { return std::llround(beta * 1e9); }

  const SpecimenSetup& setup(Family f) const { return f == kUniaxial ? in_.uniaxial : in_.disc; }

  void ensure_packings(Family fam) {
    auto& packs = packings_[fam];
    const auto& st = setup(fam);
    if (!packs.empty())
      return;
    const auto t0 = std::chrono::steady_clock::now();
    packs.resize(st.seeds.size());
    parallel_tasks(st.seeds.size(), [&](std::size_t i) {
      dem::GenesisParameters g = st.genesis;
      g.seed = static_cast<std::uint64_t>(st.seeds[i]);
      g.n_threads = 1;
      CachedPacking cp = pack_specimen_cached(g, packing_cache_, st.genesis_keys);
      packs[i] = std::move(cp.packing);
      if (!quiet_) {
#pragma omp critical(stratum_log)
        std::cerr << "genesis " << (fam == kUniaxial ? "uniaxial" : "disc") << " seed "
                  << st.seeds[i] << ": " << (cp.from_cache ? "from the packing cache: " : "")
                  << packs[i].report.summary() << "\n";
      }
    });
    genesis_wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  // One specimen test, as the ucs / brazilian scenarios make it (same seeds and loading).
  double test(const Task& t) const {
    const auto& st = setup(t.family);
    const RockDefinition rock = apply_parameters(in_.start, t.p);
    const std::int64_t seed = st.seeds[t.seed_index];
    dem::RockSpecimenParameters rp;
    rp.particle_contact = rock.particle_contact;
    rp.flat_joint = rock.flat_joint;
    rp.installation = rock.installation;
    rp.installation.strength_seed = 1'000'003ULL * static_cast<std::uint64_t>(seed) + 2;
    rp.installation.slit_seed = 1'000'033ULL * static_cast<std::uint64_t>(seed) + 3;
    rp.smooth_joint = rock.smooth_joint;
    dem::JointSet js;
    js.angle = t.beta;
    js.spacing = rock.joint_spacing;
    js.offset = in_.joint_offset;
    js.origin_x = st.genesis.center_x;
    js.origin_y = st.genesis.center_y;
    rp.joint_sets.push_back(js);
    rp.n_threads = 1;
    rp.max_release_steps = in_.max_release_steps;
    const dem::Packing& pk = packings_[t.family][t.seed_index];
    dem::GenesisReport rep = pk.report;
    auto sim = dem::build_rock_specimen(pk, rp, rep);
    PlatenLoading L = st.loading;
    if (st.platen_modulus_follows_rock)
      L.platen_modulus = rock.particle_contact.effective_modulus;
    dem::CrackLog log;
    const auto& g = st.genesis;
    double value = 0.0;
    if (t.family == kUniaxial) {
      const auto& p = sim->particles();
      double xmin = 1e300, xmax = -1e300, ytop = -1e300, ybot = 1e300;
      for (std::size_t i = 0; i < p.size(); ++i) {
        xmin = std::min(xmin, p.x[i] - p.radius[i]);
        xmax = std::max(xmax, p.x[i] + p.radius[i]);
        ytop = std::max(ytop, p.y[i] + p.radius[i]);
        ybot = std::min(ybot, p.y[i] - p.radius[i]);
      }
      const double w0 = xmax - xmin, h0 = ytop - ybot;
      const auto region = dem::StressRegion::circle(g.center_x, g.center_y, 0.25 * g.width);
      const PlatenTestResult pr =
          run_platen_test(*sim, log, L, g.center_x, 0.75 * g.width, region, nullptr, nullptr);
      if (pr.stop_reason == "interrupted")
        return 0.0; // Evaluator::run throws Interrupted after the loop
      std::vector<double> strain, stress;
      for (const auto& s : pr.curve) {
        if (s.travel > pr.peak_travel)
          break;
        strain.push_back(s.travel / h0);
        stress.push_back(s.force_filtered / w0);
      }
      value = uniaxial_moduli(strain, stress).e50;
      log_line(t, "E50", value * 1e-9, "GPa", pr);
    } else {
      const auto region = dem::StressRegion::circle(g.center_x, g.center_y, in_.disc_stress_radius);
      const PlatenTestResult pr =
          run_platen_test(*sim, log, L, g.center_x, 0.6 * g.diameter, region, nullptr, nullptr);
      value = brazilian_strength(pr.peak_force, g.diameter);
      log_line(t, "sigma_t", value * 1e-6, "MPa", pr);
    }
    return value;
  }

  void log_line(const Task& t, const char* what, double v, const char* unit,
                const PlatenTestResult& pr) const {
    if (quiet_)
      return;
#pragma omp critical(stratum_log)
    std::fprintf(stderr,
                 "  %s beta = %4.1f deg, seed %lld: %s = %.4g %s (%lld steps, %.1f s, %s)\n",
                 t.family == kUniaxial ? "uniaxial" : "disc", t.beta * kDeg,
                 static_cast<long long>(setup(t.family).seeds[t.seed_index]), what, v, unit,
                 static_cast<long long>(pr.steps), pr.wall_s, pr.stop_reason.c_str());
  }

  const CalibrationInputs& in_;
  bool quiet_;
  std::vector<dem::Packing> packings_[2];
  std::map<Key, double> cache_;
  int n_tests_ = 0;
  double genesis_wall_ = 0.0;
  PackingCache packing_cache_;
};

// Display of a parameter: case key, SI → display scale, unit.
struct ParameterInfo {
  const char* key;
  double scale;
  const char* unit;
};
constexpr ParameterInfo kFjModulus{"flat_joint.effective_modulus", 1e9, "GPa"};
constexpr ParameterInfo kSjStiffness{"smooth_joint.normal_stiffness", 1e9, "GPa/m"};
constexpr ParameterInfo kFjStrength{"flat_joint.tensile_strength", 1e6, "MPa"};

// The calibration proper: stages, passes, checks.
class Calibration {
public:
  Calibration(const CalibrationInputs& in, bool quiet, const PackingCache& packing_cache)
      : in_(in), quiet_(quiet), ev_(in, quiet, packing_cache) {}

  CalibrationResult run(bool evaluate_only) {
    const auto t0 = std::chrono::steady_clock::now();
    res_.load_average_start = load_average();
    CalibrationParameters cur = parameters_of(in_.start);
    const auto& t = in_.targets;
    if (evaluate_only) {
      evaluate("evaluate", {cur});
      res_.n_passes = 0;
    } else {
      for (int pass = 1; pass <= in_.search.max_passes; ++pass) {
        pass_ = pass;
        res_.n_passes = pass;
        if (t.e0)
          cur = stage_e0(cur);
        if (t.e90)
          cur = stage_e90(cur);
        if (t.sigma_t_90)
          cur = stage_sigma(cur);
        if (!t.nfs.empty())
          cur = stage_nfs(cur);
        // Every target at the final parameters (memoised values cost nothing; the moduli are
        // re-measured when the strengths moved, E50 being a secant at half the peak).
        evaluate("check", {cur});
        if (all_met(cur))
          break;
        if (!quiet_ && pass < in_.search.max_passes)
          std::fprintf(stderr, "calibrate: pass %d left targets out of tolerance; another pass\n",
                       pass);
      }
    }
    finish(cur);
    res_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res_.genesis_wall_s = ev_.genesis_wall_s();
    res_.n_specimen_tests = ev_.n_specimen_tests();
    res_.load_average_end = load_average();
    return std::move(res_);
  }

private:
  // What a run of each stage measures: the uniaxial stages measure both moduli (two specimens in
  // parallel, and the coupling of the stages becomes visible), the Brazilian stages their angles.
  std::vector<std::tuple<Family, double, CalibrationParameters>>
  requests(const std::string& stage, const CalibrationParameters& p) const {
    std::vector<std::tuple<Family, double, CalibrationParameters>> r;
    const auto& t = in_.targets;
    const bool ucs = stage == "E0" || stage == "E90" || stage == "check" || stage == "evaluate";
    if (ucs) {
      if (t.e0)
        r.emplace_back(kUniaxial, 0.0, p);
      if (t.e90)
        r.emplace_back(kUniaxial, kHalfPi, p);
    }
    if ((stage == "sigma_t_90" || stage == "check" || stage == "evaluate") && t.sigma_t_90)
      r.emplace_back(kDisc, kHalfPi, p);
    if (stage == "nfs" || stage == "check" || stage == "evaluate")
      for (double b : t.nfs_angles)
        r.emplace_back(kDisc, b, p);
    return r;
  }

  // One run per parameter set, all measured together; returns and logs the records.
  std::vector<CalibrationRun> evaluate(const std::string& stage,
                                       const std::vector<CalibrationParameters>& ps) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::tuple<Family, double, CalibrationParameters>> reqs;
    std::vector<std::size_t> first(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) {
      first[i] = reqs.size();
      for (auto& q : requests(stage, ps[i]))
        reqs.push_back(q);
    }
    const std::vector<int> n_new = ev_.run(reqs);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    int n_total = 0;
    for (int n : n_new)
      n_total += n;
    std::vector<CalibrationRun> out;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      CalibrationRun run = measured(ps[i], stage);
      run.pass = pass_;
      run.stage = stage;
      const std::size_t end = i + 1 < ps.size() ? first[i + 1] : reqs.size();
      for (std::size_t k = first[i]; k < end; ++k)
        run.n_specimens += n_new[k];
      // The batch's wall time shared in proportion to the specimens of each run.
      run.wall_s = n_total > 0 ? wall * run.n_specimens / n_total : 0.0;
      if (run.n_specimens > 0) { // a memo hit is no run
        run.index = static_cast<int>(res_.runs.size());
        res_.runs.push_back(run);
        print_run(run);
      }
      out.push_back(run);
    }
    return out;
  }

  // The values measured at p for a stage's requests (from the memo).
  CalibrationRun measured(const CalibrationParameters& p, const std::string& stage) const {
    CalibrationRun r;
    r.parameters = p;
    for (const auto& [fam, beta, q] : requests(stage, p)) {
      if (fam == kUniaxial && beta == 0.0)
        r.e0 = ev_.value(kUniaxial, 0.0, p);
      else if (fam == kUniaxial)
        r.e90 = ev_.value(kUniaxial, kHalfPi, p);
      else if (std::abs(beta - kHalfPi) < 1e-9 && in_.targets.sigma_t_90)
        r.sigma_t_90 = ev_.value(kDisc, kHalfPi, p);
    }
    const bool curve =
        (stage == "nfs" || stage == "check" || stage == "evaluate") && !in_.targets.nfs.empty();
    if (curve) {
      std::vector<double> s;
      for (double b : in_.targets.nfs_angles)
        s.push_back(ev_.value(kDisc, b, p));
      r.nfs = normalised_strength(s);
      std::vector<double> d;
      for (std::size_t i = 0; i < s.size(); ++i)
        d.push_back(r.nfs[i] - in_.targets.nfs[i]);
      r.nfs_rms = rms(d);
    }
    return r;
  }

  void print_run(const CalibrationRun& r) const {
    if (quiet_)
      return;
    std::string s = "calibrate: run " + std::to_string(r.index) + " (pass " +
                    std::to_string(r.pass) + ", " + r.stage + "):";
    const auto& p = r.parameters;
    s += " Ebar_c " + fmt("%.4g", p.fj_modulus * 1e-9) + " GPa, kbar_n " +
         fmt("%.4g", p.sj_stiffness * 1e-9) + " GPa/m, sigmabar_c " +
         fmt("%.4g", p.fj_strength * 1e-6) + " MPa, SJ sigma_c " +
         fmt("%.4g", p.sj_tensile * 1e-6) + " MPa, c_b " + fmt("%.4g", p.sj_cohesion * 1e-6) +
         " MPa ->";
    if (r.e0)
      s += " E0 " + fmt("%.4g", *r.e0 * 1e-9) + " GPa";
    if (r.e90)
      s += " E90 " + fmt("%.4g", *r.e90 * 1e-9) + " GPa";
    if (r.sigma_t_90)
      s += " sigma_t_90 " + fmt("%.4g", *r.sigma_t_90 * 1e-6) + " MPa";
    if (r.nfs_rms)
      s += " NFS RMS " + fmt("%.3f", *r.nfs_rms);
    s += " (" + std::to_string(r.n_specimens) + " new specimens, " + fmt("%.1f", r.wall_s) + " s)";
    std::fprintf(stderr, "%s\n", s.c_str());
  }

  // A bracketed 1D stage: `field` is the parameter moved, `value` reads the macro value of a run.
  CalibrationParameters stage_1d(const std::string& stage, CalibrationParameters cur,
                                 double CalibrationParameters::*field, const ParameterInfo& info,
                                 double target, double tolerance, double exponent,
                                 std::optional<double> CalibrationRun::*value, double vscale,
                                 const char* vunit, const char* reason_unreachable) {
    auto f = [&](double x) {
      CalibrationParameters p = cur;
      p.*field = x;
      return *(evaluate(stage, {p}).front().*value);
    };
    // The stage's starting point: memoised when an earlier stage measured it (then no run).
    const SearchPoint known{cur.*field, f(cur.*field)};
    MonotoneSearchOptions o;
    o.target = target;
    o.tolerance = tolerance * in_.search.stage_tolerance_factor;
    o.max_runs = in_.search.max_runs;
    const double x_start = parameters_of(in_.start).*field;
    o.lower = x_start / in_.search.bound_factor;
    o.upper = x_start * in_.search.bound_factor;
    o.exponent = exponent;
    const MonotoneSearchResult r = solve_monotone(f, cur.*field, o, &known);
    cur.*field = r.x;
    std::string reason;
    if (r.status == "unreachable")
      reason = reason_unreachable;
    else if (r.status == "budget")
      reason = "the budget of search.max_runs = " + std::to_string(in_.search.max_runs) +
               " runs is spent";
    status_[stage] = {r.status, reason};
    if (!quiet_)
      std::fprintf(stderr,
                   "calibrate: stage %s (pass %d): %s, %s = %.6g %s, %s = %.4g %s (%+.2f %%)\n",
                   stage.c_str(), pass_, r.status.c_str(), info.key, r.x / info.scale, info.unit,
                   stage.c_str(), r.f / vscale, vunit, 100.0 * r.rel_error);
    CalibrationStageRecord rec{stage, pass_, r.status, r.n_runs, info.key, {}, reason};
    for (const auto& pt : r.history)
      rec.points.push_back({pt.x, pt.f});
    stages_.push_back(rec);
    return cur;
  }

  CalibrationParameters stage_e0(const CalibrationParameters& cur) {
    // E0 ∝ Ē_c for a fixed packing (all matrix stiffnesses scale together, spec §3.3): exponent 1.
    return stage_1d("E0", cur, &CalibrationParameters::fj_modulus, kFjModulus, *in_.targets.e0,
                    in_.tolerance.modulus, 1.0, &CalibrationRun::e0, 1e9, "GPa",
                    "even the bound of flat_joint.effective_modulus (search.bound_factor times the "
                    "starting value) does not reach it");
  }

  CalibrationParameters stage_e90(const CalibrationParameters& cur) {
    // Series estimate (spec §10.9): 1/E90 = 1/E0 + 1/(k̄_n s) gives d ln E90/d ln k̄_n = 1 −
    // E90/E0, measured at the current point (both moduli are measured by every uniaxial run).
    // Without an E0 target only E90 is measured; 0.5 is the series estimate for E90 ≈ 2/3 E0.
    const CalibrationRun run = evaluate("E90", {cur}).front();
    double p = 0.5;
    if (run.e0 && run.e90)
      p = std::clamp(1.0 - *run.e90 / *run.e0, 0.05, 1.0);
    return stage_1d("E90", cur, &CalibrationParameters::sj_stiffness, kSjStiffness,
                    *in_.targets.e90, in_.tolerance.modulus, p, &CalibrationRun::e90, 1e9, "GPa",
                    "E90 saturates below the target as the joints stiffen: the layered rock cannot "
                    "be stiffer than its matrix (E0); stiffen the matrix (E0 stage) or lower the "
                    "target");
  }

  CalibrationParameters stage_sigma(const CalibrationParameters& cur) {
    // σ_t(90°) ∝ σ̄_c when all matrix strengths scale together ([P] §5: at β = 90° the joint
    // strengths matter least): exponent 1.
    return stage_1d("sigma_t_90", cur, &CalibrationParameters::fj_strength, kFjStrength,
                    *in_.targets.sigma_t_90, in_.tolerance.strength, 1.0,
                    &CalibrationRun::sigma_t_90, 1e6, "MPa",
                    "even the bound of flat_joint.tensile_strength does not reach it");
  }

  CalibrationParameters stage_nfs(CalibrationParameters cur) {
    const auto& t = in_.targets;
    auto residuals = [&](const std::vector<std::array<double, 2>>& xs) {
      std::vector<CalibrationParameters> ps;
      for (const auto& x : xs) {
        CalibrationParameters p = cur;
        p.sj_tensile = x[0];
        p.sj_cohesion = x[1];
        ps.push_back(p);
      }
      const auto runs = evaluate("nfs", ps);
      std::vector<std::vector<double>> out;
      for (const auto& r : runs) {
        std::vector<double> d;
        for (std::size_t i = 0; i < t.nfs.size(); ++i)
          d.push_back(r.nfs[i] - t.nfs[i]);
        out.push_back(d);
      }
      return out;
    };
    const auto p0 = parameters_of(in_.start);
    LeastSquaresOptions o;
    o.tolerance = in_.tolerance.nfs_rms * in_.search.stage_tolerance_factor;
    o.max_runs = in_.search.max_runs_nfs;
    o.lower = {p0.sj_tensile / in_.search.bound_factor, p0.sj_cohesion / in_.search.bound_factor};
    o.upper = {p0.sj_tensile * in_.search.bound_factor, p0.sj_cohesion * in_.search.bound_factor};
    const auto first = residuals({{cur.sj_tensile, cur.sj_cohesion}}).front();
    LeastSquaresPoint known{{cur.sj_tensile, cur.sj_cohesion}, first, rms(first)};
    const LeastSquaresResult r = least_squares_2d(residuals, known.x, o, &known);
    cur.sj_tensile = r.best.x[0];
    cur.sj_cohesion = r.best.x[1];
    std::string reason;
    if (r.status == "budget")
      reason = "the budget of search.max_runs_nfs = " + std::to_string(in_.search.max_runs_nfs) +
               " runs is spent";
    else if (r.status == "stalled")
      reason = "the search stalled: no smaller RMS near the best point (the NFS curve shape is "
               "out of reach of the SJ strengths alone; see [P] §4: phi_s and g_ratio shape it)";
    status_["nfs"] = {r.status, reason};
    if (!quiet_)
      std::fprintf(stderr,
                   "calibrate: stage nfs (pass %d): %s, SJ sigma_c = %.4g MPa, c_b = %.4g MPa, "
                   "NFS RMS %.4f\n",
                   pass_, r.status.c_str(), cur.sj_tensile * 1e-6, cur.sj_cohesion * 1e-6,
                   r.best.rms);
    CalibrationStageRecord rec{
        "nfs", pass_, r.status, r.n_runs, "smooth_joint.tensile_strength, smooth_joint.cohesion",
        {},    reason};
    for (const auto& pt : r.history)
      rec.points.push_back({pt.x[0], pt.x[1], pt.rms});
    stages_.push_back(rec);
    return cur;
  }

  bool all_met(const CalibrationParameters& p) const {
    const auto o = outcomes(p);
    return std::all_of(o.begin(), o.end(), [](const TargetOutcome& t) { return t.met; });
  }

  std::vector<TargetOutcome> outcomes(const CalibrationParameters& p) const {
    const CalibrationRun r = measured(p, "check");
    const auto& t = in_.targets;
    std::vector<TargetOutcome> out;
    auto add = [&](const char* name, std::optional<double> target, std::optional<double> got,
                   double tol, double scale, const char* unit, const ParameterInfo& info,
                   double x) {
      if (!target || !got)
        return;
      TargetOutcome o;
      o.name = name;
      o.target = *target;
      o.achieved = *got;
      o.rel_error = *got / *target - 1.0;
      o.tolerance = tol;
      o.met = std::abs(o.rel_error) <= tol;
      o.unit = "Pa";
      if (!o.met) {
        auto it = status_.find(name);
        std::string reason = it != status_.end() && !it->second.second.empty()
                                 ? it->second.second
                                 : "it drifted out of tolerance when a later stage moved its "
                                   "parameters (stages are coupled) and search.max_passes = " +
                                       std::to_string(in_.search.max_passes) + " is spent";
        o.message = unmet_target_message(name, *target, *got, scale, unit, reason, info.key, x,
                                         info.scale, info.unit);
      }
      out.push_back(o);
    };
    add("E0", t.e0, r.e0, in_.tolerance.modulus, 1e9, "GPa", kFjModulus, p.fj_modulus);
    add("E90", t.e90, r.e90, in_.tolerance.modulus, 1e9, "GPa", kSjStiffness, p.sj_stiffness);
    add("sigma_t_90", t.sigma_t_90, r.sigma_t_90, in_.tolerance.strength, 1e6, "MPa", kFjStrength,
        p.fj_strength);
    if (r.nfs_rms) {
      TargetOutcome o;
      o.name = "nfs_rms";
      o.target = 0.0;
      o.achieved = *r.nfs_rms;
      o.rel_error = *r.nfs_rms; // the NFS is already normalised: the RMS is the error
      o.tolerance = in_.tolerance.nfs_rms;
      o.met = *r.nfs_rms <= o.tolerance;
      o.unit = "1";
      if (!o.met) {
        auto it = status_.find("nfs");
        const std::string reason = it != status_.end() && !it->second.second.empty()
                                       ? it->second.second
                                       : "it drifted when a later pass moved the FJ parameters";
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "target nfs (RMS <= %.3g) cannot be met (%s): the closest achieved RMS is "
                      "%.4f at smooth_joint.tensile_strength = %.4g MPa, smooth_joint.cohesion = "
                      "%.4g MPa",
                      o.tolerance, reason.c_str(), o.achieved, p.sj_tensile * 1e-6,
                      p.sj_cohesion * 1e-6);
        o.message = buf;
      }
      out.push_back(o);
    }
    return out;
  }

  void finish(const CalibrationParameters& cur) {
    res_.parameters = cur;
    res_.rock = apply_parameters(in_.start, cur);
    res_.targets = outcomes(cur);
    res_.all_met = std::all_of(res_.targets.begin(), res_.targets.end(),
                               [](const TargetOutcome& o) { return o.met; });
    if (!in_.targets.nfs.empty()) {
      const CalibrationRun r = measured(cur, "check");
      res_.final_nfs = r.nfs;
      for (double b : in_.targets.nfs_angles)
        res_.final_sigma_t.push_back(ev_.value(kDisc, b, cur));
    }
    res_.stages = stages_;
  }

  const CalibrationInputs& in_;
  bool quiet_;
  Evaluator ev_;
  CalibrationResult res_;
  int pass_ = 0;
  std::map<std::string, std::pair<std::string, std::string>> status_; // stage → status, reason
  std::vector<CalibrationStageRecord> stages_;
};

} // namespace

CalibrationResult run_calibration(const CalibrationInputs& in, bool evaluate_only, bool quiet,
                                  const PackingCache& packing_cache) {
  Calibration cal(in, quiet, packing_cache);
  try {
    return cal.run(evaluate_only);
  } catch (const Interrupted&) {
    throw CalibrationInterrupted();
  }
}

} // namespace stratum::driver
