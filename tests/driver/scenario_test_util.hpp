#pragma once
// Helpers of the scenario integration tests: a scratch directory, running the stratum binary,
// reading a file and a number of a summary.json.
#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace scenario_test {

/// A fresh empty directory under the system temp dir (removed first if it exists).
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("stratum_test_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

struct RunResult {
  int exit_code = 0;
  std::string output; ///< stdout + stderr
};

/// Runs the shell command `cmd` and captures its standard output.
inline RunResult run_shell(const std::string& cmd) {
  RunResult r;
  FILE* f = popen(cmd.c_str(), "r");
  if (!f)
    return {-1, "popen failed"};
  char buf[4096];
  while (std::fgets(buf, sizeof buf, f))
    r.output += buf;
  const int status = pclose(f);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// Runs `stratum <args>` (the binary the tests were built with) and captures its output.
inline RunResult run_stratum(const std::string& args) {
  return run_shell(std::string(STRATUM_BINARY) + " " + args + " 2>&1");
}

/// The small disc of the integration tests: D = 20 mm with the paper's grains (~1160 particles, a
/// few seconds per disc). A small disc has relatively more rim porosity, so genesis may miss the
/// 0.16 target by up to 0.03.
inline std::string small_disc_case(const std::string& extra) {
  return "kind = \"brazilian\"\n"
         "[rock]\nname = \"basic\"\n"
         "[specimen]\ndiameter = \"20 mm\"\nporosity_tolerance = 0.03\n" +
         extra;
}

/// How often `what` occurs in `text` (log lines of a run).
inline std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1))
    ++n;
  return n;
}

/// The number after the first `"key":` in the JSON text s (summary.json); fails the test if the
/// key is missing.
inline double json_number(const std::string& s, const std::string& key) {
  const auto p = s.find("\"" + key + "\"");
  REQUIRE_MESSAGE(p != std::string::npos, key);
  return std::stod(s.substr(s.find(':', p) + 1));
}

} // namespace scenario_test
