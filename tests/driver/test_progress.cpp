// ctest-labels: unit
// Progress line, history.csv, phase table and the SIGINT/SIGTERM flag (issue 7 "Workflow").
#include <doctest/doctest.h>

#include "progress.hpp"

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <unistd.h>

using namespace stratum::driver;

TEST_CASE("the status line shows what is known and omits the rest") {
  ProgressSample s;
  s.step = 12000;
  s.time = 1.5e-3;
  s.dt = 2.1e-8;
  s.unbalanced_ratio = 3.2e-4;
  s.kinetic_energy = 1.25e-3;
  s.n_cracks = 154;
  CHECK(ProgressReporter::format(s, 8300.0, 83.0) ==
        "step 12000  t 1.5000e-03 s  dt 2.100e-08 s  ratio 3.20e-04  Ek 1.250e-03 J/m  cracks 154"
        "  8.3e+03 steps/s  ETA 0:01:23");
  ProgressSample bare;
  bare.step = 5;
  CHECK(ProgressReporter::format(bare, -1.0, -1.0) == "step 5  t 0.0000e+00 s");
}

TEST_CASE("plain lines off a terminal, \\r in place on one, nothing when quiet") {
  ProgressSample s;
  s.step = 10;
  s.fraction_done = 0.5;
  std::ostringstream plain;
  ProgressReporter p(plain, {false, 0.0, false});
  CHECK(p.update(s));
  s.step = 20;
  CHECK(p.update(s));
  p.finish(s);
  const std::string text = plain.str();
  CHECK(std::count(text.begin(), text.end(), '\n') == 3);
  CHECK(text.find('\r') == std::string::npos);
  CHECK(text.find("ETA") != std::string::npos);

  std::ostringstream tty;
  ProgressReporter q(tty, {false, 0.0, true});
  q.update(s);
  q.update(s);
  q.finish(s);
  const std::string t2 = tty.str();
  CHECK(std::count(t2.begin(), t2.end(), '\r') == 3);
  CHECK(std::count(t2.begin(), t2.end(), '\n') == 1); // only the final line ends the line
  CHECK(t2.find("\033[K") != std::string::npos);

  std::ostringstream none;
  ProgressReporter quiet(none, {true, 0.0, false});
  CHECK_FALSE(quiet.update(s));
  quiet.finish(s);
  CHECK(none.str().empty());

  std::ostringstream slow;
  ProgressReporter r(slow, {false, 3600.0, false});
  CHECK_FALSE(r.update(s)); // an hour has not passed
  CHECK(slow.str().empty());
}

TEST_CASE("history.csv has a header and full-precision rows") {
  const auto path = std::filesystem::temp_directory_path() /
                    ("stratum_history_" + std::to_string(::getpid()) + ".csv");
  {
    HistoryCsv h(path, {"step", "time", "ratio"});
    h.append(std::vector<double>{1, 0.1, 1.0 / 3.0});
    CHECK_THROWS_AS(h.append(std::vector<double>{1.0}), std::invalid_argument);
    // Flushed per row: the file is current while the run goes on.
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    CHECK(s.str() == "step,time,ratio\n1,0.10000000000000001,0.33333333333333331\n");
  }
  std::filesystem::remove(path);
}

TEST_CASE("history.csv resumes after a restart without the rows written after the checkpoint") {
  const auto path = std::filesystem::temp_directory_path() /
                    ("stratum_history_resume_" + std::to_string(::getpid()) + ".csv");
  {
    HistoryCsv h(path, {"step", "time"});
    for (int i = 0; i < 4; ++i)
      h.append(std::vector<double>{100.0 * i, 0.5 * i});
  }
  {
    std::ofstream(path, std::ios::app) << "400,2"; // a row cut short by a kill: too few fields
  }
  {
    HistoryCsv h = HistoryCsv::resume(path, {"step", "time"}, 200.0);
    h.append(std::vector<double>{300, 1.5});
  }
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  CHECK(s.str() == "step,time\n0,0\n100,0.5\n200,1\n300,1.5\n");
  CHECK_THROWS_WITH_AS(HistoryCsv::resume(path, {"step", "energy"}, 1.0),
                       doctest::Contains("is not 'step,energy'"), std::runtime_error);
  std::filesystem::remove(path);
  HistoryCsv fresh = HistoryCsv::resume(path, {"a"}, 0.0); // missing file: a new one
  fresh.append(std::vector<double>{1.0});
  std::filesystem::remove(path);
}

TEST_CASE("phase timer table") {
  PhaseTimer t;
  t.add(Phase::forces, 2.0);
  t.add(Phase::contact_search, 1.0);
  {
    auto scope = t.measure(Phase::output);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // sleep_for sleeps at least the requested time; 2 s of slack for a loaded 2-core machine.
  CHECK(t.seconds(Phase::output) >= 0.020);
  CHECK(t.seconds(Phase::output) < 2.0);
  const std::string table = t.table(4.0);
  CHECK(table.find("forces               2.000   50.0") != std::string::npos);
  CHECK(table.find("contact search       1.000   25.0") != std::string::npos);
  CHECK(table.find("unaccounted") != std::string::npos);
  CHECK(table.find("total (wall)         4.000  100.0") != std::string::npos);
  CHECK(table.find("coupling") == std::string::npos); // phases with no time are omitted
}

TEST_CASE("SIGINT and SIGTERM set the flag; the handler then resets to default") {
  clear_interrupt();
  install_interrupt_handlers();
  CHECK_FALSE(interrupt_requested());
  std::raise(SIGTERM);
  CHECK(interrupt_requested());
  CHECK(interrupt_signal() == SIGTERM);
  clear_interrupt();
  install_interrupt_handlers(); // SA_RESETHAND restored SIGTERM's default: install again
  std::raise(SIGINT);
  CHECK(interrupt_signal() == SIGINT);
  clear_interrupt();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}
