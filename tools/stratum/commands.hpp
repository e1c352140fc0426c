#pragma once
// The driver's subcommands. Each command file defines one register_* function that adds its CLI11
// subcommand and a callback; register_commands calls them all in a fixed order.
#include <CLI/CLI.hpp>

namespace stratum::driver {

/// Adds every subcommand to app.
void register_commands(CLI::App& app);
/// Runs the subcommand that was parsed; returns the process exit code.
int run_selected_command(CLI::App& app);

} // namespace stratum::driver
