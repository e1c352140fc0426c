// ctest-labels: unit robustness
// HDF5 output (issue 7 test 4): round trip of every field with its unit and of a checkpoint, bit
// for bit; a missing, foreign, truncated, other-version or damaged checkpoint gives a clear error;
// (test 3) a process killed while rewriting results.h5 leaves the previous file readable.
#include <doctest/doctest.h>

#include "hdf5_output.hpp"

#include <hdf5.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

using namespace stratum::driver;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const char* name) {
  fs::path d = fs::temp_directory_path() /
               (std::string("stratum_h5_") + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

template <typename T> bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

template <typename F> std::string error_of(F&& f) {
  try {
    f();
  } catch (const Hdf5Error& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST_CASE("results file: histories, final fields and meta round-trip with units") {
  const fs::path dir = fresh_dir("results");
  const fs::path file = dir / "results.h5";
  ResultsFile rf(file);
  rf.set_meta("kind = \"brazilian\"\nseed = 42\n", 42);
  rf.define_history({{"step", "1"},
                     {"time", "s"},
                     {"unbalanced_ratio", "1"},
                     {"kinetic_energy", "J/m"},
                     {"n_cracks", "1"},
                     {"platen_force_top", "N/m"}});
  rf.append_history(std::vector<double>{0, 0.0, 1.0, 0.0, 0, 0.0});
  rf.append_history(std::vector<double>{1000, 1e-5, 3.3e-3, 1.25e-7, 4, -1.5e4});
  rf.write(); // written after each output: the file is complete at every point
  CHECK(Hdf5Reader(file).doubles("/history/time").size() == 2);
  rf.append_history(std::vector<double>{2000, 2e-5, 1.1e-3, 2.5e-7, 17, -3.1e4});
  const std::vector<double> radius{2.5e-4, 3.0e-4, 2.75e-4};
  const std::vector<double> velocity{1, 2, 3, 4, 5, 6}; // (3, 2)
  const std::vector<std::int64_t> ids{7, 8, 9};
  rf.set_final("particles/radius", radius, "m");
  rf.set_final("particles/velocity", velocity, "m/s", 2);
  rf.set_final("particles/id", ids);
  rf.write();
  CHECK(rf.n_history_rows() == 3);

  Hdf5Reader r(file);
  CHECK(r.string_attribute("/meta", "format") == "stratum-results");
  CHECK(r.int_attribute("/meta", "format_version") == 1);
  CHECK(r.string_attribute("/meta", "code_version") == code_version());
  CHECK(r.int_attribute("/meta", "seed") == 42);
  CHECK(r.string_dataset("/meta/resolved_case") == "kind = \"brazilian\"\nseed = 42\n");
  CHECK(r.doubles("/history/step") == std::vector<double>{0, 1000, 2000});
  CHECK(r.doubles("/history/kinetic_energy") == std::vector<double>{0.0, 1.25e-7, 2.5e-7});
  CHECK(r.doubles("/history/platen_force_top") == std::vector<double>{0.0, -1.5e4, -3.1e4});
  CHECK(r.string_attribute("/history/time", "unit") == "s");
  CHECK(r.string_attribute("/history/kinetic_energy", "unit") == "J/m");
  CHECK(r.string_attribute("/history/platen_force_top", "unit") == "N/m");
  CHECK(r.doubles("/final/particles/radius") == radius);
  std::vector<std::uint64_t> shape;
  CHECK(r.doubles("/final/particles/velocity", &shape) == velocity);
  CHECK(shape == std::vector<std::uint64_t>{3, 2});
  CHECK(r.string_attribute("/final/particles/velocity", "unit") == "m/s");
  CHECK(r.ints("/final/particles/id") == ids);
  CHECK(r.string_attribute("/final/particles/id", "unit") == "1");
  CHECK(r.dataset_paths("/final") == std::vector<std::string>{"/final/particles/id",
                                                              "/final/particles/radius",
                                                              "/final/particles/velocity"});
  // Reading a dataset as the wrong type is an error, not a silent conversion.
  CHECK(error_of([&] { (void)r.ints("/final/particles/radius"); }).find("is not int64") !=
        std::string::npos);
  CHECK(error_of([&] { (void)r.doubles("/final/nothing"); }).find("no dataset '/final/nothing'") !=
        std::string::npos);
  CHECK_THROWS_AS(rf.append_history(std::vector<double>{1.0}), std::invalid_argument);
  CHECK_THROWS_AS(rf.define_history({{"x", "1"}}), std::logic_error);
  fs::remove_all(dir);
}

TEST_CASE("checkpoint: every entry type round-trips bit for bit") {
  const fs::path dir = fresh_dir("ckpt");
  Checkpoint c;
  const std::vector<double> d{0.1,
                              -0.0,
                              1e-310,
                              std::numeric_limits<double>::max(),
                              std::numeric_limits<double>::quiet_NaN(),
                              -std::numeric_limits<double>::infinity()};
  const std::vector<std::int64_t> i{std::numeric_limits<std::int64_t>::min(), -1, 0,
                                    std::numeric_limits<std::int64_t>::max()};
  const std::vector<std::uint8_t> u{0, 1, 2, 255};
  c.put("particles/x", d);
  c.put("contacts/flat_joint/history", std::vector<double>{});
  c.put("contacts/pair", i);
  c.put("contacts/bond_state", u);
  c.put("step", std::vector<std::int64_t>{123456});
  const std::string big(200000, 'r'); // larger than HDF5's 64 kB attribute limit
  c.set_attribute("resolved_case", big);
  c.set_attribute("rng_state", "");
  c.set_attribute("note", "\u03b2 = 45\u00b0\nline 2");
  const fs::path file = dir / "checkpoint.h5";
  c.save(file);

  const Checkpoint b = Checkpoint::load(file);
  CHECK(b.names() == c.names());
  CHECK(same_bits(b.doubles("particles/x"), d)); // NaN and -0.0 included
  CHECK(b.doubles("contacts/flat_joint/history").empty());
  CHECK(b.ints("contacts/pair") == i);
  CHECK(b.bytes("contacts/bond_state") == u);
  CHECK(b.ints("step") == std::vector<std::int64_t>{123456});
  CHECK(b.attribute("resolved_case") == big);
  CHECK(b.attribute("rng_state").empty());
  CHECK(b.attribute("note") == "\u03b2 = 45\u00b0\nline 2");
  CHECK(b.content_hash() == c.content_hash());
  CHECK(error_of([&] { (void)b.ints("particles/x"); }) ==
        file.string() + ": dataset 'particles/x' is float64, expected int64");
  CHECK(error_of([&] { (void)b.doubles("walls/x"); }).find("missing dataset 'walls/x'") !=
        std::string::npos);
  CHECK(error_of([&] { (void)b.attribute("seed"); }).find("missing attribute 'seed'") !=
        std::string::npos);
  CHECK_THROWS_AS(c.put("/abs", std::vector<double>{}), std::invalid_argument);
  CHECK_THROWS_AS(c.put("a//b", std::vector<double>{}), std::invalid_argument);
  fs::remove_all(dir);
}

TEST_CASE("a missing, foreign, truncated, other-version or damaged checkpoint is a clear error") {
  const fs::path dir = fresh_dir("bad");
  Checkpoint c;
  // A distinctive bit pattern to find in the file and damage.
  c.put("particles/x", std::vector<double>(64, 1.2345678901234567e-67));
  c.set_attribute("resolved_case", "kind = \"ucs\"\n");
  const fs::path good = dir / "good.h5";
  c.save(good);
  const std::string bytes = slurp(good);

  CHECK(error_of([&] { Checkpoint::load(dir / "none.h5"); }) ==
        (dir / "none.h5").string() + ": no such file");

  spit(dir / "foreign.h5", "kind = \"brazilian\"\n# a TOML file given as --restart\n");
  CHECK(error_of([&] {
          Checkpoint::load(dir / "foreign.h5");
        }).find("not an HDF5 file (no HDF5 signature") != std::string::npos);

  spit(dir / "truncated.h5", bytes.substr(0, bytes.size() / 2));
  // HDF5 finds the end-of-file address beyond the file's end and refuses to open it.
  CHECK(error_of([&] { Checkpoint::load(dir / "truncated.h5"); }) ==
        (dir / "truncated.h5").string() + ": cannot open the HDF5 file (truncated or corrupt)");

  spit(dir / "tiny.h5", bytes.substr(0, 200));
  CHECK_FALSE(error_of([&] { Checkpoint::load(dir / "tiny.h5"); }).empty());

  ResultsFile rf(dir / "results.h5"); // an HDF5 file of ours, but not a checkpoint
  rf.write();
  CHECK(error_of([&] { Checkpoint::load(dir / "results.h5"); }) ==
        (dir / "results.h5").string() +
            ": an HDF5 file but not a Stratum checkpoint (no 'format' attribute)");

  {
    // Another program's file with a format tag, and a checkpoint of a future format version.
    for (auto [name, tag, version] : {std::tuple{"other.h5", "other-code", 1LL},
                                      std::tuple{"future.h5", "stratum-checkpoint", 2LL}}) {
      hid_t f = H5Fcreate((dir / name).c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
      hid_t str = H5Tcopy(H5T_C_S1);
      H5Tset_size(str, std::strlen(tag) + 1);
      hid_t sp = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(f, "format", str, sp, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, str, tag);
      H5Aclose(a);
      long long v = version;
      a = H5Acreate2(f, "format_version", H5T_NATIVE_LLONG, sp, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, H5T_NATIVE_LLONG, &v);
      H5Aclose(a);
      H5Sclose(sp);
      H5Tclose(str);
      H5Fclose(f);
    }
  }
  CHECK(error_of([&] { Checkpoint::load(dir / "other.h5"); }) ==
        (dir / "other.h5").string() +
            ": not a Stratum checkpoint (format 'other-code', expected 'stratum-checkpoint')");
  CHECK(error_of([&] { Checkpoint::load(dir / "future.h5"); }) ==
        (dir / "future.h5").string() +
            ": checkpoint format version 2, this build of stratum reads version 1");

  // Flip one byte inside the stored doubles: HDF5 still opens the file, the hash catches it.
  double pattern = 1.2345678901234567e-67;
  const std::string needle(reinterpret_cast<const char*>(&pattern), sizeof pattern);
  const std::size_t at = bytes.find(needle);
  REQUIRE(at != std::string::npos);
  std::string damaged = bytes;
  damaged[at + 3] = static_cast<char>(damaged[at + 3] ^ 0x10);
  spit(dir / "damaged.h5", damaged);
  CHECK(error_of([&] { Checkpoint::load(dir / "damaged.h5"); }) ==
        (dir / "damaged.h5").string() +
            ": checkpoint is damaged: the content hash does not match the data");
  CHECK_NOTHROW(Checkpoint::load(good));
  fs::remove_all(dir);
}

TEST_CASE("a process killed while rewriting results.h5 leaves the previous file readable") {
  const fs::path dir = fresh_dir("kill");
  const fs::path file = dir / "results.h5";
  ResultsFile rf(file);
  rf.define_history({{"step", "1"}, {"time", "s"}});
  rf.append_history(std::vector<double>{0, 0.0});
  rf.write();
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    // Rewrites with a growing history and a large final field until killed.
    const std::vector<double> big(400000, 1.0);
    for (int i = 1;; ++i) {
      rf.append_history(std::vector<double>{static_cast<double>(i), 1e-6 * i});
      rf.set_final("particles/x", big, "m");
      rf.write();
    }
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    try {
      if (Hdf5Reader(file).doubles("/history/step").size() >= 4)
        break;
    } catch (const Hdf5Error&) {
      FAIL("results.h5 unreadable while being rewritten");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(23));
  ::kill(child, SIGKILL);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFSIGNALED(status));
  Hdf5Reader r(file);
  const auto steps = r.doubles("/history/step");
  const auto times = r.doubles("/history/time");
  CHECK(steps.size() >= 4);
  CHECK(times.size() == steps.size());
  CHECK(steps.back() == static_cast<double>(steps.size() - 1));
  CHECK(r.doubles("/final/particles/x").size() == 400000);
  MESSAGE("history rows in the surviving file: " << steps.size());
  fs::remove_all(dir);
}

TEST_CASE("resume keeps the rows up to the checkpoint step, in the original column order") {
  const fs::path dir = fresh_dir("resume");
  const fs::path file = dir / "results.h5";
  {
    ResultsFile rf(file);
    rf.set_meta("kind = \"ucs\"\n", 9);
    // Not in name order on purpose: rows are written in this order.
    rf.define_history({{"time", "s"}, {"step", "1"}, {"axial_stress", "Pa"}});
    for (int i = 0; i < 5; ++i)
      rf.append_history(std::vector<double>{1e-6 * i, 100.0 * i, -1e5 * i});
    const std::vector<double> xy{1, 2, 3, 4};
    const std::vector<std::int64_t> ids{3, 4};
    rf.set_final("particles/xy", xy, "m", 2);
    rf.set_final("particles/id", ids);
    rf.write();
  }
  ResultsFile rf = ResultsFile::resume(file, 200.0); // checkpoint at step 200: rows 0, 100, 200
  CHECK(rf.n_history_rows() == 3);
  REQUIRE(rf.history_columns().size() == 3);
  CHECK(rf.history_columns()[0].name == "time");
  CHECK(rf.history_columns()[2].unit == "Pa");
  CHECK(rf.history("step") == std::vector<double>{0, 100, 200});
  // The scenario's normal start-up defines the same columns again: accepted.
  CHECK_NOTHROW(rf.define_history({{"time", "s"}, {"step", "1"}, {"axial_stress", "Pa"}}));
  CHECK_THROWS_AS(rf.define_history({{"step", "1"}, {"time", "s"}, {"axial_stress", "Pa"}}),
                  std::logic_error);
  rf.append_history(std::vector<double>{3e-6, 300.0, -3e5});
  rf.write();
  Hdf5Reader r(file);
  CHECK(r.doubles("/history/step") == std::vector<double>{0, 100, 200, 300});
  CHECK(r.doubles("/history/axial_stress") == std::vector<double>{0.0, -1e5, -2e5, -3e5});
  CHECK(r.string_dataset("/meta/resolved_case") == "kind = \"ucs\"\n");
  CHECK(r.int_attribute("/meta", "seed") == 9);
  std::vector<std::uint64_t> shape;
  CHECK(r.doubles("/final/particles/xy", &shape) == std::vector<double>{1, 2, 3, 4});
  CHECK(shape == std::vector<std::uint64_t>{2, 2});
  CHECK(r.ints("/final/particles/id") == std::vector<std::int64_t>{3, 4});
  CHECK(ResultsFile::resume(dir / "none.h5", 1.0).n_history_rows() == 0);
  Checkpoint c;
  c.save(dir / "ckpt.h5");
  CHECK(error_of([&] {
          (void)ResultsFile::resume(dir / "ckpt.h5", 1.0);
        }).find("not a Stratum results file") != std::string::npos);
  fs::remove_all(dir);
}
