// `stratum check CASE.toml [--set key=value]... [--print-resolved]`
// Loads a case and validates it exactly as `stratum run` would (the scenario of its `kind` reads
// every key, then unknown keys are rejected), without running it or writing anything (issue 7
// "Workflow"). Errors propagate to main, which prints them and exits with status 2.
#include "case_file.hpp"
#include "scenario.hpp"

#include <CLI/CLI.hpp>

#include <functional>
#include <iostream>
#include <memory>

namespace stratum::driver {

void register_check_command(CLI::App& app, std::function<int()>& action) {
  struct Options {
    std::filesystem::path case_file;
    std::vector<std::string> overrides;
    bool print_resolved = false;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("check", "Validate a case file without running it");
  cmd->add_option("case", opts->case_file, "case file (TOML)")->required();
  cmd->add_option("--set", opts->overrides, "override a case key: key.path=value (repeatable)");
  cmd->add_flag("--print-resolved", opts->print_resolved,
                "print the resolved case (every default filled in) to stdout");
  action = [opts]() {
    Case c = Case::load(opts->case_file, opts->overrides);
    const Scenario& s = scenario_for(c);
    s.validate(c);
    c.finish();
    if (opts->print_resolved)
      std::cout << c.resolved_toml();
    else
      std::cout << c.name() << ": OK (kind = " << s.kind << ")\n";
    return 0;
  };
}

} // namespace stratum::driver
