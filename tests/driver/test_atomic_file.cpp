// ctest-labels: unit robustness
// Atomic file replacement (issue 7 test 3: a run killed during output leaves the previous outputs
// valid): a writer that throws, writes nothing, or whose process is killed mid-way leaves the
// previous file byte for byte intact.
#include <doctest/doctest.h>

#include "atomic_file.hpp"

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <sys/wait.h>
#include <unistd.h>

using namespace stratum::driver;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
fs::path fresh_dir(const char* name) {
  fs::path d = fs::temp_directory_path() /
               (std::string("stratum_atomic_") + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::size_t n_entries(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), {}));
}
} // namespace

TEST_CASE("text is written and replaced, no temporary is left") {
  const fs::path dir = fresh_dir("text");
  const fs::path f = dir / "summary.json";
  write_file_atomically(f, "first");
  CHECK(slurp(f) == "first");
  const std::string big(3'000'000, 'x'); // larger than one write(2) may take at once
  write_file_atomically(f, big);
  CHECK(slurp(f) == big);
  write_file_atomically(f, "");
  CHECK(slurp(f).empty());
  CHECK(n_entries(dir) == 1);
  fs::remove_all(dir);
}

TEST_CASE("a writer that throws mid-way leaves the previous file intact") {
  const fs::path dir = fresh_dir("throw");
  const fs::path f = dir / "particles_000001.vtp";
  write_file_atomically(f, "previous complete output");
  CHECK_THROWS_WITH_AS(write_file_atomically(f,
                                             [](const fs::path& temp) {
                                               std::ofstream out(temp);
                                               out << "half of the new outp";
                                               out.flush();
                                               throw std::runtime_error("disk full");
                                             }),
                       "disk full", std::runtime_error);
  CHECK(slurp(f) == "previous complete output");
  CHECK(n_entries(dir) == 1); // the temporary was removed

  CHECK_THROWS_WITH_AS(write_file_atomically(f, [](const fs::path&) {}),
                       doctest::Contains("the writer produced no file"), std::runtime_error);
  CHECK(slurp(f) == "previous complete output");

  write_file_atomically(f, [](const fs::path& temp) { std::ofstream(temp) << "new"; });
  CHECK(slurp(f) == "new");
  CHECK(n_entries(dir) == 1);
  fs::remove_all(dir);
}

TEST_CASE("a process killed while writing leaves the previous file intact") {
  const fs::path dir = fresh_dir("kill");
  const fs::path f = dir / "results.h5";
  write_file_atomically(f, "previous complete output");
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    write_file_atomically(f, [](const fs::path& temp) {
      std::ofstream out(temp);
      out << "half of the new outp";
      out.flush();
      ::raise(SIGKILL); // dies here, as a run killed during output would
    });
    ::_exit(0); // not reached
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGKILL);
  CHECK(slurp(f) == "previous complete output");
  // The dead process's temporary remains (nothing can remove it); it is hidden and never matches
  // the target's extension, so globbing *.h5 / *.vtp does not see it.
  std::size_t n_hidden = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path() != f) {
      CHECK(e.path().filename().string().front() == '.');
      CHECK(e.path().extension() != ".h5");
      ++n_hidden;
    }
  }
  CHECK(n_hidden == 1);
  fs::remove_all(dir);
}

TEST_CASE("errors name the path and the system reason") {
  const fs::path missing = fs::temp_directory_path() / "stratum_no_such_dir_xyz" / "a.txt";
  CHECK_THROWS_WITH_AS(write_file_atomically(missing, "x"),
                       doctest::Contains("No such file or directory"), std::runtime_error);
  CHECK_THROWS_WITH_AS(write_file_atomically(missing, "x"),
                       doctest::Contains("stratum_no_such_dir_xyz"), std::runtime_error);
  const fs::path tmp = temporary_path_for("out/vtk/particles.vtp");
  CHECK(tmp.parent_path() == fs::path("out/vtk"));
  CHECK(tmp.filename().string().rfind(".particles.vtp.tmp", 0) == 0);
  CHECK(temporary_path_for("a.txt").parent_path() == fs::path("."));
}
