// ctest-labels: integration
// Issue 10: `mpirun -np N stratum run SWEEP.toml` gives the summary.json of the serial run, a
// failing specimen is reported while the others complete, and --resume skips the finished ones.
// A small sweep (2 points x 2 angles x 2 seeds of a 12 mm disc, ~400 particles, about a second per
// disc) keeps the whole file well under two minutes. Skipped with a message where stratum was
// built without MPI or mpirun is missing.
#include "mpi_context.hpp"
#include "scenario_test_util.hpp"

#include <doctest/doctest.h>

#include <cstdlib>
#include <sstream>
#include <string>

#include <unistd.h>

using namespace scenario_test;

namespace {

bool mpi_usable() {
  if (!stratum::driver::mpi::built_with_mpi()) {
    MESSAGE("skipped: stratum was built without MPI (STRATUM_WITH_MPI=OFF)");
    return false;
  }
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) {
    MESSAGE("skipped: mpirun is not on the PATH");
    return false;
  }
  return true;
}

// Under the asan preset (tools/test_asan.sh; GCC defines __SANITIZE_ADDRESS__ and stratum is built
// with the same flags as this test) the ranks run with LeakSanitizer off: Open MPI 4.1 does not
// free its own allocations at MPI_Finalize (ompi_op_base_op_select, orte_init, hwloc, its MCA
// plugins), about 120 kB in 3300 blocks per rank. No suppression can name them: ASan records
// one-frame stacks for malloc (its fast unwinder stops in the Debian libraries, built without frame
// pointers), and the frame is often in a plugin that MPI_Finalize already dlclose'd ("<unknown
// module>"). fast_unwind_on_malloc=0 makes the stacks complete (libmpi, libopen-rte below
// Session::Session) but ran a 2-disc sweep 4 times slower (1 min -> 4 min). Address and UB checks
// stay on in the ranks, and the serial runs of this file (serial_reference, the --resume run) keep
// leak detection, as every other stratum process of the suite does.
std::string sanitizer_options() {
#ifdef __SANITIZE_ADDRESS__
  const char* o = std::getenv("ASAN_OPTIONS");
  const std::string base = (o != nullptr && *o != '\0') ? std::string(o) + ":" : "";
  return " -x 'ASAN_OPTIONS=" + base + "detect_leaks=0'";
#else
  return "";
#endif
}

// mpirun settings for a container: root needs --allow-run-as-root; shared memory without the
// single-copy (CMA) mechanism, which containers usually forbid; --oversubscribe for 3 ranks on 2
// cores. One OpenMP thread per rank so the ranks, not the threads, share the specimens.
std::string mpirun(int n_ranks, const std::string& args, const std::string& env = "") {
  std::string cmd = env + " mpirun --oversubscribe -np " + std::to_string(n_ranks) +
                    " --mca btl self,vader --mca btl_vader_single_copy_mechanism none";
  if (::geteuid() == 0)
    cmd += " --allow-run-as-root";
  if (!env.empty())
    cmd += " -x STRATUM_TEST_FAIL_SPECIMENS";
  cmd += sanitizer_options();
  cmd += " " + std::string(STRATUM_BINARY) + " " + args + " 2>&1";
  return cmd;
}

// summary.json without its wall-clock lines (the only fields that differ between two runs).
std::string without_wall_times(const std::string& json) {
  std::istringstream in(json);
  std::string line, out;
  while (std::getline(in, line))
    if (line.find("wall_s") == std::string::npos)
      out += line + "\n";
  return out;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1))
    ++n;
  return n;
}

const char* kPoints[] = {"point_00", "point_01"};

std::filesystem::path write_sweep(const std::string& name) {
  const auto dir = scratch_dir(name);
  write_text(dir / "base.toml",
             "kind = \"brazilian\"\n[rock]\nname = \"basic\"\n"
             "[specimen]\ndiameter = \"12 mm\"\nporosity_tolerance = 0.04\n"
             "[test]\nangles = [\"0 deg\", \"90 deg\"]\nseeds = [1, 2]\n[output]\nvtk = false\n");
  write_text(dir / "sweep.toml", "kind = \"sweep\"\nbase = \"base.toml\"\n[sweep]\n"
                                 "parameter = \"rock.flat_joint.slit_fraction\"\n"
                                 "values = [0.1, 0.4]\n");
  return dir;
}

// The serial run every MPI run is compared with (run once per test executable).
const std::filesystem::path& serial_reference() {
  static const std::filesystem::path dir = [] {
    const auto d = write_sweep("mpi_serial");
    const RunResult r = run_stratum("run " + (d / "sweep.toml").string() + " --out " +
                                    (d / "out").string() + " --threads 1 --quiet");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return d / "out";
  }();
  return dir;
}

void check_same_summaries(const std::filesystem::path& a, const std::filesystem::path& b) {
  CHECK(without_wall_times(read_text(a / "summary.json")) ==
        without_wall_times(read_text(b / "summary.json")));
  for (const char* p : kPoints) {
    INFO(p);
    const std::string sa = read_text(a / p / "summary.json");
    REQUIRE(!sa.empty());
    CHECK(without_wall_times(sa) == without_wall_times(read_text(b / p / "summary.json")));
  }
}

} // namespace

TEST_CASE("mpirun -np 2 and -np 3 give the serial run's summary.json") {
  if (!mpi_usable())
    return;
  const auto& serial = serial_reference();
  for (int n : {2, 3}) {
    INFO("ranks: " << n);
    const auto dir = write_sweep("mpi_np" + std::to_string(n));
    const RunResult r = run_shell(mpirun(n, "run " + (dir / "sweep.toml").string() + " --out " +
                                                (dir / "out").string() + " --threads 1"));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    check_same_summaries(serial, dir / "out");
    // Every rank ran discs (8 discs of ~1 s each are handed out one at a time), and rank 0
    // alone printed the result table.
    for (int rank = 0; rank < n; ++rank)
      CHECK_MESSAGE(r.output.find("(rank " + std::to_string(rank) + ")") != std::string::npos,
                    "rank " << rank << " ran no disc");
    CHECK(count(r.output, "sweep over rock.flat_joint.slit_fraction") == 1);
  }
}

TEST_CASE("a failing disc is reported with its parameters, the others complete; --resume "
          "runs only it") {
  if (!mpi_usable())
    return;
  const auto dir = write_sweep("mpi_fail");
  const std::string args =
      "run " + (dir / "sweep.toml").string() + " --out " + (dir / "out").string() + " --threads 1";
  const RunResult r =
      run_shell(mpirun(2, args, "STRATUM_TEST_FAIL_SPECIMENS=point_01/beta_90/seed_2"));
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("1 specimen(s) failed") != std::string::npos);
  CHECK(r.output.find("point_01/beta_90/seed_2 (rock.flat_joint.slit_fraction = 0.4)") !=
        std::string::npos);
  CHECK(!std::filesystem::exists(dir / "out" / "summary.json"));
  CHECK(read_text(dir / "out" / "failures.json").find("point_01/beta_90/seed_2") !=
        std::string::npos);
  int n_results = 0;
  for (const char* p : kPoints)
    for (const char* b : {"beta_00", "beta_90"})
      for (const char* s : {"seed_1", "seed_2"})
        n_results += std::filesystem::exists(dir / "out" / p / b / s / "disc_result.json");
  CHECK(n_results == 7);

  // The resume (serial: the result files are the same whoever wrote them) runs the one disc left
  // and then equals the uninterrupted run.
  const RunResult again = run_stratum(args + " --resume");
  INFO(again.output);
  REQUIRE(again.exit_code == 0);
  CHECK(again.output.find("resume: 7 of 8 disc(s) already have results") != std::string::npos);
  CHECK(count(again.output, "disc point_") == 1);
  CHECK(again.output.find("disc point_01/beta_90/seed_2") != std::string::npos);
  check_same_summaries(serial_reference(), dir / "out");
  CHECK(!std::filesystem::exists(dir / "out" / "failures.json"));
}
