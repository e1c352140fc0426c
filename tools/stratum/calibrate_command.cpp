// `stratum calibrate TARGETS.toml [--out DIR] [--set key=value]... [--evaluate] [--quiet]
//  [--threads N] [--packing-cache DIR]` (issue 8): finds the micro-parameters of a rock from lab
// targets by the paper's four-stage sequence ([P] §5, Fig. 12; calibration_stages.hpp), and writes
// DIR/summary.json, DIR/calibrated_rock.toml, DIR/runs.csv and DIR/report.md (docs/calibration.md).
//
//   stratum calibrate cases/calibration/boryeong_shale.toml --out out/cal_shale
//   stratum calibrate cases/calibration/phyllite_self.toml --evaluate --out out/phyllite_eval
//
// Exit codes: 0 every target met; 2 bad input (contradictory or out-of-reach targets, a zero
// budget, any invalid key: nothing is written); 3 the runs ended with a target not met (the
// outputs are written, and stderr says which target cannot be met and the closest achieved);
// 130 interrupted (no summary.json).
#include "atomic_file.hpp"
#include "calibration_stages.hpp"
#include "case_file.hpp"
#include "mpi_context.hpp"
#include "progress.hpp"

#include <CLI/CLI.hpp>
#include <omp.h>

#include <cstdio>
#include <functional>
#include <memory>

namespace stratum::driver {

void register_calibrate_command(CLI::App& app, std::function<int()>& action) {
  struct Options {
    std::filesystem::path targets;
    std::string out;
    std::vector<std::string> overrides;
    bool evaluate = false;
    bool quiet = false;
    int threads = 0;
    std::string packing_cache;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Calibrate a rock's micro-parameters to lab targets (E0, E90, sigma_t at 90 "
                   "deg, NFS curve) by the paper's four-stage sequence");
  cmd->add_option("targets", opts->targets, "targets file (TOML, cases/calibration/*.toml)")
      ->required();
  cmd->add_option("--out", opts->out, "output directory (default: out/<targets name>)");
  cmd->add_option("--set", opts->overrides, "override a key: key.path=value (repeatable)");
  cmd->add_flag("--evaluate", opts->evaluate,
                "no search: measure every target quantity once for the starting rock");
  cmd->add_flag("--quiet", opts->quiet, "no progress lines");
  cmd->add_option("--threads", opts->threads, "OpenMP threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--packing-cache", opts->packing_cache,
                  "directory of finished packings (created if missing): a seed whose packing an "
                  "earlier run made is not packed again; results are bitwise the same");
  action = [opts]() {
    const std::filesystem::path out = opts->out.empty()
                                          ? std::filesystem::path("out") / opts->targets.stem()
                                          : std::filesystem::path(opts->out);
    if (opts->threads > 0)
      omp_set_num_threads(opts->threads);
    const PackingCache cache =
        opts->packing_cache.empty() ? PackingCache() : PackingCache(opts->packing_cache);
    Case c = Case::load(opts->targets, opts->overrides);
    const CalibrationInputs in = read_calibration_inputs(c); // throws CaseError: exit 2
    install_interrupt_handlers();
    CalibrationResult r;
    // Under mpirun every rank runs the same search; the specimen tests of each step are spread
    // over the ranks (calibration_stages.cpp). Only rank 0 talks and writes.
    const bool root = mpi::is_root();
    try {
      r = run_calibration(in, opts->evaluate, opts->quiet || !root, cache);
    } catch (const CalibrationInterrupted&) {
      if (root)
        std::fprintf(
            stderr,
            "stratum: interrupted by signal %d; the calibration is incomplete, so %s holds "
            "no summary.json\n",
            interrupt_signal(), out.string().c_str());
      return 130;
    }
    if (!root)
      return opts->evaluate || r.all_met ? 0 : 3;
    std::filesystem::create_directories(out);
    write_file_atomically(out / "resolved_targets.toml", c.resolved_toml());
    write_calibration_outputs(out, in, r);
    std::printf("calibrate %s: %zu runs, %d specimen tests, %.1f s; %s\n", in.start.name.c_str(),
                r.runs.size(), r.n_specimen_tests, r.wall_s, (out / "summary.json").c_str());
    for (const auto& t : r.targets) {
      if (t.unit == "Pa")
        std::printf("  %-11s target %10.4g  achieved %10.4g  error %+6.2f %%  (tol %.3g %%) %s\n",
                    t.name.c_str(), t.target, t.achieved, 100.0 * t.rel_error, 100.0 * t.tolerance,
                    t.met ? "met" : "NOT MET");
      else
        std::printf("  %-11s RMS %.4f (tol %.3g) %s\n", t.name.c_str(), t.achieved, t.tolerance,
                    t.met ? "met" : "NOT MET");
    }
    if (opts->evaluate)
      return 0;
    if (!r.all_met) {
      for (const auto& t : r.targets)
        if (!t.met)
          std::fprintf(stderr, "stratum: calibrate: %s\n", t.message.c_str());
      return 3;
    }
    return 0;
  };
}

} // namespace stratum::driver
