#include "commands.hpp"

#include "bench_command.hpp"

#include <functional>
#include <map>
#include <stdexcept>
#include <string>

namespace stratum::driver {

// Subcommand registration functions, one per command file; each stores its action in the table.
void register_run_command(CLI::App& app, std::function<int()>& action);
void register_check_command(CLI::App& app, std::function<int()>& action);
void register_bench_grid_command(CLI::App& app); // bench_grid.cpp: `bench grid`, `bench cholmod`
void register_calibrate_command(CLI::App& app, std::function<int()>& action); // calibrate_command

namespace {
std::map<std::string, std::function<int()>>& actions() {
  static std::map<std::string, std::function<int()>> table;
  return table;
}
} // namespace

void register_commands(CLI::App& app) {
  register_run_command(app, actions()["run"]);
  register_check_command(app, actions()["check"]);
  register_calibrate_command(app, actions()["calibrate"]);
  register_bench_dem_command(app);
  register_bench_cores_command(app);
  register_bench_grid_command(app);
  actions()["bench"] = [&app] { return run_selected_benchmark(bench_command(app)); };
}

int run_selected_command(CLI::App& app) {
  for (auto* sub : app.get_subcommands()) {
    auto it = actions().find(sub->get_name());
    if (it != actions().end() && it->second) {
      return it->second();
    }
  }
  throw std::runtime_error("no subcommand selected");
}

} // namespace stratum::driver
