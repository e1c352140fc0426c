// ctest-labels: integration
// Checkpoint and restart (issue 7 "Checkpoints", test 2 "restart equivalence";
// checkpoint_state.hpp, stratum/dem/simulation_state.hpp): a small bonded disc loaded N steps
// straight against N/2 steps, a checkpoint through an HDF5 file, a new simulation built from the
// same case, the restart and N/2 more steps, compared bit for bit (every particle array, every
// batch's contact history and bond states, wall contacts, the crack log, the load curve and the
// state captures); a changed case, a corrupt and a foreign checkpoint are refused with clear
// messages; and a `stratum run` child interrupted by SIGINT writes its checkpoint, exits cleanly,
// and resumes to the same summary.json as an uninterrupted run.
#include "checkpoint_state.hpp"
#include "platen_test.hpp"
#include "progress.hpp"
#include "scenario_brazilian.hpp"
#include "scenario_test_util.hpp"
#include "spawn_stratum.hpp"

#include "stratum/dem/bond_installation.hpp"
#include "stratum/dem/genesis.hpp"
#include "stratum/dem/simulation_state.hpp"

#include <doctest/doctest.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

using namespace stratum;
using namespace stratum::driver;
using namespace scenario_test;

namespace {

// An 8 mm jointed disc of the basic rock (~190 particles): large enough for flat joints, smooth
// joints and bond breaks within a few thousand steps, small enough for a second per run.
std::string tiny_disc_case(const std::string& extra) {
  return "kind = \"brazilian\"\n"
         "[rock]\nname = \"basic\"\n"
         "[specimen]\ndiameter = \"8 mm\"\nporosity_tolerance = 0.04\n" +
         extra;
}

struct Specimen {
  BrazilianInputs in;
  dem::Packing packing;
  std::string resolved_case;
};

Specimen make_specimen(const std::string& text) {
  Case c = Case::from_string(text, "tiny.toml");
  (void)c.string("kind"); // read by the scenario registry in `stratum run`
  Specimen s;
  s.in = read_brazilian_inputs(c);
  s.resolved_case = c.resolved_toml();
  dem::GenesisParameters g = s.in.genesis;
  g.seed = static_cast<std::uint64_t>(s.in.seeds.front());
  s.packing = dem::pack_specimen(g);
  return s;
}

// The simulation of the first angle as run_brazilian builds it.
std::unique_ptr<dem::RockSimulation> build(const Specimen& s) {
  dem::RockSpecimenParameters rp;
  rp.particle_contact = s.in.rock.particle_contact;
  rp.flat_joint = s.in.rock.flat_joint;
  rp.installation = s.in.rock.installation;
  rp.smooth_joint = s.in.rock.smooth_joint;
  dem::JointSet js;
  js.angle = s.in.angles.front();
  js.spacing = s.in.rock.joint_spacing;
  js.origin_x = s.in.genesis.center_x;
  js.origin_y = s.in.genesis.center_y;
  rp.joint_sets.push_back(js);
  rp.max_release_steps = s.in.max_release_steps;
  dem::GenesisReport rep = s.packing.report;
  return dem::build_rock_specimen(s.packing, rp, rep);
}

PlatenTestResult load(const Specimen& s, dem::RockSimulation& sim, dem::CrackLog& log,
                      const SpecimenCheckpoint& ck) {
  const auto region =
      dem::StressRegion::circle(s.in.genesis.center_x, s.in.genesis.center_y, s.in.stress_radius);
  return run_platen_test(sim, log, s.in.loading, s.in.genesis.center_x, 0.6 * s.in.genesis.diameter,
                         region, nullptr, nullptr, ck);
}

template <class T> bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Every entry of two archives, bit for bit; returns the names that differ.
std::vector<std::string> archive_differences(const dem::StateArchive& a,
                                             const dem::StateArchive& b) {
  std::vector<std::string> diff;
  auto cmp = [&](const auto& ma, const auto& mb) {
    for (const auto& [name, v] : ma) {
      auto it = mb.find(name);
      if (it == mb.end() || !same_bits(v, it->second))
        diff.push_back(name);
    }
    for (const auto& [name, v] : mb)
      if (!ma.count(name))
        diff.push_back(name + " (only in the second)");
  };
  cmp(a.all_reals(), b.all_reals());
  cmp(a.all_integers(), b.all_integers());
  cmp(a.all_bytes(), b.all_bytes());
  for (const auto& [name, t] : a.all_texts())
    if (!b.has(name) || b.text(name) != t)
      diff.push_back(name);
  return diff;
}

dem::StateArchive full_state(const dem::RockSimulation& sim, const dem::CrackLog& log) {
  dem::StateArchive a;
  sim.save_state(a);
  dem::save_crack_log(log, "cracks/", a);
  return a;
}

bool same_sample(const LoadSample& a, const LoadSample& b) {
  return std::memcmp(&a.step, &b.step, sizeof a.step) == 0 &&
         same_bits(
             std::vector<double>{a.time, a.travel, a.force_top, a.force_bottom, a.force_filtered,
                                 a.force_top_filtered, a.force_bottom_filtered, a.unbalanced_ratio,
                                 a.kinetic, a.strain, a.lateral},
             std::vector<double>{b.time, b.travel, b.force_top, b.force_bottom, b.force_filtered,
                                 b.force_top_filtered, b.force_bottom_filtered, b.unbalanced_ratio,
                                 b.kinetic, b.strain, b.lateral}) &&
         a.n_cracks == b.n_cracks;
}

bool same_capture(const StateCapture& a, const StateCapture& b) {
  if (a.valid != b.valid)
    return false;
  if (!a.valid)
    return true;
  dem::StateArchive pa, pb;
  a.particles.save_state("p/", pa);
  b.particles.save_state("p/", pb);
  return a.step == b.step && a.n_cracks == b.n_cracks &&
         same_bits(
             std::vector<double>{a.force, a.travel, a.time, a.centre_stress.xx, a.centre_stress.yy},
             std::vector<double>{b.force, b.travel, b.time, b.centre_stress.xx,
                                 b.centre_stress.yy}) &&
         archive_differences(pa, pb).empty() && same_bits(a.contacts.fx, b.contacts.fx) &&
         same_bits(a.contacts.bond_state, b.contacts.bond_state);
}

// summary.json without its wall-clock fields (the only ones a restart may change).
std::string without_wall_times(const std::string& json) {
  std::istringstream in(json);
  std::string line, out;
  while (std::getline(in, line))
    if (line.find("wall_s") == std::string::npos)
      out += line + "\n";
  return out;
}

} // namespace

TEST_CASE("restart: N steps straight equal N/2 + checkpoint file + restart + N/2, bit for bit") {
  // Both platen speed controls: the adaptive one carries its own state (platen_test_speed.hpp).
  for (const std::string control : {"constant", "adaptive"}) {
    CAPTURE(control);
    const auto dir = scratch_dir("restart_bitwise_" + control);
    // max_steps = N; f_stop may end the run earlier, which the check below makes visible.
    const Specimen spec =
        make_specimen(tiny_disc_case("[test]\nangles = [\"30 deg\"]\nseeds = [3]\n"
                                     "[loading]\nmax_steps = 4000\nsample_interval = 10\n"
                                     "platen_velocity = \"0.25 m/s\"\nplaten_speed_control = \"" +
                                     control + "\"\n"));
    SpecimenCheckpoint ck;
    ck.enabled = true;
    ck.file = dir / "beta_30" / "seed_3" / "checkpoint.h5";
    ck.specimen = "beta_30/seed_3";
    ck.resolved_case = spec.resolved_case;

    // Straight run, N steps.
    auto sim_a = build(spec);
    dem::CrackLog log_a;
    const auto t0 = std::chrono::steady_clock::now();
    const PlatenTestResult a = load(spec, *sim_a, log_a, SpecimenCheckpoint{});
    const double wall_a =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::int64_t n = a.steps;
    // The comparison covers broken bonds and a load curve past its start only if the run got there.
    REQUIRE(n >= 2000);
    REQUIRE(log_a.n_events() > 0);

    // Interrupted at N/2 (as SIGINT would: checkpoint at the start of a step, no results).
    auto sim_b = build(spec);
    dem::CrackLog log_b;
    SpecimenCheckpoint stop = ck;
    stop.stop_at_step = n / 2;
    const PlatenTestResult b = load(spec, *sim_b, log_b, stop);
    CHECK(b.stop_reason == "interrupted");
    CHECK(b.checkpoint_step == n / 2);
    CHECK(b.curve.size() < a.curve.size());
    REQUIRE(std::filesystem::exists(ck.file));

    // A new simulation built from the same case, restarted from the file, runs the other half.
    auto sim_c = build(spec);
    // On another thread count: the DEM is deterministic for any (simulation.hpp), so a restart may
    // use a different --threads.
    sim_c->settings().n_threads = 2;
    dem::CrackLog log_c;
    SpecimenCheckpoint resume = ck;
    resume.restart = true;
    const PlatenTestResult c = load(spec, *sim_c, log_c, resume);
    CHECK(c.resumed_at_step == n / 2);
    CHECK(c.steps == n);
    CHECK(c.stop_reason == a.stop_reason);
    std::printf("restart: %lld steps straight (%.2f s, %zu particles, %zu cracks, %zu FJ + %zu SJ "
                "contacts), checkpoint at step %lld (%.0f kB), resumed to step %lld\n",
                static_cast<long long>(n), wall_a, sim_a->particles().size(), log_a.n_events(),
                sim_a->batch<dem::FlatJointBatch>().pairs.size(),
                sim_a->batch<dem::SmoothJointBatch>().pairs.size(),
                static_cast<long long>(b.checkpoint_step),
                static_cast<double>(std::filesystem::file_size(ck.file)) / 1024.0,
                static_cast<long long>(c.steps));

    // Bitwise: every array of the state (particles, contacts with history and bond states, walls,
    // wall contacts, neighbour search, step, time, dt, energies, last forces, crack log).
    const auto diff = archive_differences(full_state(*sim_a, log_a), full_state(*sim_c, log_c));
    std::string names;
    for (const auto& d : diff)
      names += d + " ";
    CHECK_MESSAGE(diff.empty(), "state entries that differ: " << names);
    CHECK(sim_a->step_count() == sim_c->step_count());
    // The load curve, the peak and the snapshots.
    REQUIRE(a.curve.size() == c.curve.size());
    std::size_t first_bad = a.curve.size();
    for (std::size_t k = 0; k < a.curve.size() && first_bad == a.curve.size(); ++k)
      if (!same_sample(a.curve[k], c.curve[k]))
        first_bad = k;
    CHECK_MESSAGE(first_bad == a.curve.size(), "load curve differs from row " << first_bad);
    CHECK(same_bits(std::vector<double>{a.peak_force, a.peak_travel},
                    std::vector<double>{c.peak_force, c.peak_travel}));
    CHECK(same_capture(a.half_peak, c.half_peak));
    CHECK(same_capture(a.at_peak, c.at_peak));
    CHECK(same_capture(a.at_stop, c.at_stop));
    CHECK(same_bits(std::vector<double>{a.platen_velocity_peak, a.quasi_static_from_travel},
                    std::vector<double>{c.platen_velocity_peak, c.quasi_static_from_travel}));
  }
}

TEST_CASE("restart: a checkpoint of another case or specimen is refused; a damaged one too") {
  const auto dir = scratch_dir("restart_refuse");
  const Specimen spec = make_specimen(
      tiny_disc_case("[test]\nangles = [\"30 deg\"]\nseeds = [3]\n[loading]\nmax_steps = 400\n"));
  SpecimenCheckpoint ck;
  ck.enabled = true;
  ck.file = dir / "checkpoint.h5";
  ck.specimen = "beta_30/seed_3";
  ck.resolved_case = spec.resolved_case;
  ck.stop_at_step = 100;
  auto sim = build(spec);
  dem::CrackLog log;
  (void)load(spec, *sim, log, ck);
  REQUIRE(std::filesystem::exists(ck.file));
  const Checkpoint file = Checkpoint::load(ck.file);

  SpecimenCheckpoint other = ck;
  other.resolved_case = spec.resolved_case + "[loading]\nf_stop = 0.6\n";
  std::string msg;
  try {
    check_specimen_checkpoint(file, other);
  } catch (const Hdf5Error& e) {
    msg = e.what();
  }
  INFO(msg);
  CHECK(msg.find("another case") != std::string::npos);
  CHECK(msg.find("--allow-changed-case") != std::string::npos);
  CHECK(msg.find(ck.file.string()) != std::string::npos);
  other.allow_changed_case = true;
  CHECK_NOTHROW(check_specimen_checkpoint(file, other));

  SpecimenCheckpoint wrong = ck;
  wrong.specimen = "beta_60/seed_3";
  CHECK_THROWS_WITH_AS(check_specimen_checkpoint(file, wrong),
                       doctest::Contains("checkpoint of specimen 'beta_30/seed_3'"), Hdf5Error);

  // A state of another batch list or of other sizes: the DEM load names the entry.
  dem::StateArchive a = get_archive(file, "state/");
  dem::LinearSimulation lin;
  CHECK_THROWS_WITH_AS(lin.load_state(a), doctest::Contains("batch list"), dem::StateError);
  dem::StateArchive cut;
  for (const auto& [name, v] : a.all_reals())
    cut.put(name, name == "batch/1_flat_joint/model/bend_rotation"
                      ? std::vector<double>(v.begin(), v.end() - 1)
                      : v);
  for (const auto& [name, v] : a.all_integers())
    cut.put(name, v);
  for (const auto& [name, v] : a.all_bytes())
    cut.put(name, v);
  for (const auto& [name, v] : a.all_texts())
    cut.put_text(name, v);
  auto sim2 = build(spec);
  CHECK_THROWS_WITH_AS(sim2->load_state(cut),
                       doctest::Contains("'batch/1_flat_joint/model/bend_rotation' has"),
                       dem::StateError);

  // Damage after writing: the content hash catches it (flip one byte of the largest dataset's
  // payload, found by its bytes in the file).
  std::string bytes = read_text(ck.file);
  const auto& x = file.doubles("state/particles/x");
  const std::string needle(reinterpret_cast<const char*>(x.data()), x.size() * sizeof(double));
  const auto pos = bytes.find(needle);
  REQUIRE(pos != std::string::npos);
  bytes[pos + 3] = static_cast<char>(bytes[pos + 3] ^ 0x10);
  const auto damaged = dir / "damaged.h5";
  std::ofstream(damaged, std::ios::binary) << bytes;
  CHECK_THROWS_WITH_AS(Checkpoint::load(damaged), doctest::Contains("damaged"), Hdf5Error);
}

namespace {} // namespace

TEST_CASE("restart: stratum run interrupted by SIGINT checkpoints, exits, and resumes to the same "
          "summary.json") {
  const auto dir = scratch_dir("restart_sigint");
  // Two specimens of at most 8000 loading steps each (~1 s each; several on a loaded machine), with
  // periodic checkpoints every 10 ms of wall time (every 256 steps at most): the first one shows
  // the test that the loading has started.
  const std::string text =
      tiny_disc_case("[test]\nangles = [\"0 deg\", \"60 deg\"]\nseeds = [2]\n"
                     "[loading]\nplaten_velocity = \"0.25 m/s\"\nmax_steps = 8000\n"
                     "[output]\nvtk = false\ncheckpoint_interval = \"10 ms\"\n");
  write_text(dir / "case.toml", text);
  const std::string case_file = (dir / "case.toml").string();
  const char* specimens[] = {"beta_00/seed_2", "beta_60/seed_2"};

  const auto t0 = std::chrono::steady_clock::now();
  const RunResult straight =
      run_stratum("run " + case_file + " --out " + (dir / "straight").string() + " --threads 1");
  const double wall_straight =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(straight.output);
  REQUIRE(straight.exit_code == 0);
  for (const char* d : specimens) {
    CHECK_FALSE(std::filesystem::exists(dir / "straight" / d / "checkpoint.h5"));
    CHECK(std::filesystem::exists(dir / "straight" / d / "results.h5"));
  }

  // Interrupt once the first disc's first periodic checkpoint exists (written atomically, so it is
  // complete once it is there): its loading has started, and it has thousands of steps to go.
  const auto out = dir / "interrupted";
  const pid_t pid = spawn_stratum({"run", case_file, "--out", out.string(), "--threads", "1"},
                                  dir / "interrupted.log");
  bool loading = false;
  for (int k = 0; k < 12000 && !loading; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    loading = std::filesystem::exists(out / specimens[0] / "checkpoint.h5");
  }
  REQUIRE(loading);
  REQUIRE(kill(pid, SIGINT) == 0);
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  const std::string log = read_text(dir / "interrupted.log");
  INFO(log);
  REQUIRE(WIFEXITED(status)); // a clean exit, not killed by the signal
  CHECK(WEXITSTATUS(status) == 130);
  CHECK(log.find("Resume with:") != std::string::npos);
  CHECK(log.find("--restart " + (out / "checkpoint.h5").string()) != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out / "summary.json"));
  REQUIRE(std::filesystem::exists(out / "checkpoint.h5"));
  // The specimen under loading has its checkpoint (and no results); the other one has either its
  // results (done before the signal) or nothing (not started).
  std::filesystem::path spec_ck;
  for (const char* d : specimens)
    if (std::filesystem::exists(out / d / "checkpoint.h5"))
      spec_ck = out / d / "checkpoint.h5";
  REQUIRE_FALSE(spec_ck.empty());
  CHECK_FALSE(std::filesystem::exists(spec_ck.parent_path() / "results.h5"));
  const Checkpoint sc = Checkpoint::load(spec_ck);
  const std::int64_t at = sc.ints("platen/integers").at(0);
  std::printf("restart: straight run %.1f s; SIGINT checkpoint of %s at loading step %lld\n",
              wall_straight, spec_ck.parent_path().lexically_relative(out).string().c_str(),
              static_cast<long long>(at));
  CHECK(at > 0); // interrupted during the loading, not before it

  // Refusals (before any work): a changed case, a corrupt file, a foreign file, a specimen file.
  const RunResult changed =
      run_stratum("run " + case_file + " --set loading.f_stop=0.6 --out " + out.string() +
                  " --restart " + (out / "checkpoint.h5").string());
  CHECK(changed.exit_code == 2);
  CHECK(changed.output.find("another case") != std::string::npos);
  CHECK(changed.output.find("f_stop") != std::string::npos); // quotes the differing line
  write_text(dir / "garbage.h5", "this is not HDF5\n");
  const RunResult garbage = run_stratum("run " + case_file + " --out " + out.string() +
                                        " --restart " + (dir / "garbage.h5").string());
  CHECK(garbage.exit_code == 2);
  CHECK(garbage.output.find("garbage.h5") != std::string::npos);
  CHECK(garbage.output.find("not an HDF5 file") != std::string::npos);
  const RunResult foreign =
      run_stratum("run " + case_file + " --out " + out.string() + " --restart " +
                  (dir / "straight" / specimens[0] / "results.h5").string());
  CHECK(foreign.exit_code == 2);
  CHECK(foreign.output.find("not a Stratum checkpoint") != std::string::npos);
  const RunResult specimen =
      run_stratum("run " + case_file + " --out " + out.string() + " --restart " + spec_ck.string());
  CHECK(specimen.exit_code == 2);
  CHECK(specimen.output.find("a specimen checkpoint") != std::string::npos);
  CHECK(std::filesystem::exists(spec_ck)); // refusals leave the checkpoints alone

  // Resume: the same summary.json as the uninterrupted run (apart from wall-clock times).
  const RunResult resumed =
      run_stratum("run " + case_file + " --out " + out.string() + " --restart " +
                  (out / "checkpoint.h5").string() + " --threads 1");
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK_FALSE(std::filesystem::exists(spec_ck)); // finished: its checkpoint is removed
  const std::string s1 = without_wall_times(read_text(dir / "straight" / "summary.json"));
  const std::string s2 = without_wall_times(read_text(out / "summary.json"));
  CHECK(s1.size() > 500);
  CHECK(s1 == s2);
  // The per-disc histories too (written whole from the restored samples).
  for (const char* d : specimens)
    CHECK_MESSAGE(read_text(dir / "straight" / d / "load_curve.csv") ==
                      read_text(out / d / "load_curve.csv"),
                  d);
}

TEST_CASE("results.h5 of a specimen: every history column and final field with its unit") {
  const auto dir = scratch_dir("restart_results_h5");
  const Specimen spec = make_specimen(
      tiny_disc_case("[test]\nangles = [\"30 deg\"]\nseeds = [3]\n[loading]\nmax_steps = 3000\n"
                     "platen_velocity = \"0.25 m/s\"\n"));
  auto sim = build(spec);
  dem::CrackLog log;
  const PlatenTestResult r = load(spec, *sim, log, SpecimenCheckpoint{});
  REQUIRE(log.n_events() > 0);
  write_platen_outputs(dir, r, log, false, 1e-4, ResultsMeta{spec.resolved_case, 3});
  Hdf5Reader h(dir / "results.h5");
  CHECK(h.string_attribute("/meta", "format") == "stratum-results");
  CHECK(h.string_dataset("/meta/resolved_case") == spec.resolved_case);
  CHECK(h.string_attribute("/meta", "code_version") == code_version());
  // Histories: the samples of the run, bit for bit, each with its SI unit.
  const std::pair<const char*, const char*> columns[] = {{"step", "1"},
                                                         {"time", "s"},
                                                         {"travel", "m"},
                                                         {"force_top", "N/m"},
                                                         {"force_bottom", "N/m"},
                                                         {"force_filtered", "N/m"},
                                                         {"force_top_filtered", "N/m"},
                                                         {"force_bottom_filtered", "N/m"},
                                                         {"unbalanced_ratio", "1"},
                                                         {"kinetic_energy", "J/m"},
                                                         {"strain_energy", "J/m"},
                                                         {"n_cracks", "1"},
                                                         {"lateral_strain", "1"}};
  for (const auto& [name, unit] : columns) {
    const std::string path = std::string("/history/") + name;
    CHECK_MESSAGE(h.string_attribute(path, "unit") == unit, name);
    CHECK_MESSAGE(h.doubles(path).size() == r.curve.size(), name);
  }
  std::vector<double> force, kinetic;
  for (const auto& s : r.curve)
    force.push_back(s.force_filtered), kinetic.push_back(s.kinetic);
  CHECK(same_bits(h.doubles("/history/force_filtered"), force));
  CHECK(same_bits(h.doubles("/history/kinetic_energy"), kinetic));
  // Final state: shapes, units and values against the capture at the stop and the crack log.
  const dem::ParticleStore& p = r.at_stop.particles;
  std::vector<std::uint64_t> shape;
  const auto pos = h.doubles("/final/particles/position", &shape);
  REQUIRE(shape.size() == 2);
  CHECK(shape[0] == p.size());
  CHECK(shape[1] == 2);
  CHECK(pos[2 * 7 + 1] == p.y[7]);
  const std::pair<const char*, const char*> finals[] = {{"particles/position", "m"},
                                                        {"particles/radius", "m"},
                                                        {"particles/velocity", "m/s"},
                                                        {"particles/displacement", "m"},
                                                        {"particles/angular_velocity", "rad/s"},
                                                        {"particles/force", "N/m"},
                                                        {"particles/id", "1"},
                                                        {"contacts/normal_force", "N/m"},
                                                        {"contacts/shear_force", "N/m"},
                                                        {"contacts/id1", "1"},
                                                        {"contacts/bond_state", "1"},
                                                        {"walls/force", "N/m"},
                                                        {"walls/displacement", "m"},
                                                        {"cracks/position", "m"},
                                                        {"cracks/time", "s"},
                                                        {"cracks/type", "1"},
                                                        {"peak_force", "N/m"},
                                                        {"peak_travel", "m"},
                                                        {"time", "s"},
                                                        {"crack_counts", "1"}};
  for (const auto& [name, unit] : finals)
    CHECK_MESSAGE(h.string_attribute(std::string("/final/") + name, "unit") == unit, name);
  CHECK(same_bits(h.doubles("/final/particles/radius"), p.radius));
  CHECK(h.doubles("/final/peak_force").at(0) == r.peak_force);
  CHECK(h.ints("/final/cracks/type").size() == log.n_events());
  CHECK(h.doubles("/final/cracks/time").back() == log.events().back().time);
  std::int64_t total = 0;
  for (std::int64_t k : h.ints("/final/crack_counts"))
    total += k;
  CHECK(total == static_cast<std::int64_t>(log.n_events()));
  // The platens: the top one is pushed up by the specimen (compression), its reaction down.
  CHECK(h.doubles("/final/walls/force").at(1) > 0.0);
}
