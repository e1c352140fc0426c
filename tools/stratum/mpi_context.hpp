#pragma once
// The driver's MPI layer (issue 10): `mpirun -np N stratum run CASE.toml` spreads the specimens of
// a run over N processes (specimen_scheduler.hpp). This file is the only one that includes
// <mpi.h>; everything else sees ranks and byte strings.
//
// MPI is an optional build feature (CMake option STRATUM_WITH_MPI). Without it, or when the
// process was not started by an MPI launcher (mpirun, mpiexec, srun), there is one rank and every
// call below is a no-op, so a plain `stratum run` never touches MPI (no MPI_Init, no singleton
// start-up cost). Waits poll with short sleeps instead of calling the blocking MPI functions:
// Open MPI's blocking calls spin on a core, which on a node where every core runs a specimen would
// take the core from the specimen. The calls are not thread-safe: a caller that uses them from
// several threads serializes them (the library is initialized with MPI_THREAD_SERIALIZED).
#include <optional>
#include <string>

namespace stratum::driver::mpi {

/// True when this stratum was built with MPI (STRATUM_WITH_MPI).
bool built_with_mpi();

/// True when the environment says an MPI launcher started this process (Open MPI's mpirun sets
/// OMPI_COMM_WORLD_SIZE, MPICH/Hydra PMI_SIZE, PMIx launchers such as srun PMIX_RANK).
bool launched_by_mpi_launcher();

/// MPI_Init_thread on construction (only when built with MPI and launched by a launcher),
/// MPI_Finalize on destruction. One per process, in main().
class Session {
public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

/// This process's rank in MPI_COMM_WORLD (0 without MPI).
int rank();
/// The number of ranks (1 without MPI).
int size();
inline bool is_root() {
  return rank() == 0;
}

/// Ends every rank with `code` (MPI_Abort); without MPI, std::exit(code).
[[noreturn]] void abort(int code);

inline constexpr int any_source = -1;

struct Message {
  int source = 0;
  int tag = 0;
  std::string data;
};

/// Sends `data` to rank `dest` with `tag`; returns when the buffer may be reused.
void send(int dest, int tag, const std::string& data);
/// A pending message with `tag` from `source` (or any_source), received; nullopt when none is
/// pending. Never blocks.
std::optional<Message> try_receive(int source, int tag);
/// Waits for a message with `tag` from `source` (or any_source) and returns it.
Message receive(int source, int tag);
/// Rank `root`'s `data` on every rank.
void broadcast(std::string& data, int root);

} // namespace stratum::driver::mpi
