#pragma once
// The `stratum bench <name>` family (issue 2 "Benchmark"). Each benchmark file adds itself as a
// subcommand of the shared `bench` parent:
//     CLI::App* sub = bench_command(app)->add_subcommand("grid", "...");
//     add_benchmark(sub, [opts] { return run_grid_bench(*opts); });
// and commands.cpp calls its register function. A benchmark prints human-readable lines and then
// one JSON object on its last line.
#include <CLI/CLI.hpp>

#include <functional>
#include <map>
#include <stdexcept>
#include <string>

namespace stratum::driver {

namespace detail {
inline std::map<const CLI::App*, std::function<int()>>& benchmark_actions() {
  static std::map<const CLI::App*, std::function<int()>> table;
  return table;
}
} // namespace detail

/// The `bench` subcommand of app (created on the first call; exactly one benchmark required).
inline CLI::App* bench_command(CLI::App& app) {
  try {
    return app.get_subcommand("bench");
  } catch (const CLI::OptionNotFound&) {
    // first call: create it below
  }
  CLI::App* bench = app.add_subcommand("bench", "run a benchmark and print figures as JSON");
  bench->require_subcommand(1);
  return bench;
}

/// Stores the action to run when the benchmark subcommand `sub` is selected.
inline void add_benchmark(CLI::App* sub, std::function<int()> action) {
  detail::benchmark_actions()[sub] = std::move(action);
}

/// Runs the selected benchmark of the `bench` parent; returns the exit code.
inline int run_selected_benchmark(CLI::App* bench) {
  for (CLI::App* sub : bench->get_subcommands()) {
    auto it = detail::benchmark_actions().find(sub);
    if (it != detail::benchmark_actions().end() && it->second)
      return it->second();
  }
  throw std::runtime_error("bench: no benchmark selected");
}

/// A JSON document on one line (the last line of a benchmark's output is machine-read).
inline std::string one_line(const std::string& doc) {
  std::string out;
  bool skip_space = false;
  for (char c : doc) {
    if (c == '\n') {
      skip_space = true;
      continue;
    }
    if (skip_space && c == ' ')
      continue;
    skip_space = false;
    out += c;
  }
  return out;
}

/// `stratum bench dem` (bench_dem.cpp).
void register_bench_dem_command(CLI::App& app);

/// `stratum bench cores` (bench_cores.cpp).
void register_bench_cores_command(CLI::App& app);

} // namespace stratum::driver
