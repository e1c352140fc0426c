// ctest-labels: integration
// `stratum check` (issue 7 "Workflow"; issue 4 "Bad input"): validates a case exactly as `run`
// does, exits 0 for a good case and 2 with a file:line: key = value: reason message for a bad one,
// and writes nothing in either case.
#include <doctest/doctest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {
struct Result {
  int status = -1;
  std::string output;
};

Result run(const std::string& args, const fs::path& cwd) {
  const std::string cmd =
      "cd '" + cwd.string() + "' && '" + std::string(STRATUM_BINARY) + "' " + args + " 2>&1";
  Result r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe))
    r.output += buf.data();
  const int st = ::pclose(pipe);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}
} // namespace

TEST_CASE("stratum check accepts a good case, rejects bad ones, and writes nothing") {
  const fs::path dir = fs::temp_directory_path() / ("stratum_check_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string good = "'" STRATUM_SOURCE_DIR "/cases/elastic_hole/kirsch.toml'";

  Result ok = run("check " + good, dir);
  CHECK(ok.status == 0);
  CHECK(ok.output.find("OK (kind = elastic_hole)") != std::string::npos);

  Result resolved = run("check " + good + " --print-resolved", dir);
  CHECK(resolved.status == 0);
  CHECK(resolved.output.find("# Resolved case:") == 0);

  Result typo = run("check " + good + " --set hole.radiuss=2", dir);
  CHECK(typo.status == 2);
  CHECK(typo.output.find("(--set hole.radiuss=2): hole.radiuss = 2: unknown key (did you mean "
                         "'hole.radius'?)") != std::string::npos);

  Result unit = run("check " + good + " --set 'hole.radius=1 MPa'", dir);
  CHECK(unit.status == 2);
  CHECK(unit.output.find("unit 'MPa' is a stress unit, expected a length") != std::string::npos);

  std::ofstream(dir / "kind.toml") << "kind = \"brazillian\"\n";
  Result kind = run("check kind.toml", dir);
  CHECK(kind.status == 2);
  CHECK(kind.output.find("kind.toml:1: kind = brazillian: must be one of:") != std::string::npos);

  std::ofstream(dir / "broken.toml") << "kind = \"elastic_hole\"\n[hole\nradius = 1\n";
  Result broken = run("check broken.toml", dir);
  CHECK(broken.status == 2);
  CHECK(broken.output.find("broken.toml:2:") != std::string::npos);
  CHECK(broken.output.find("TOML syntax error") != std::string::npos);

  Result missing = run("check none.toml", dir);
  CHECK(missing.status == 2);
  CHECK(missing.output.find("none.toml: cannot open the case file") != std::string::npos);

  // Nothing but the two case files this test wrote.
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}) == 2);
  fs::remove_all(dir);
}
