// `stratum run CASE.toml [--out DIR] [--set key=value]... [--restart DIR/checkpoint.h5
//  [--allow-changed-case] [--allow-other-version]] [--quiet] [--threads N] [--packing-cache DIR]`
// Loads the case, applies the overrides, hands it to the scenario of its `kind`. --restart takes
// the run index that an interrupted run leaves in its output directory (checkpoint_state.hpp).
#include "case_file.hpp"
#include "scenario.hpp"

#include <CLI/CLI.hpp>
#include <omp.h>

#include <functional>
#include <memory>
#include <stdexcept>

namespace stratum::driver {

void register_run_command(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<RunOptions>();
  auto out = std::make_shared<std::string>();
  auto restart = std::make_shared<std::string>();
  auto cache = std::make_shared<std::string>();
  CLI::App* cmd =
      app.add_subcommand("run", "Run a case file (kind = brazilian, ucs, sweep, tunnel, "
                                "elastic_hole, ...)");
  cmd->add_option("case", opts->case_file, "case file (TOML)")->required();
  cmd->add_option("--out", *out, "output directory (default: out/<case name>)");
  cmd->add_option("--set", opts->overrides, "override a case key: key.path=value (repeatable)");
  cmd->add_option("--restart", *restart,
                  "continue an interrupted run from its checkpoint index DIR/checkpoint.h5 "
                  "(DIR = the run's --out directory; give the same --out): specimens with "
                  "results are kept, specimens with a checkpoint continue bitwise, the others "
                  "start again (brazilian, ucs); a tunnel run continues bitwise from its last "
                  "checkpoint");
  cmd->add_flag("--allow-changed-case", opts->allow_changed_case,
                "with --restart: accept a case that differs from the checkpoint's (the state is "
                "continued with the new case's parameters)");
  cmd->add_flag("--allow-other-version", opts->allow_other_version,
                "with --restart: accept a checkpoint written by another code version (stratum "
                "--version; the continuation is then not guaranteed to be bitwise, nor even "
                "sound, if the state layout or the physics changed)");
  cmd->add_flag("--resume", opts->resume,
                "continue a run in the same --out directory: specimens whose result file "
                "(disc_result.json, ucs_result.json) holds this case's result are not run again");
  cmd->add_flag("--quiet", opts->quiet, "no progress lines");
  cmd->add_option("--threads", opts->threads, "OpenMP threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--packing-cache", *cache,
                  "directory of finished packings (created if missing): a specimen whose packing "
                  "an earlier run made is not packed again; results are bitwise the same "
                  "(brazilian, ucs, sweep, convergence_study, tunnel with dem.packing = "
                  "\"genesis\")");
  action = [opts, out, restart, cache]() {
    RunOptions o = *opts;
    o.out_dir = out->empty() ? std::filesystem::path("out") / o.case_file.stem()
                             : std::filesystem::path(*out);
    if (!restart->empty()) {
      o.restart = *restart;
    }
    if (o.threads > 0) {
      omp_set_num_threads(o.threads);
    }
    if (!cache->empty())
      o.packing_cache = PackingCache(*cache);
    Case c = Case::load(o.case_file, o.overrides);
    const Scenario& s = scenario_for(c);
    if (o.restart && !s.restartable)
      throw std::invalid_argument("--restart " + o.restart->string() + ": kind = \"" + s.kind +
                                  "\" writes no checkpoints, so it cannot be restarted (run the "
                                  "case again)");
    return s.run(c, o);
  };
}

} // namespace stratum::driver
