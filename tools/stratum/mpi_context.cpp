// MPI layer (see mpi_context.hpp).
#include "mpi_context.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <thread>

#ifdef STRATUM_WITH_MPI
// The C API only: the C++ bindings are deprecated and would need libmpi_cxx.
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>
#endif

namespace stratum::driver::mpi {

namespace {

bool g_active = false; // MPI_Init done by Session
int g_rank = 0;
int g_size = 1;

#ifdef STRATUM_WITH_MPI
// 1 ms between polls: a specimen takes seconds, so the added latency is far below 0.1 %, and a
// sleeping rank costs no CPU.
constexpr auto kPollInterval = std::chrono::milliseconds(1);

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(code, text, &len);
    throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(text, len));
  }
}

void wait(MPI_Request& request, const char* what) {
  int done = 0;
  for (;;) {
    check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), what);
    if (done)
      return;
    std::this_thread::sleep_for(kPollInterval);
  }
}

int to_count(std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error("MPI: a message of " + std::to_string(n) +
                             " bytes exceeds the 2 GiB limit of one MPI message");
  return static_cast<int>(n);
}

Message receive_probed(const MPI_Status& status) {
  int count = 0;
  check(MPI_Get_count(&status, MPI_CHAR, &count), "MPI_Get_count");
  Message m;
  m.source = status.MPI_SOURCE;
  m.tag = status.MPI_TAG;
  m.data.resize(static_cast<std::size_t>(count));
  check(MPI_Recv(m.data.data(), count, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE),
        "MPI_Recv");
  return m;
}
#endif

} // namespace

bool built_with_mpi() {
#ifdef STRATUM_WITH_MPI
  return true;
#else
  return false;
#endif
}

bool launched_by_mpi_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MV2_COMM_WORLD_SIZE"})
    if (std::getenv(v) != nullptr)
      return true;
  return false;
}

Session::Session(int& argc, char**& argv) {
#ifdef STRATUM_WITH_MPI
  if (!launched_by_mpi_launcher())
    return;
  int provided = 0;
  // SERIALIZED: the worker threads of a rank take turns calling MPI (specimen_scheduler.cpp).
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
    throw std::runtime_error("MPI_Init_thread failed");
  g_active = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  if (provided < MPI_THREAD_SERIALIZED && g_size > 1) {
    if (g_rank == 0)
      std::fprintf(stderr,
                   "stratum: error: the MPI library provides thread level %d, below "
                   "MPI_THREAD_SERIALIZED, which the specimen scheduler needs\n",
                   provided);
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
#else
  (void)argc;
  (void)argv;
#endif
}

Session::~Session() {
#ifdef STRATUM_WITH_MPI
  if (g_active)
    MPI_Finalize();
#endif
  g_active = false;
  g_rank = 0;
  g_size = 1;
}

int rank() {
  return g_rank;
}
int size() {
  return g_size;
}

void abort(int code) {
#ifdef STRATUM_WITH_MPI
  if (g_active)
    MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

void send(int dest, int tag, const std::string& data) {
#ifdef STRATUM_WITH_MPI
  if (!g_active)
    throw std::logic_error("mpi::send without MPI");
  MPI_Request request;
  check(
      MPI_Isend(data.data(), to_count(data.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD, &request),
      "MPI_Isend");
  wait(request, "MPI_Isend");
#else
  (void)dest;
  (void)tag;
  (void)data;
  throw std::logic_error("mpi::send without MPI");
#endif
}

std::optional<Message> try_receive(int source, int tag) {
#ifdef STRATUM_WITH_MPI
  if (!g_active)
    return std::nullopt;
  int flag = 0;
  MPI_Status status;
  check(MPI_Iprobe(source == any_source ? MPI_ANY_SOURCE : source, tag, MPI_COMM_WORLD, &flag,
                   &status),
        "MPI_Iprobe");
  if (!flag)
    return std::nullopt;
  return receive_probed(status);
#else
  (void)source;
  (void)tag;
  return std::nullopt;
#endif
}

Message receive(int source, int tag) {
#ifdef STRATUM_WITH_MPI
  if (!g_active)
    throw std::logic_error("mpi::receive without MPI");
  for (;;) {
    if (auto m = try_receive(source, tag))
      return std::move(*m);
    std::this_thread::sleep_for(kPollInterval);
  }
#else
  (void)source;
  (void)tag;
  throw std::logic_error("mpi::receive without MPI");
#endif
}

void broadcast(std::string& data, int root) {
#ifdef STRATUM_WITH_MPI
  if (!g_active || g_size == 1)
    return;
  // Length first (as a 64-bit count), then the bytes; nonblocking so waiting ranks sleep.
  unsigned long long n = data.size();
  MPI_Request request;
  check(MPI_Ibcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD, &request), "MPI_Ibcast");
  wait(request, "MPI_Ibcast");
  data.resize(static_cast<std::size_t>(n));
  check(MPI_Ibcast(data.data(), to_count(data.size()), MPI_CHAR, root, MPI_COMM_WORLD, &request),
        "MPI_Ibcast");
  wait(request, "MPI_Ibcast");
#else
  (void)data;
  (void)root;
#endif
}

} // namespace stratum::driver::mpi
