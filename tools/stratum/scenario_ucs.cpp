// kind = "ucs" (issue 4 "Uniaxial test"; spec dem.md §8; paper [P] §5, Table 4).
//
//   stratum run cases/ucs/phyllite.toml --out out/ucs_phyllite
//   stratum run cases/ucs/basic.toml --set 'test.angles=["0 deg"]'
//
// A W × H = 50 × 100 mm specimen (spec §8; [P] gives no size) packed once per seed in a box, the
// joint set rotated per angle β from the axial (y) direction (β = 0: planes parallel to the load →
// E0; β = 90°: planes perpendicular → E90), loaded between two frictionless platens
// (platen_test.hpp) with free lateral sides. σ_a = F/W (t = 1), ε_a = platen closure / H0. Moduli
// (load_curve.hpp): E50 = secant modulus at 50 % of the peak stress (the primary figure, compared
// with [P] Table 4) and the least-squares tangent between 25 % and 75 % of the peak. Poisson's
// ratio ν (least squares over the same 25–75 % branch), with ε_lat from the mean x-displacement of
// the gauge particles on the left and right faces (those within R_max of the face); ε_lat > 0 in
// expansion and ε_a > 0 in compression, so ν = dε_lat/dε_a.
#include "case_file.hpp"
#include "json_reader.hpp"
#include "json_writer.hpp"
#include "load_curve.hpp"
#include "mpi_context.hpp"
#include "platen_result_json.hpp"
#include "platen_test.hpp"
#include "rock_library.hpp"
#include "scenario.hpp"
#include "specimen_packings.hpp"
#include "specimen_scheduler.hpp"

#include "stratum/dem/genesis.hpp"
#include "stratum/dem/parameter_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <iostream>
#include <mutex>
#include <numbers>
#include <optional>
#include <stdexcept>

namespace stratum::driver {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

struct UcsInputs {
  RockDefinition rock;
  dem::GenesisParameters genesis;
  GenesisKeys genesis_keys; ///< where the case sets the genesis targets (error messages)
  bool weak_planes = true;
  double joint_offset = 0.0;
  std::vector<double> angles;
  std::vector<std::int64_t> seeds;
  PlatenLoading loading;
  int max_release_steps = 3000;
  bool vtk = true;
  double checkpoint_interval = 1800.0; ///< output.checkpoint_interval [s] (checkpoint_state.hpp)
};

struct UcsResult : PlatenRunMeasures {
  double beta = 0.0;
  std::int64_t seed = 0;
  UniaxialModuli moduli;
  double nu = 0.0;
  std::int64_t steps = 0;
  double wall_s = 0.0;
  std::string stop_reason;
};

UcsInputs read_inputs(Case& c) {
  UcsInputs in;
  in.rock = read_rock(c);
  auto& g = in.genesis;
  g.shape = dem::VesselShape::rectangle;
  g.width = c.quantity("specimen.width", Dim::length, 50e-3, Range::positive());
  g.height = c.quantity("specimen.height", Dim::length, 100e-3, Range::positive());
  in.genesis_keys =
      read_specimen_packing(c, g, in.rock.density, in.rock.particle_contact.effective_modulus);
  check_rectangle_fits(c, "specimen.width", "specimen.height", g);
  check_particle_count(c, g, "specimen.width");
  in.weak_planes = c.boolean("specimen.weak_planes", true);
  in.joint_offset = c.quantity("specimen.joint_offset", Dim::length, 0.0);
  in.max_release_steps =
      static_cast<int>(c.integer("specimen.max_release_steps", 3000, 0, 10'000'000));
  // β from the axial direction ([P] §5): 0 → E0, 90° → E90.
  in.angles =
      c.quantity_list("test.angles", Dim::angle, std::vector<double>{0.0, std::numbers::pi / 2},
                      Range::closed(0.0, std::numbers::pi / 2 + 1e-12));
  if (in.angles.empty())
    c.fail("test.angles", "needs at least one angle");
  in.seeds = c.integer_list("test.seeds", std::vector<std::int64_t>{1}, 1, 1'000'000'000);
  if (in.seeds.empty())
    c.fail("test.seeds", "needs at least one seed");
  check_distinct_specimens(c, in.angles, in.seeds, "test.angles", "test.seeds");
  PlatenLoading loading_defaults;
  loading_defaults.ramp_travel = 5e-6;
  loading_defaults.platen_modulus = in.rock.particle_contact.effective_modulus;
  loading_defaults.platen_friction = 0.0; // spec §8: frictionless platens
  loading_defaults.f_stop = 0.8;
  loading_defaults.max_travel = 0.01 * g.height;
  loading_defaults.stop_confirm_travel = 2.5e-4 * g.height;
  loading_defaults.max_steps = 3'000'000;
  in.loading = read_platen_loading(c, loading_defaults);
  in.vtk = c.boolean("output.vtk", true);
  in.checkpoint_interval = read_checkpoint_interval(c);
  c.finish();
  try {
    g.validate();
  } catch (const dem::InvalidParameter& e) {
    c.fail("specimen", e.what());
  }
  return in;
}

// Least-squares slope of y against x over the samples with 25-75 % of the peak stress, pre-peak.
double branch_slope(const std::vector<double>& x, const std::vector<double>& y,
                    const std::vector<double>& stress, double peak) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (stress[i] < 0.25 * peak || stress[i] > 0.75 * peak)
      continue;
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
    ++n;
  }
  const double den = n * sxx - sx * sx;
  return n >= 2 && den != 0.0 ? (n * sxy - sx * sy) / den : 0.0;
}

std::string specimen_dir(double beta, std::int64_t seed) {
  char dir[64];
  std::snprintf(dir, sizeof dir, "beta_%02d/seed_%lld", static_cast<int>(std::lround(beta * kDeg)),
                static_cast<long long>(seed));
  return dir;
}

// One specimen: the joint set at β = in.angles[ia] on the packing of seed in.seeds[is], loaded
// between the platens; outputs under out_dir/beta_XX/seed_N/. nullopt: stopped by a signal.
std::optional<UcsResult> run_ucs_specimen(const UcsInputs& in, const dem::Packing& pk,
                                          std::size_t ia, std::size_t is,
                                          const RunCheckpoint& checkpoint,
                                          const std::filesystem::path& out_dir,
                                          const std::function<void(const LoadSample&)>& progress) {
  const auto& g = in.genesis;
  UcsResult u;
  u.beta = in.angles[ia];
  u.seed = in.seeds[is];
  // After a signal, specimens not yet started are left for the restart (no checkpoint).
  if (interrupt_requested())
    return std::nullopt;
  const SpecimenCheckpoint ck = checkpoint.for_specimen(specimen_dir(u.beta, u.seed));
  dem::RockSpecimenParameters rp;
  rp.particle_contact = in.rock.particle_contact;
  rp.flat_joint = in.rock.flat_joint;
  rp.installation = in.rock.installation;
  rp.installation.strength_seed = 1'000'003ULL * static_cast<std::uint64_t>(u.seed) + 2;
  rp.installation.slit_seed = 1'000'033ULL * static_cast<std::uint64_t>(u.seed) + 3;
  rp.smooth_joint = in.rock.smooth_joint;
  if (in.weak_planes) {
    dem::JointSet js;
    js.angle = u.beta;
    js.spacing = in.rock.joint_spacing;
    js.offset = in.joint_offset;
    js.origin_x = g.center_x;
    js.origin_y = g.center_y;
    rp.joint_sets.push_back(js);
  }
  rp.n_threads = 1;
  rp.max_release_steps = in.max_release_steps;
  dem::GenesisReport rep = pk.report;
  auto sim = dem::build_rock_specimen(pk, rp, rep);
  // Gauge particles for the lateral strain: those within R_max of the left or right face.
  const auto& p = sim->particles();
  double xmin = 1e300, xmax = -1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    xmin = std::min(xmin, p.x[i] - p.radius[i]);
    xmax = std::max(xmax, p.x[i] + p.radius[i]);
  }
  std::vector<std::uint32_t> left, right;
  std::vector<double> x0(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    x0[p.id[i]] = p.x[i];
    if (p.x[i] - p.radius[i] < xmin + g.max_radius())
      left.push_back(p.id[i]);
    if (p.x[i] + p.radius[i] > xmax - g.max_radius())
      right.push_back(p.id[i]);
  }
  const double w0 = xmax - xmin;
  auto lateral = [&](const dem::RockSimulation& s) {
    const auto& q = s.particles();
    double dl = 0.0, dr = 0.0;
    for (auto id : left)
      dl += q.x[q.index_of(id)] - x0[id];
    for (auto id : right)
      dr += q.x[q.index_of(id)] - x0[id];
    return (dr / static_cast<double>(right.size()) - dl / static_cast<double>(left.size())) / w0;
  };
  double ytop = -1e300, ybot = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    ytop = std::max(ytop, p.y[i] + p.radius[i]);
    ybot = std::min(ybot, p.y[i] - p.radius[i]);
  }
  const double h0 = ytop - ybot;
  dem::CrackLog log;
  const auto region = dem::StressRegion::circle(g.center_x, g.center_y, 0.25 * g.width);
  const PlatenTestResult pr = run_platen_test(*sim, log, in.loading, g.center_x, 0.75 * g.width,
                                              region, lateral, progress, ck);
  if (pr.stop_reason == "interrupted")
    return std::nullopt; // its checkpoint is written; no results until the restart finishes it
  std::vector<double> strain, stress, lat;
  for (const auto& s : pr.curve) {
    if (s.travel > pr.peak_travel)
      break;
    strain.push_back(s.travel / h0);
    stress.push_back(s.force_filtered / w0);
    lat.push_back(s.lateral);
  }
  u.moduli = uniaxial_moduli(strain, stress);
  u.nu = branch_slope(strain, lat, stress, u.moduli.peak_stress); // lateral expansion > 0
  u.steps = pr.steps;
  u.wall_s = pr.wall_s;
  u.stop_reason = pr.stop_reason;
  static_cast<PlatenRunMeasures&>(u) = PlatenRunMeasures::of(pr);
  write_platen_outputs(out_dir / ck.specimen, pr, log, in.vtk, 2.0 * g.min_radius,
                       ResultsMeta{checkpoint.resolved_case, static_cast<std::uint64_t>(u.seed)});
  std::filesystem::remove(ck.file); // the results are complete: the checkpoint is stale
  return u;
}

std::string ucs_result_json(const UcsResult& u, const std::string& specimen,
                            const std::string& fingerprint) {
  JsonWriter j;
  j.begin_object()
      .field("specimen", specimen)
      .field("case_fingerprint", fingerprint)
      .field("beta_rad", u.beta)
      .field("beta_deg", u.beta * kDeg)
      .field("seed", u.seed)
      .field("peak_stress_Pa", u.moduli.peak_stress)
      .field("E50_Pa", u.moduli.e50)
      .field("E_tangent_Pa", u.moduli.e_tangent)
      .field("nu", u.nu)
      .field("steps", u.steps)
      .field("wall_s", u.wall_s)
      .field("stop_reason", u.stop_reason);
  write_platen_measures(j, u);
  j.end_object();
  return j.str() + "\n";
}

UcsResult ucs_result_from_json(const JsonValue& v) {
  UcsResult u;
  u.beta = v.at("beta_rad").number();
  u.seed = v.at("seed").integer();
  u.moduli.peak_stress = v.at("peak_stress_Pa").number();
  u.moduli.e50 = v.at("E50_Pa").number();
  u.moduli.e_tangent = v.at("E_tangent_Pa").number();
  u.nu = v.at("nu").number();
  u.steps = v.at("steps").integer();
  u.wall_s = v.at("wall_s").number();
  u.stop_reason = v.at("stop_reason").text();
  static_cast<PlatenRunMeasures&>(u) = read_platen_measures(v);
  return u;
}

int run(Case& c, const RunOptions& options) {
  const UcsInputs in = read_inputs(c);
  RunCheckpoint checkpoint;
  {
    std::vector<std::string> specimens;
    for (double beta : in.angles)
      for (std::int64_t seed : in.seeds)
        specimens.push_back(specimen_dir(beta, seed));
    checkpoint = prepare_run_checkpoint(c, options, "ucs", in.checkpoint_interval, specimens);
  }
  if (mpi::is_root())
    prepare_output_dir(c, options);
  install_interrupt_handlers();
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n_seeds = in.seeds.size(), n_angles = in.angles.size();
  const std::size_t n_tasks = n_seeds * n_angles;
  // Only rank 0 talks; the other ranks' specimens are logged when their results arrive there.
  const bool quiet = options.quiet || !mpi::is_root();
  auto label = [&](std::size_t k) {
    return specimen_dir(in.angles[k / n_seeds], in.seeds[k % n_seeds]);
  };
  auto result_file = [&](std::size_t k) { return options.out_dir / label(k) / "ucs_result.json"; };
  const std::string fingerprint = text_fingerprint(c.resolved_toml());
  // Resume (issue 10): specimens whose result file holds this case's result are not run again.
  std::vector<std::optional<std::string>> known;
  if (options.resume || options.restart) {
    known = find_finished_specimens(n_tasks, result_file, [&](std::size_t k, const std::string& t) {
      try {
        const JsonValue v = JsonValue::parse(t, result_file(k).string());
        (void)ucs_result_from_json(v);
        if (v.at("case_fingerprint").text() == fingerprint && v.at("specimen").text() == label(k))
          return true;
        std::fprintf(stderr,
                     "resume: %s holds the result of another case; the specimen runs again\n",
                     result_file(k).string().c_str());
        return false;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "resume: %s is not used (%s); the specimen runs again\n",
                     result_file(k).string().c_str(), e.what());
        return false;
      }
    });
    if (!quiet)
      std::fprintf(stderr, "resume: %zu of %zu specimen(s) already have results, skipping them\n",
                   static_cast<std::size_t>(std::count_if(
                       known.begin(), known.end(), [](const auto& t) { return t.has_value(); })),
                   n_tasks);
  }
  // Genesis once per seed, over the ranks (specimen_packings.hpp).
  std::vector<PackingJob> packing_jobs;
  for (std::size_t is = 0; is < n_seeds; ++is) {
    PackingJob pj;
    pj.parameters = in.genesis;
    pj.parameters.seed = static_cast<std::uint64_t>(in.seeds[is]);
    pj.keys = in.genesis_keys;
    pj.label = "seed_" + std::to_string(in.seeds[is]);
    pj.dem_threads = 1;
    pj.needed = false;
    for (std::size_t ia = 0; ia < n_angles; ++ia)
      if (known.empty() || !known[ia * n_seeds + is])
        pj.needed = true;
    packing_jobs.push_back(pj);
  }
  const PackingSet packings = pack_specimens(packing_jobs, quiet, options.packing_cache);
  if (packings.interrupted)
    return mpi::is_root() ? report_interrupted(options) : 130;
  ProgressReporter reporter = ProgressReporter::for_stderr(quiet);
  std::mutex reporter_mutex;
  SpecimenSchedule s;
  s.n_jobs = n_tasks;
  s.known = known;
  s.label = label;
  s.result_file = result_file;
  s.run = [&](const SpecimenTask& t) -> std::optional<std::string> {
    const std::size_t ia = t.index / n_seeds, is = t.index % n_seeds;
    if (!packings.packings[is])
      throw std::runtime_error(packings.errors[is].empty() ? "no packing" : packings.errors[is]);
    auto progress = [&](const LoadSample& ls) {
      if (quiet)
        return;
      std::lock_guard lock(reporter_mutex);
      ProgressSample ps;
      ps.step = ls.step;
      ps.time = ls.time;
      ps.unbalanced_ratio = ls.unbalanced_ratio;
      ps.kinetic_energy = ls.kinetic;
      ps.n_cracks = static_cast<std::int64_t>(ls.n_cracks);
      reporter.update(ps);
    };
    const std::optional<UcsResult> r =
        run_ucs_specimen(in, *packings.packings[is], ia, is, checkpoint, options.out_dir, progress);
    if (!r || r->stop_reason == "interrupted")
      return std::nullopt; // incomplete: no result file, so a resume runs it again
    return ucs_result_json(*r, label(t.index), fingerprint);
  };
  s.on_result = [&](std::size_t k, const std::string& text, int rank) {
    if (quiet)
      return;
    const UcsResult u = ucs_result_from_json(JsonValue::parse(text, label(k)));
    std::lock_guard lock(reporter_mutex);
    std::fprintf(stderr,
                 "ucs %s (rank %d): E50 = %.2f GPa, E_t = %.2f GPa, nu = %.3f, "
                 "peak %.1f MPa, %lld steps, %.1f s, stop: %s\n",
                 label(k).c_str(), rank, u.moduli.e50 * 1e-9, u.moduli.e_tangent * 1e-9, u.nu,
                 u.moduli.peak_stress * 1e-6, static_cast<long long>(u.steps), u.wall_s,
                 u.stop_reason.c_str());
    for (const auto& w : u.quasi_static.warnings)
      std::fprintf(stderr, "  warning: %s\n", w.c_str());
  };
  const ScheduleOutcome o = run_specimens(s);
  if (const int code = incomplete_set_status(o.interrupted, o.failures, options); code >= 0)
    return code;
  if (!mpi::is_root())
    return 0; // rank 0 writes the summary and prints
  std::vector<UcsResult> res;
  for (std::size_t k = 0; k < n_tasks; ++k)
    res.push_back(ucs_result_from_json(JsonValue::parse(*o.results[k], result_file(k).string())));
  const auto& g = in.genesis;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Mean over seeds per angle.
  std::vector<double> deg, e50, et, nu, peak;
  std::int64_t steps = 0;
  double bal = 0.0, ratio = 0.0, ke = 0.0;
  std::vector<std::string> warnings;
  for (std::size_t ia = 0; ia < n_angles; ++ia) {
    double a = 0, b = 0, cc = 0, d = 0;
    for (std::size_t is = 0; is < n_seeds; ++is) {
      const UcsResult& u = res[ia * n_seeds + is];
      a += u.moduli.e50;
      b += u.moduli.e_tangent;
      cc += u.nu;
      d += u.moduli.peak_stress;
      steps += u.steps;
      bal = std::max(bal, u.quasi_static.force_balance_error_max);
      ratio = std::max(ratio, u.quasi_static.unbalanced_ratio_mean);
      ke = std::max(ke, u.quasi_static.kinetic_to_strain_max);
      for (const auto& w : u.quasi_static.warnings)
        warnings.push_back(w);
    }
    const double n = static_cast<double>(n_seeds);
    deg.push_back(in.angles[ia] * kDeg);
    e50.push_back(a / n);
    et.push_back(b / n);
    nu.push_back(cc / n);
    peak.push_back(d / n);
  }
  JsonWriter j;
  j.begin_object()
      .field("kind", "ucs")
      .field("rock", in.rock.name)
      .field("width_m", g.width)
      .field("height_m", g.height)
      .field("seeds", in.seeds)
      .field("timestep_safety", in.loading.timestep_safety)
      .field("beta_deg", deg)
      .field("E50_Pa", e50)
      .field("E_tangent_Pa", et)
      .field("nu", nu)
      .field("peak_stress_Pa", peak)
      .field("modulus_definition", "E50 = secant at 50 % of peak (primary); E_tangent = "
                                   "least-squares slope over 25-75 % of peak");
  auto compare = [&](const char* name, double beta_deg, const std::optional<double>& lab,
                     const std::optional<double>& paper) {
    for (std::size_t ia = 0; ia < n_angles; ++ia) {
      if (std::abs(deg[ia] - beta_deg) > 1e-6)
        continue;
      j.key(name).begin_object().field("E50_Pa", e50[ia]);
      if (lab)
        j.field("lab_Pa", *lab).field("diff_vs_lab", e50[ia] / *lab - 1.0);
      if (paper)
        j.field("paper_Pa", *paper).field("diff_vs_paper", e50[ia] / *paper - 1.0);
      j.end_object();
    }
  };
  compare("E0", 0.0, in.rock.lab.e0, in.rock.lab.paper_e0);
  compare("E90", 90.0, in.rock.lab.e90, in.rock.lab.paper_e90);
  j.field("steps", steps).field("wall_s", wall);
  j.key("quasi_static")
      .begin_object()
      .field("force_balance_error_max", bal)
      .field("unbalanced_ratio_mean_max", ratio)
      .field("kinetic_to_strain_max", ke)
      .field("warnings", warnings)
      .end_object();
  j.end_object();
  if (interrupt_requested()) {
    return report_interrupted(options);
  }
  j.save(options.out_dir / "summary.json");
  std::printf("UCS, rock %s, %.0f x %.0f mm\n%8s %10s %10s %7s %10s\n", in.rock.name.c_str(),
              g.width * 1e3, g.height * 1e3, "beta", "E50 GPa", "Et GPa", "nu", "peak MPa");
  for (std::size_t ia = 0; ia < n_angles; ++ia)
    std::printf("%8.1f %10.2f %10.2f %7.3f %10.1f\n", deg[ia], e50[ia] * 1e-9, et[ia] * 1e-9,
                nu[ia], peak[ia] * 1e-6);
  std::printf("%lld steps, %.1f s; summary %s\n", static_cast<long long>(steps), wall,
              (options.out_dir / "summary.json").string().c_str());
  return interrupt_requested() ? 130 : 0;
}

} // namespace

Scenario make_ucs_scenario() {
  return {"ucs",
          "uniaxial compression of one rock at weak-plane angles beta: E50, E_t, nu (issue 4)",
          [](Case& c) { (void)read_inputs(c); }, run, true};
}

} // namespace stratum::driver
