// stratum — the driver: `stratum run CASE.toml`, `stratum check CASE.toml`, `stratum bench ...`.
// Each subcommand lives in its own file (commands.hpp lists them); main only dispatches and turns
// every error into a message and a non-zero exit code. Under mpirun it also starts and ends MPI
// (mpi_context.hpp): every rank runs the same command, rank 0 prints and writes the summaries.
#include "code_version.hpp"
#include "commands.hpp"
#include "mpi_context.hpp"

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  namespace mpi = stratum::driver::mpi;
  try {
    mpi::Session session(argc, argv);
    CLI::App app{"stratum: 2D bonded-particle DEM of layered rock coupled to a TI elastic grid"};
    app.set_version_flag("--version", "stratum " + stratum::driver::code_version());
    app.require_subcommand(1);
    stratum::driver::register_commands(app);
    try {
      app.parse(argc, argv);
      return stratum::driver::run_selected_command(app);
    } catch (const CLI::ParseError& e) {
      // Every rank parses the same command line: one copy of the help or the message is enough.
      return mpi::is_root() ? app.exit(e) : e.get_exit_code();
    } catch (const std::exception& e) {
      if (mpi::size() == 1) {
        std::cerr << "stratum: error: " << e.what() << "\n";
        return 2;
      }
      // Another rank may be waiting for this one: MPI_Abort ends them all instead of a hang.
      std::cerr << "stratum: error (rank " << mpi::rank() << "): " << e.what() << "\n";
      mpi::abort(2);
    }
  } catch (const std::exception& e) {
    std::cerr << "stratum: error: " << e.what() << "\n"; // MPI start-up or shutdown
    return 2;
  }
}
