// kind = "sweep" and kind = "convergence_study" (issue 4): Brazilian runs derived from a base case.
//
//   stratum run cases/brazilian/table3_case2_slit_fraction.toml --out out/case2
//   stratum run cases/brazilian/convergence_basic.toml --out out/convergence
//
// sweep: a base Brazilian case file (`base`, relative to the sweep file) and a [sweep] table:
//     parameter = "rock.smooth_joint.cohesion"      # or parameters = ["a.b", "c.d"] (all set to
//     values = ["10 MPa", "20 MPa", "50 MPa"]       #  the same value, e.g. Table 3 case 3 σ_c =
//     c_b) [sweep.fixed]                                 # optional overrides of every point
//     "rock.smooth_joint.tensile_strength" = "20 MPa"
// Every point is the base case with `--set parameter=value` (so a value takes the units the key
// takes); `stratum run SWEEP --set key=value` passes the override to every point. All points are
// validated before anything runs or is written. Each point runs as a Brazilian case into
// DIR/point_NN/ (its own summary.json, plots work on it); DIR/summary.json lists every point.
//
// convergence_study: the base disc at one angle and one seed, at platen speed v·f for f in
// velocity_factors (default 1, 1/2, 1/4) and at the base speed for each R_min·g in
// min_radius_factors (default 1, 1.5), and at the base speed and size for each DEM timestep safety
// factor S in timestep_safeties (default 0.8, PFC's, against the loading's default 1.13; spec
// dem.md §1.4), so a user sees which setting is converged and what it costs: a table of σ_t, its
// change against the slowest speed (speed rows) or the base point (size and timestep rows), steps
// and wall time.
#include "atomic_file.hpp"
#include "case_file.hpp"
#include "json_writer.hpp"
#include "mpi_context.hpp"
#include "scenario.hpp"
#include "scenario_brazilian.hpp"

#include <toml++/toml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>

namespace stratum::driver {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

struct Point {
  std::string label;                  ///< "rock.flat_joint.slit_fraction = 0.3"
  std::vector<std::string> overrides; ///< applied to the base case
  BrazilianInputs inputs;
  std::string
      resolved; ///< the point's resolved case (TOML), written as point_NN/resolved_case.toml
  double velocity_factor = 1.0, radius_factor = 1.0; ///< convergence study only
  double timestep_safety =
      0.0; ///< convergence study: run.timestep_safety of a timestep row, 0 else
};

std::string toml_text(const toml::node& n) {
  std::ostringstream s;
  n.visit([&](auto&& v) {
    if constexpr (toml::is_string<decltype(v)>) {
      s << '"' << v.get() << '"';
    } else if constexpr (toml::is_floating_point<decltype(v)>) {
      // The shortest text that reads back to the same double (a stream prints 6 digits, which
      // would change 0.1234567 silently).
      char buf[40];
      const auto r = std::to_chars(buf, buf + sizeof buf, v.get());
      s << std::string_view(buf, static_cast<std::size_t>(r.ptr - buf));
    } else if constexpr (toml::is_integer<decltype(v)>) {
      s << v.get();
    } else if constexpr (toml::is_boolean<decltype(v)>) {
      s << (v.get() ? "true" : "false"); // a stream prints 1/0, which TOML reads as integers
    } else {
      s << v;
    }
  });
  return s.str();
}

std::filesystem::path base_path(Case& c) {
  const std::string base = c.string("base");
  std::filesystem::path p(base);
  if (p.is_relative())
    p = std::filesystem::path(c.name()).parent_path() / p;
  if (!std::filesystem::is_regular_file(p))
    c.fail("base", "base case file \"" + p.string() +
                       (std::filesystem::exists(p) ? "\" is not a file" : "\" does not exist"));
  return p;
}

// --set overrides of the sweep file that are not sweep keys go to every point.
std::vector<std::string> forwarded_overrides(Case& c, const RunOptions* options) {
  std::vector<std::string> out;
  if (!options)
    return out;
  for (const auto& o : options->overrides) {
    const std::string key = o.substr(0, o.find('='));
    if (key == "kind" || key == "base" || key.rfind("sweep", 0) == 0 || key.rfind("study", 0) == 0)
      continue;
    c.skip(key);
    out.push_back(o);
  }
  return out;
}

BrazilianInputs load_point(const std::filesystem::path& base, const std::vector<std::string>& ov,
                           std::string* resolved = nullptr) {
  Case pc = Case::load(base, ov);
  const std::string kind = pc.string("kind", std::nullopt, {"brazilian"});
  (void)kind;
  BrazilianInputs in = read_brazilian_inputs(pc);
  if (resolved)
    *resolved = pc.resolved_toml();
  return in;
}

std::vector<Point> read_sweep(Case& c, const RunOptions* options) {
  const auto base = base_path(c);
  // The sweep lists are read as TOML values (their values take the units of the keys they set,
  // which only the base case knows), with the --set overrides of the sweep file applied.
  std::vector<std::string> params;
  if (c.has("sweep.parameter"))
    params.push_back(c.string("sweep.parameter"));
  if (c.has("sweep.parameters")) {
    c.skip("sweep.parameters");
    const auto* arr = c.node("sweep.parameters")->as_array();
    if (!arr)
      c.fail("sweep.parameters", "must be a list of key paths");
    for (const auto& e : *arr) {
      if (!e.is_string())
        c.fail("sweep.parameters", "must be a list of key paths (strings)");
      params.push_back(std::string(*e.value<std::string>()));
    }
  }
  if (params.empty())
    c.fail("sweep", "needs `parameter` or `parameters` (key paths of the base case)");
  c.skip("sweep.values");
  const toml::node* values = c.node("sweep.values");
  const auto* vals = values ? values->as_array() : nullptr;
  if (!vals || vals->empty())
    c.fail("sweep.values", "must be a non-empty list of values");
  std::vector<std::string> fixed = forwarded_overrides(c, options);
  if (c.has("sweep.fixed")) {
    c.skip("sweep.fixed");
    const auto* t = c.node("sweep.fixed")->as_table();
    if (!t)
      c.fail("sweep.fixed", "must be a table of \"key.path\" = value");
    for (auto&& [k, v] : *t)
      fixed.push_back(std::string(k.str()) + "=" + toml_text(v));
  }
  c.finish();
  std::vector<Point> pts;
  for (const auto& v : *vals) {
    Point p;
    p.overrides = fixed;
    const std::string text = toml_text(v);
    for (const auto& k : params)
      p.overrides.push_back(k + "=" + text);
    p.label = params.front() + " = " + text;
    // A bad value names the sweep file and key, and the base file and --set override it gave.
    try {
      p.inputs = load_point(base, p.overrides, &p.resolved);
    } catch (const CaseError& e) {
      c.fail("sweep.values", "point " + p.label + ": " + e.what());
    }
    pts.push_back(std::move(p));
  }
  return pts;
}

std::vector<Point> read_study(Case& c, const RunOptions* options) {
  const auto base = base_path(c);
  const double angle = c.quantity("study.angle", Dim::angle, std::numbers::pi / 2,
                                  Range::closed(0.0, std::numbers::pi / 2 + 1e-12));
  const std::int64_t seed = c.integer("study.seed", 1, 1, 1'000'000'000);
  const std::vector<double> vf =
      c.quantity_list("study.velocity_factors", Dim::dimensionless,
                      std::vector<double>{1.0, 0.5, 0.25}, Range::positive());
  const std::vector<double> rf = c.quantity_list("study.min_radius_factors", Dim::dimensionless,
                                                 std::vector<double>{1.0, 1.5}, Range::positive());
  const std::vector<double> sf = c.quantity_list("study.timestep_safeties", Dim::dimensionless,
                                                 std::vector<double>{0.8}, timestep_safety_range());
  std::vector<std::string> fixed = forwarded_overrides(c, options);
  c.finish();
  char buf[128];
  std::snprintf(buf, sizeof buf, "test.angles=[%.17g]", angle);
  fixed.emplace_back(buf);
  fixed.push_back("test.seeds=[" + std::to_string(seed) + "]");
  BrazilianInputs in0;
  try {
    in0 = load_point(base, fixed);
  } catch (const CaseError& e) {
    c.fail("base", e.what());
  }
  std::vector<Point> pts;
  auto add = [&](double f, double g, double safety = 0.0) {
    Point p;
    p.overrides = fixed;
    p.velocity_factor = f;
    p.radius_factor = g;
    p.timestep_safety = safety;
    std::snprintf(buf, sizeof buf, "loading.platen_velocity=%.17g",
                  in0.loading.platen_velocity * f);
    p.overrides.emplace_back(buf);
    std::snprintf(buf, sizeof buf, "specimen.min_radius=%.17g", in0.genesis.min_radius * g);
    p.overrides.emplace_back(buf);
    if (safety > 0.0) {
      std::snprintf(buf, sizeof buf, "run.timestep_safety=%.17g", safety);
      p.overrides.emplace_back(buf);
    }
    std::snprintf(buf, sizeof buf, "v = %.4g m/s, R_min = %.3g mm, S = %.3g",
                  in0.loading.platen_velocity * f, in0.genesis.min_radius * g * 1e3,
                  safety > 0.0 ? safety : in0.loading.timestep_safety);
    p.label = buf;
    try {
      p.inputs = load_point(base, p.overrides, &p.resolved);
    } catch (const CaseError& e) {
      c.fail("study", "point " + p.label + ": " + e.what());
    }
    pts.push_back(std::move(p));
  };
  for (double f : vf)
    add(f, rf.empty() ? 1.0 : rf.front());
  for (std::size_t i = 1; i < rf.size(); ++i)
    add(vf.empty() ? 1.0 : vf.front(), rf[i]);
  for (double safety : sf)
    add(vf.empty() ? 1.0 : vf.front(), rf.empty() ? 1.0 : rf.front(), safety);
  return pts;
}

std::string point_dir(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "point_%02zu", i);
  return buf;
}

// Every point's discs as one set, so they are spread over the ranks and threads together (a
// point with fewer discs than threads would leave threads idle); rank 0 writes each point's
// summary once all succeeded.
BrazilianSetOutcome run_points(const std::vector<Point>& pts, const RunOptions& options) {
  std::vector<BrazilianRun> runs;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto dir = options.out_dir / point_dir(i);
    if (mpi::is_root()) {
      std::filesystem::create_directories(dir);
      write_file_atomically(dir / "resolved_case.toml", pts[i].resolved);
      if (!options.quiet)
        std::fprintf(stderr, "== point %zu/%zu: %s\n", i + 1, pts.size(), pts[i].label.c_str());
    }
    BrazilianRun r;
    r.inputs = &pts[i].inputs;
    r.out_dir = dir;
    r.resolved_case = pts[i].resolved;
    r.label = point_dir(i) + "/";
    r.description = pts[i].label;
    runs.push_back(std::move(r));
  }
  BrazilianRunOptions ro;
  ro.quiet = options.quiet;
  ro.resume = options.resume || options.restart.has_value();
  ro.packing_cache = options.packing_cache;
  BrazilianSetOutcome o = run_brazilian_set(runs, ro);
  if (mpi::is_root() && o.complete())
    for (std::size_t i = 0; i < pts.size(); ++i)
      write_brazilian_summary(runs[i].out_dir / "summary.json", pts[i].inputs, o.results[i]);
  return o;
}

int run_sweep(Case& c, const RunOptions& options) {
  const std::vector<Point> pts = read_sweep(c, &options);
  if (mpi::is_root())
    prepare_output_dir(c, options);
  install_interrupt_handlers();
  const BrazilianSetOutcome o = run_points(pts, options);
  if (const int code = incomplete_set_status(o.interrupted, o.failures, options); code >= 0)
    return code;
  if (!mpi::is_root())
    return 0; // rank 0 writes the summaries and prints
  const std::vector<BrazilianResults>& r = o.results;
  JsonWriter j;
  j.begin_object().field("kind", "sweep").field("rock", pts.front().inputs.rock.name);
  std::vector<double> deg;
  for (double b : pts.front().inputs.angles)
    deg.push_back(b * kDeg);
  j.field("angles_deg", deg).field("seeds", pts.front().inputs.seeds);
  std::vector<std::string> labels, trends;
  double wall = 0.0;
  std::int64_t steps = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    labels.push_back(pts[i].label);
    trends.push_back(r[i].trend);
    wall = r[i].wall_s; // the points ran together: each holds the wall time of the whole set
    steps += r[i].steps;
  }
  j.field("points", labels).field("trend", trends);
  j.key("sigma_t_Pa").begin_array();
  for (const auto& ri : r) {
    j.begin_array();
    for (double v : ri.sigma_t_mean)
      j.value(v);
    j.end_array();
  }
  j.end_array();
  j.key("sigma_t_sd_Pa").begin_array();
  for (const auto& ri : r) {
    j.begin_array();
    for (double v : ri.sigma_t_sd)
      j.value(v);
    j.end_array();
  }
  j.end_array();
  j.key("nfs").begin_array();
  for (const auto& ri : r) {
    j.begin_array();
    for (double v : ri.nfs)
      j.value(v);
    j.end_array();
  }
  j.end_array();
  j.key("fj_crack_fraction").begin_array();
  for (const auto& ri : r) {
    j.begin_array();
    for (double v : ri.fj_fraction)
      j.value(v);
    j.end_array();
  }
  j.end_array();
  j.key("pattern").begin_array();
  for (const auto& ri : r) {
    j.begin_array();
    for (const auto& v : ri.pattern)
      j.value(v);
    j.end_array();
  }
  j.end_array();
  std::vector<std::string> dirs;
  for (std::size_t i = 0; i < r.size(); ++i)
    dirs.push_back(point_dir(i));
  j.field("point_dirs", dirs).field("steps", steps).field("wall_s", wall);
  j.field("complete", r.size() == pts.size());
  j.end_object();
  j.save(options.out_dir / "summary.json");
  std::printf("sweep over %s (rock %s)\n",
              pts.front().label.substr(0, pts.front().label.find(" =")).c_str(),
              pts.front().inputs.rock.name.c_str());
  for (std::size_t i = 0; i < r.size(); ++i) {
    std::printf("%-48s trend %-4s NFS", pts[i].label.c_str(), r[i].trend.c_str());
    for (double v : r[i].nfs)
      std::printf(" %.2f", v);
    std::printf("  patterns");
    for (const auto& p : r[i].pattern)
      std::printf(" %s", p.c_str());
    std::printf("\n");
  }
  return 0;
}

int run_study(Case& c, const RunOptions& options) {
  const std::vector<Point> pts = read_study(c, &options);
  if (mpi::is_root())
    prepare_output_dir(c, options);
  install_interrupt_handlers();
  const BrazilianSetOutcome o = run_points(pts, options);
  if (const int code = incomplete_set_status(o.interrupted, o.failures, options); code >= 0)
    return code;
  if (!mpi::is_root())
    return 0; // rank 0 writes the summaries and prints
  const std::vector<BrazilianResults>& r = o.results;
  // Reference: the slowest speed at the base size for speed rows; the base point for size and
  // timestep rows.
  auto is_speed_row = [&](std::size_t i) {
    return pts[i].radius_factor == pts[0].radius_factor && pts[i].timestep_safety == 0.0;
  };
  std::size_t slowest = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (is_speed_row(i) && pts[i].velocity_factor < pts[slowest].velocity_factor)
      slowest = i;
  JsonWriter j;
  j.begin_object().field("kind", "convergence_study").field("rock", pts.front().inputs.rock.name);
  j.field("angle_deg", pts.front().inputs.angles.front() * kDeg);
  j.key("rows").begin_array();
  std::string table = "| setting | sigma_t [MPa] | change [%] | reference | steps | wall [s] | "
                      "balance error | warnings |\n|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (std::size_t i = 0; i < r.size(); ++i) {
    const std::size_t ref = is_speed_row(i) ? slowest : 0;
    const double s = r[i].sigma_t_mean.front(), s_ref = r[ref].sigma_t_mean.front();
    const double change = (s - s_ref) / s_ref;
    const auto& d = r[i].discs.front();
    j.begin_object()
        .field("setting", pts[i].label)
        .field("velocity_factor", pts[i].velocity_factor)
        .field("min_radius_factor", pts[i].radius_factor)
        .field("timestep_safety", pts[i].inputs.loading.timestep_safety)
        .field("sigma_t_Pa", s)
        .field("change_vs_reference", change)
        .field("reference", pts[ref].label)
        .field("steps", r[i].steps)
        .field("wall_s", r[i].discs.front().wall_s + r[i].discs.front().genesis_wall_s)
        .field("disc_wall_s", d.wall_s)
        .field("force_balance_error_max", d.quasi_static.force_balance_error_max)
        .field("n_warnings", d.quasi_static.warnings.size())
        .end_object();
    std::snprintf(buf, sizeof buf, "| %s | %.3f | %+.2f | %s | %lld | %.1f | %.3f | %zu |\n",
                  pts[i].label.c_str(), s * 1e-6, 100.0 * change,
                  i == ref ? "(itself)" : pts[ref].label.c_str(),
                  static_cast<long long>(r[i].steps), d.wall_s,
                  d.quasi_static.force_balance_error_max, d.quasi_static.warnings.size());
    table += buf;
  }
  j.end_array();
  // Acceptance 4: the change of σ_t when the default speed is halved.
  for (std::size_t i = 0; i < r.size(); ++i)
    if (is_speed_row(i) && std::abs(pts[i].velocity_factor - 0.5) < 1e-12)
      for (std::size_t k = 0; k < r.size(); ++k)
        if (is_speed_row(k) && std::abs(pts[k].velocity_factor - 1.0) < 1e-12)
          j.field("halving_speed_change", (r[k].sigma_t_mean.front() - r[i].sigma_t_mean.front()) /
                                              r[i].sigma_t_mean.front());
  j.field("table_markdown", table).field("complete", r.size() == pts.size());
  j.end_object();
  j.save(options.out_dir / "summary.json");
  std::printf("convergence study, rock %s, beta = %.0f deg\n%s",
              pts.front().inputs.rock.name.c_str(), pts.front().inputs.angles.front() * kDeg,
              table.c_str());
  return 0;
}

} // namespace

Scenario make_sweep_scenario() {
  return {"sweep", "Brazilian runs over values of one parameter of a base case (issue 4)",
          [](Case& c) { (void)read_sweep(c, nullptr); }, run_sweep};
}

Scenario make_convergence_study_scenario() {
  return {"convergence_study",
          "a Brazilian disc at platen speeds v, v/2, v/4 and two particle sizes: sigma_t change "
          "against wall time (issue 4)",
          [](Case& c) { (void)read_study(c, nullptr); }, run_study};
}

} // namespace stratum::driver
