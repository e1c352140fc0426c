// stratum — the driver: `stratum run CASE.toml`, `stratum check CASE.toml`, `stratum bench ...`.
// Each subcommand lives in its own file (commands.hpp lists them); main only dispatches and turns
// every error into a message and a non-zero exit code.
#include "commands.hpp"

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"stratum: 2D bonded-particle DEM of layered rock coupled to a TI elastic grid"};
  app.set_version_flag("--version", std::string("stratum ") + STRATUM_VERSION);
  app.require_subcommand(1);
  stratum::driver::register_commands(app);
  try {
    app.parse(argc, argv);
    return stratum::driver::run_selected_command(app);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "stratum: error: " << e.what() << "\n";
    return 2;
  }
}
