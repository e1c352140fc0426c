// ctest-labels: integration
// Checkpoint and restart of the tunnel scenario (issue 7 "Checkpoints", test 2 "restart
// equivalence"; tunnel_checkpoint.hpp): a tiny tunnel run straight against the same run stopped at
// a DEM step inside each stage (servo installation before and after the flat joints' bonding,
// bond hold, coupled equilibrium, excavation),
// as SIGINT would stop it, and continued with --restart; summary.json (but its wall-clock
// fields), damage_by_sector.csv and every VTK file (particles, contacts, cracks, walls, grid,
// interface: the full final state) must be identical byte for byte. A checkpoint written by
// another code version is refused with a clear message, and accepted with --allow-other-version.
#include "checkpoint_state.hpp"
#include "code_version.hpp"
#include "hdf5_output.hpp"
#include "scenario.hpp"
#include "scenario_test_util.hpp"
#include "spawn_stratum.hpp"

#include <doctest/doctest.h>
#include <hdf5.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

using namespace stratum::driver;
using namespace scenario_test;
namespace fs = std::filesystem;

namespace {

// The small scene of test_tunnel_scenario.cpp (a 4 m DEM region of 20-33 cm disks, ~250
// particles, in a 16 m grid, a 1.2 m tunnel) with shorter stages: every stage (bonds, cracks at
// the installation and the excavation, a grid the DEM is coupled to) in seconds. Checkpoints
// every 20 ms of wall time: the straight run writes many, so writing them is shown not to perturb
// the run either.
// final_max_steps: with the paper's joint stiffness (the default since docs/tunnel_validation.md
// §6) the ring's excavation converges in 11,500 cycles (measured), the square's in fewer.
const std::string kCase =
    "kind = \"tunnel\"\n[rock]\nname = \"phyllite\"\n[rock.flat_joint]\nbond_gapped_pairs = false\n"
    "[dem]\nregion_size = \"4 m\"\nmin_radius = \"0.1 m\"\nporosity_tolerance = 0.03\n"
    "[grid]\nsize = \"16 m\"\nradial_zones = 6\ngrading = 4\n"
    "[tunnel]\ndiameter = \"1.2 m\"\nrelaxation_steps = 1000\n"
    "[solve]\ncrack_window = 1000\nequilibrium_max_steps = 6000\nfinal_max_steps = 16000\n"
    "[output]\ninterval = 1000\ncheckpoint_interval = \"20 ms\"\n";

// The same scene as a ring (dem.region_shape = "ring", tunnel_region.hpp): the ring servo's state
// and the stretched circle the grid is built on must survive a restart too.
const std::string kRingCase = [] {
  std::string t = kCase;
  t.insert(t.find("porosity_tolerance"), "region_shape = \"ring\"\n");
  return t;
}();

struct Options {
  std::int64_t stop_at_step = -1;
  bool restart = false;
  bool allow_other_version = false;
  const std::string* text = &kCase;
};

int run_tunnel(const fs::path& out, const Options& opt) {
  Case c = Case::from_string(*opt.text, "tiny_tunnel.toml");
  const Scenario& s = scenario_for(c);
  RunOptions o;
  o.case_file = "tiny_tunnel.toml";
  o.out_dir = out;
  o.quiet = true;
  o.stop_at_step = opt.stop_at_step;
  if (opt.restart)
    o.restart = out / "checkpoint.h5";
  o.allow_other_version = opt.allow_other_version;
  return s.run(c, o);
}

// summary.json without its wall-clock fields (wall_s and the cost_s split), the only ones a
// restart may change.
std::string without_wall_times(const std::string& json) {
  std::string out;
  std::size_t b = 0;
  bool in_cost = false;
  while (b < json.size()) {
    std::size_t e = json.find('\n', b);
    if (e == std::string::npos)
      e = json.size();
    const std::string line = json.substr(b, e - b);
    b = e + 1;
    if (in_cost || line.find("\"cost_s\"") != std::string::npos)
      in_cost = line.find('}') == std::string::npos; // the cost_s object ends at its '}'
    else if (line.find("wall_s") == std::string::npos)
      out += line + "\n";
  }
  return out;
}

// Every output file (resolved case, summary, histogram, VTK series and data), relative to out;
// not the checkpoint index DIR/checkpoint.h5, whose HDF5 object headers carry write times.
std::set<std::string> output_files(const fs::path& out) {
  std::set<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(out))
    if (e.is_regular_file() && e.path().extension() != ".h5")
      files.insert(e.path().lexically_relative(out).string());
  return files;
}

// The differences of run b's outputs from run a's (empty: identical).
std::string differences(const fs::path& a, const fs::path& b) {
  std::string diff;
  const auto fa = output_files(a), fb = output_files(b);
  for (const auto& f : fa)
    if (!fb.count(f))
      diff += "missing " + f + "; ";
  for (const auto& f : fb)
    if (!fa.count(f))
      diff += "extra " + f + "; ";
  for (const auto& f : fa) {
    if (!fb.count(f))
      continue;
    std::string ta = read_text(a / f), tb = read_text(b / f);
    if (f == "summary.json")
      ta = without_wall_times(ta), tb = without_wall_times(tb);
    if (ta != tb)
      diff += "differs " + f + "; ";
  }
  return diff;
}

// Replaces the root attribute code_version of a checkpoint file (as another build would have
// written it; the content hash covers the data, not this attribute).
void set_code_version(const fs::path& file, const std::string& version) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(f >= 0);
  const hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
  REQUIRE(H5Adelete(root, "code_version") >= 0);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, version.size());
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(root, "code_version", type, space, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(attr >= 0);
  REQUIRE(H5Awrite(attr, type, version.c_str()) >= 0);
  H5Aclose(attr), H5Sclose(space), H5Tclose(type), H5Gclose(root), H5Fclose(f);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// One stop step in the middle of each tunnel stage of the straight run's summary.json: DEM steps
/// per stage (every coupled cycle is one DEM step; the box packing runs in its own simulation, so
/// the tunnel's DEM steps start at 0). The stops sit in the middle of each stage, far from its
/// ends, so the off-by-one of a loop that breaks does not matter.
struct StageStop {
  const char* phase;
  std::int64_t step;
  const char* name; ///< of the stop's output directory
};
// Layered rock bonds its flat joints at the mean stress first (stress.bonding = "matrix_first"):
// the installation stage has a stop before that bonding and one in the deviator loading after it.
std::vector<StageStop> stage_stops(const std::string& s) {
  const auto hold = static_cast<std::int64_t>(json_number(s, "bond_hold_steps"));
  const auto install = static_cast<std::int64_t>(json_number(s, "install_steps")) - hold;
  const auto matrix = static_cast<std::int64_t>(json_number(s, "matrix_bond_install_step"));
  const auto coupled = static_cast<std::int64_t>(json_number(s, "coupled_equilibrium_cycles"));
  const auto excavation = static_cast<std::int64_t>(json_number(s, "excavation_cycles"));
  REQUIRE(matrix > 200);
  REQUIRE(install - matrix > 200);
  REQUIRE(hold > 200);
  REQUIRE(coupled > 200);
  REQUIRE(excavation > 2000);
  return {{"installation", matrix / 2, "installation"},
          {"installation", (matrix + install) / 2, "matrix_bonded"},
          {"bond_hold", install + hold / 2, "bond_hold"},
          {"coupled_equilibrium", install + hold + coupled / 2, "coupled_equilibrium"},
          {"excavation", install + hold + coupled + excavation / 2, "excavation"}};
}

} // namespace

TEST_CASE("tunnel restart: stopped in any stage and restarted, the outputs equal the straight "
          "run's byte for byte; another code version is refused unless allowed") {
  const auto dir = scratch_dir("tunnel_restart");
  auto t0 = std::chrono::steady_clock::now();
  REQUIRE(run_tunnel(dir / "straight", {}) == 0);
  const double wall_straight = seconds_since(t0);
  CHECK_FALSE(fs::exists(dir / "straight" / "tunnel" / "checkpoint.h5")); // removed when done
  const std::string s = read_text(dir / "straight" / "summary.json");
  // The comparison covers cracks and a relaxation only if the run had them.
  REQUIRE(json_number(s, "n_cracks_after_excavation") > 0);
  const auto stops = stage_stops(s);
  for (const auto& stop : stops) {
    const fs::path out = dir / stop.name;
    t0 = std::chrono::steady_clock::now();
    REQUIRE(run_tunnel(out, {stop.step}) == 130); // as after SIGINT
    const double wall_stop = seconds_since(t0);
    CHECK_FALSE(fs::exists(out / "summary.json"));
    const fs::path ck = out / "tunnel" / "checkpoint.h5";
    REQUIRE(fs::exists(ck));
    const Checkpoint c = Checkpoint::load(ck);
    CHECK(c.attribute("phase") == stop.phase);
    CHECK(c.ints("state/core/step").at(0) == stop.step);
    const auto ck_kb = static_cast<double>(fs::file_size(ck)) / 1024.0;

    if (std::string(stop.name) == "installation") {
      // A damaged or foreign state file: refused, naming it, before any work.
      const std::string good = read_text(ck);
      auto refusal = [&] {
        try {
          (void)run_tunnel(out, {-1, true, false});
        } catch (const Hdf5Error& e) {
          return std::string(e.what());
        }
        return std::string("(accepted)");
      };
      write_text(ck, good.substr(0, good.size() / 2));
      std::string msg = refusal();
      CHECK_MESSAGE(msg.find(ck.string() + ": cannot open the HDF5 file (truncated or corrupt)") !=
                        std::string::npos,
                    msg);
      fs::copy_file(out / "checkpoint.h5", ck, fs::copy_options::overwrite_existing);
      msg = refusal();
      CHECK_MESSAGE(msg.find(ck.string() + ": a Stratum checkpoint but not of a specimen run") !=
                        std::string::npos,
                    msg);
      std::ofstream(ck, std::ios::binary) << good;
    }
    if (std::string(stop.phase) == "coupled_equilibrium") {
      // Another code version: refused, naming both versions and the override (before anything
      // is written: the checkpoint stays), then accepted with it.
      for (const char* f : {"checkpoint.h5", "tunnel/checkpoint.h5"})
        set_code_version(out / f, "0.0.0+git.0123456789ab");
      std::string msg;
      try {
        (void)run_tunnel(out, {-1, true, false});
      } catch (const Hdf5Error& e) {
        msg = e.what();
      }
      INFO(msg);
      CHECK(msg.find((out / "checkpoint.h5").string()) != std::string::npos);
      CHECK(msg.find("written by stratum 0.0.0+git.0123456789ab") != std::string::npos);
      CHECK(msg.find("this is stratum " + code_version()) != std::string::npos);
      CHECK(msg.find("--allow-other-version") != std::string::npos);
      CHECK(fs::exists(ck));
      // The command line refuses alike (exit 2, the message on stderr).
      write_text(dir / "tiny_tunnel.toml", kCase);
      const RunResult cli =
          run_stratum("run " + (dir / "tiny_tunnel.toml").string() + " --out " + out.string() +
                      " --restart " + (out / "checkpoint.h5").string());
      CHECK(cli.exit_code == 2);
      CHECK(cli.output.find("written by stratum 0.0.0+git.0123456789ab") != std::string::npos);
    }
    t0 = std::chrono::steady_clock::now();
    const bool other = std::string(stop.phase) == "coupled_equilibrium";
    REQUIRE(run_tunnel(out, {-1, true, other}) == 0);
    const double wall_resume = seconds_since(t0);
    CHECK_FALSE(fs::exists(ck));
    const std::string diff = differences(dir / "straight", out);
    CHECK_MESSAGE(diff.empty(), std::string(stop.name) << ": " << diff);
    std::printf(
        "tunnel restart: stop in %s (%s) at DEM step %lld (checkpoint %.0f kB): %.1f s to the "
        "stop + %.1f s resumed, straight %.1f s\n",
        stop.phase, stop.name, static_cast<long long>(stop.step), ck_kb, wall_stop, wall_resume,
        wall_straight);
  }
  CHECK(run_stratum("run --help").output.find("--allow-other-version") != std::string::npos);
}

TEST_CASE("tunnel restart: the ring region, stopped in any stage and restarted, equals the "
          "straight run") {
  const auto dir = scratch_dir("tunnel_restart_ring");
  Options straight;
  straight.text = &kRingCase;
  REQUIRE(run_tunnel(dir / "straight", straight) == 0);
  const std::string s = read_text(dir / "straight" / "summary.json");
  REQUIRE(s.find("\"region_shape\": \"ring\"") != std::string::npos);
  const auto stops = stage_stops(s);
  for (const auto& stop : stops) {
    const fs::path out = dir / stop.name;
    Options o = straight;
    o.stop_at_step = stop.step;
    REQUIRE(run_tunnel(out, o) == 130);
    const Checkpoint c = Checkpoint::load(out / "tunnel" / "checkpoint.h5");
    CHECK(c.attribute("phase") == stop.phase);
    // The ring servo's state, not the box servo's (a square run's checkpoint has no ring_reals).
    CHECK(c.doubles("servo/ring_reals").size() == 14);
    o.stop_at_step = -1, o.restart = true;
    REQUIRE(run_tunnel(out, o) == 0);
    const std::string diff = differences(dir / "straight", out);
    CHECK_MESSAGE(diff.empty(), std::string(stop.name) << ": " << diff);
  }
}

TEST_CASE("tunnel restart: stratum run interrupted by SIGINT checkpoints, exits with the resume "
          "command, and resumes to the same outputs") {
  const auto dir = scratch_dir("tunnel_sigint");
  write_text(dir / "case.toml", kCase);
  const std::string case_file = (dir / "case.toml").string();
  const RunResult straight =
      run_stratum("run " + case_file + " --quiet --out " + (dir / "straight").string());
  INFO(straight.output);
  REQUIRE(straight.exit_code == 0);

  // Interrupt once the first periodic checkpoint exists (written atomically: complete once there).
  const auto out = dir / "interrupted";
  const pid_t pid = spawn_stratum({"run", case_file, "--out", out.string()}, dir / "run.log");
  bool started = false;
  for (int k = 0; k < 12000 && !started; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    started = fs::exists(out / "tunnel" / "checkpoint.h5");
  }
  REQUIRE(started);
  REQUIRE(kill(pid, SIGINT) == 0);
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  const std::string log = read_text(dir / "run.log");
  INFO(log);
  REQUIRE(WIFEXITED(status)); // a clean exit, not killed by the signal
  // 130, not 0: the run is seconds long, the first checkpoint comes after 20 ms.
  REQUIRE(WEXITSTATUS(status) == 130);
  CHECK(log.find("Resume with:") != std::string::npos);
  CHECK(log.find("--restart " + (out / "checkpoint.h5").string()) != std::string::npos);
  CHECK_FALSE(fs::exists(out / "summary.json"));
  REQUIRE(fs::exists(out / "tunnel" / "checkpoint.h5"));
  const std::string phase = Checkpoint::load(out / "tunnel" / "checkpoint.h5").attribute("phase");

  const RunResult resumed = run_stratum("run " + case_file + " --quiet --out " + out.string() +
                                        " --restart " + (out / "checkpoint.h5").string());
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  const std::string diff = differences(dir / "straight", out);
  CHECK_MESSAGE(diff.empty(), "stopped in " << phase << ": " << diff);
  std::printf("tunnel restart: SIGINT in stage %s, resumed to the straight run's outputs\n",
              phase.c_str());
}
