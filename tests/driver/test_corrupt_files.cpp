// ctest-labels: robustness
// Corrupt or foreign checkpoints and results files (issue 9 "Bad input"): a truncated .h5, random
// bytes named .h5, valid HDF5 files that are not Stratum checkpoints (a results file, another
// program's file, a checkpoint without its hash, with a dataset of a foreign type, with a format
// attribute of the wrong type), a directory, and a checkpoint or results file with one byte flipped
// at each of several hundred positions (superblock, object headers, names, data). Each load ends
// in the stored content or an Hdf5Error that names the file — never a crash, a hang or different
// content. Loads of damaged bytes run in a child process, so a crash inside the HDF5 library
// shows as a failed check instead of ending the test.
#include <doctest/doctest.h>

#include "hdf5_output.hpp"

#include <hdf5.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

using namespace stratum::driver;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("stratum_corrupt_" + name + "_" + std::to_string(::getpid()));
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

template <typename F> std::string error_of(F&& f) {
  try {
    f();
  } catch (const Hdf5Error& e) {
    return e.what();
  }
  return "";
}

// A checkpoint with every entry type, as a scenario writes one.
Checkpoint sample_checkpoint() {
  Checkpoint c;
  std::vector<double> x(200);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = 1e-3 * static_cast<double>(i) + 0.5;
  c.put("particles/x", x);
  c.put("particles/id", std::vector<std::int64_t>{4, 8, 15, 16, 23, 42});
  c.put("contacts/broken", std::vector<std::uint8_t>{0, 1, 1, 0, 1});
  c.set_attribute("resolved_case", "kind = \"ucs\"\n[rock]\nname = \"slate\"\n");
  c.set_attribute("rng", "123456789 987654321");
  return c;
}

// How a load of a damaged file ended (in a child process).
enum class Ending { loaded_same, clear_error, loaded_different, other_exception, crashed };

struct ChildResult {
  Ending ending = Ending::crashed;
  int signal = 0;
  std::string message;
};

// Runs `load` in a child: 0 when it returns the original content (`same` says so), 3 for an
// Hdf5Error naming `file` (message sent back through a pipe), 4 for different content, 5 for any
// other exception; a signal is a crash.
ChildResult in_child(const std::function<bool()>& load, const fs::path& file) {
  int fd[2];
  REQUIRE(::pipe(fd) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(fd[0]);
    // A load that loops on damaged metadata ends by SIGALRM and counts as a crash (loads take
    // milliseconds; 30 s leaves room for a sanitizer build on a busy machine).
    ::alarm(30);
    int code = 5;
    std::string msg;
    try {
      code = load() ? 0 : 4;
    } catch (const Hdf5Error& e) {
      msg = e.what();
      code = msg.find(file.string()) != std::string::npos ? 3 : 5;
    } catch (const std::exception& e) {
      msg = std::string("other exception: ") + e.what();
    }
    if (!msg.empty() && ::write(fd[1], msg.data(), msg.size()) < 0)
      code = 5;
    ::close(fd[1]);
    ::_exit(code);
  }
  ::close(fd[1]);
  ChildResult r;
  char buf[512];
  for (ssize_t n; (n = ::read(fd[0], buf, sizeof buf)) > 0;)
    r.message.append(buf, static_cast<std::size_t>(n));
  ::close(fd[0]);
  int st = 0;
  ::waitpid(pid, &st, 0);
  if (WIFSIGNALED(st)) {
    r.signal = WTERMSIG(st);
    return r;
  }
  switch (WEXITSTATUS(st)) {
  case 0:
    r.ending = Ending::loaded_same;
    break;
  case 3:
    r.ending = Ending::clear_error;
    break;
  case 4:
    r.ending = Ending::loaded_different;
    break;
  default:
    r.ending = Ending::other_exception;
  }
  return r;
}

bool same_checkpoint(const Checkpoint& a, const Checkpoint& b) {
  if (a.names() != b.names() || a.attribute_names() != b.attribute_names())
    return false;
  for (const auto& n : a.attribute_names())
    if (a.attribute(n) != b.attribute(n))
      return false;
  // The content hash covers every dataset's name and bytes.
  return a.content_hash() == b.content_hash();
}

// Positions to damage: every byte of the first 256 (superblock and root group headers), then 400
// spread evenly over the rest (object headers, names, heaps, data): ~650 loads, a few seconds.
std::vector<std::size_t> flip_positions(std::size_t size) {
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < std::min<std::size_t>(256, size); ++i)
    at.push_back(i);
  if (size > 256) {
    for (std::size_t k = 0; k < 400; ++k)
      at.push_back(256 + (size - 256) * k / 400);
  }
  return at;
}

// Writes a small HDF5 file by hand (another program's file, or a damaged checkpoint layout).
struct RawFile {
  hid_t f;
  explicit RawFile(const fs::path& p)
      : f(H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)) {
    REQUIRE(f >= 0);
  }
  ~RawFile() { H5Fclose(f); }
  RawFile(const RawFile&) = delete;
  RawFile& operator=(const RawFile&) = delete;
  void string_attribute(const char* name, const std::string& value) {
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, value.size() + 1);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, t, value.c_str());
    H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
  }
  void int_attribute(const char* name, long long v) {
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, name, H5T_NATIVE_LLONG, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_LLONG, &v);
    H5Aclose(a);
    H5Sclose(s);
  }
  void float_dataset(const char* path, const std::vector<float>& v) {
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    const hsize_t n = v.size();
    hid_t s = H5Screate_simple(1, &n, nullptr);
    hid_t d = H5Dcreate2(f, path, H5T_NATIVE_FLOAT, s, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(d);
    H5Sclose(s);
    H5Pclose(lcpl);
  }
};

} // namespace

TEST_CASE("truncated, random, foreign and directory checkpoints give a clear error") {
  const fs::path dir = fresh_dir("ckpt");
  const Checkpoint original = sample_checkpoint();
  const fs::path good = dir / "good.h5";
  original.save(good);
  const std::string bytes = slurp(good);
  REQUIRE(same_checkpoint(Checkpoint::load(good), original));

  auto expect_error = [&](const fs::path& p, const std::string& reason) {
    INFO(p.string());
    const ChildResult r =
        in_child([&] { return same_checkpoint(Checkpoint::load(p), original); }, p);
    CHECK_MESSAGE(r.signal == 0, "crashed with signal " << r.signal);
    CHECK_MESSAGE(r.ending == Ending::clear_error, r.message);
    CHECK_MESSAGE(r.message.find(reason) != std::string::npos, r.message);
  };

  // Truncated at several lengths: a copy that stopped early.
  for (const std::size_t n : {std::size_t{0}, std::size_t{7}, std::size_t{8}, std::size_t{100},
                              bytes.size() / 4, bytes.size() / 2, bytes.size() - 1}) {
    const fs::path p = dir / ("truncated_" + std::to_string(n) + ".h5");
    spit(p, bytes.substr(0, n));
    // HDF5 reports a file shorter than its end-of-file address (or without a signature).
    expect_error(p, ": ");
  }
  // Random bytes, with and without the HDF5 signature in front.
  std::mt19937 rng(2024); // fixed seed: the same files every run
  std::uniform_int_distribution<int> byte(0, 255);
  std::string noise(4096, '\0');
  for (auto& ch : noise)
    ch = static_cast<char>(byte(rng));
  spit(dir / "random.h5", noise);
  expect_error(dir / "random.h5", "not an HDF5 file");
  spit(dir / "signature_then_noise.h5", bytes.substr(0, 8) + noise);
  expect_error(dir / "signature_then_noise.h5", ": ");
  // A TOML case file given as the checkpoint.
  spit(dir / "case.h5", "kind = \"brazilian\"\n[rock]\nname = \"basic\"\n");
  expect_error(dir / "case.h5", "not an HDF5 file");

  // Valid HDF5 files that are not Stratum checkpoints.
  ResultsFile results(dir / "results.h5");
  results.set_meta("kind = \"ucs\"\n", 1);
  results.define_history({{"step", "1"}, {"time", "s"}});
  results.append_history(std::vector<double>{1.0, 1e-6});
  results.write();
  expect_error(dir / "results.h5", "not a Stratum checkpoint");
  {
    RawFile other(dir / "other.h5");
    other.float_dataset("/data/x", {1.0F, 2.0F});
  }
  expect_error(dir / "other.h5", "not a Stratum checkpoint");
  {
    RawFile no_hash(dir / "no_hash.h5");
    no_hash.string_attribute("format", "stratum-checkpoint");
    no_hash.int_attribute("format_version", 1);
  }
  expect_error(dir / "no_hash.h5", "content_hash");
  {
    RawFile float32(dir / "float32.h5");
    float32.string_attribute("format", "stratum-checkpoint");
    float32.int_attribute("format_version", 1);
    float32.int_attribute("content_hash", 0);
    float32.float_dataset("/data/x", {1.0F});
  }
  expect_error(dir / "float32.h5", "type a checkpoint never holds");
  {
    RawFile int_tag(dir / "int_tag.h5");
    int_tag.int_attribute("format", 7);
    int_tag.int_attribute("format_version", 1);
  }
  expect_error(dir / "int_tag.h5", "format");
  {
    RawFile string_version(dir / "string_version.h5");
    string_version.string_attribute("format", "stratum-checkpoint");
    string_version.string_attribute("format_version", "1");
  }
  expect_error(dir / "string_version.h5", "format_version");

  // A directory where the file should be.
  fs::create_directories(dir / "a_directory.h5");
  expect_error(dir / "a_directory.h5", "is a directory");
  fs::remove_all(dir);
}

TEST_CASE("a checkpoint with one flipped byte loads unchanged or gives a clear error") {
  const fs::path dir = fresh_dir("flip");
  const Checkpoint original = sample_checkpoint();
  const fs::path good = dir / "good.h5";
  original.save(good);
  const std::string bytes = slurp(good);
  const fs::path p = dir / "flipped.h5";
  int n_error = 0, n_same = 0, n_bad = 0;
  for (const std::size_t at : flip_positions(bytes.size())) {
    std::string damaged = bytes;
    // 0x5a flips four bits: a sign, an exponent, a length or an address changes for sure.
    damaged[at] = static_cast<char>(damaged[at] ^ 0x5a);
    spit(p, damaged);
    const ChildResult r =
        in_child([&] { return same_checkpoint(Checkpoint::load(p), original); }, p);
    INFO("byte " << at << " of " << bytes.size() << ": " << r.message);
    CHECK_MESSAGE(r.signal == 0, "crashed with signal " << r.signal);
    // Loading different content silently is the one outcome that must never happen; bytes that
    // HDF5 does not read (padding, free space) may leave the content unchanged.
    CHECK(r.ending != Ending::loaded_different);
    CHECK(r.ending != Ending::other_exception);
    if (r.ending == Ending::clear_error)
      ++n_error;
    else if (r.ending == Ending::loaded_same)
      ++n_same;
    else
      ++n_bad;
  }
  MESSAGE("checkpoint byte flips: "
          << n_error << " clear errors, " << n_same << " harmless (content unchanged), " << n_bad
          << " crashes or wrong content, of " << bytes.size() << " bytes");
  CHECK(n_bad == 0);
  // Most flips land in checked metadata or data: a test that never sees an error checks nothing.
  CHECK(n_error > 0);
  fs::remove_all(dir);
}

TEST_CASE("a damaged or foreign results file is a clear error when a run resumes it") {
  const fs::path dir = fresh_dir("results");
  const fs::path good = dir / "results.h5";
  {
    ResultsFile rf(good);
    rf.set_meta("kind = \"ucs\"\n", 3);
    rf.define_history({{"step", "1"}, {"axial_stress", "Pa"}});
    for (int i = 0; i < 20; ++i)
      rf.append_history(std::vector<double>{static_cast<double>(i), -1e5 * i});
    rf.write();
  }
  const std::string bytes = slurp(good);
  auto resume = [](const fs::path& p) { return ResultsFile::resume(p, 1e9); };
  const ResultsFile reference = resume(good);
  REQUIRE(reference.n_history_rows() == 20);

  // A checkpoint and a case file are not results files.
  sample_checkpoint().save(dir / "checkpoint.h5");
  CHECK(error_of([&] { resume(dir / "checkpoint.h5"); }).find("not a Stratum results file") !=
        std::string::npos);
  spit(dir / "case.h5", "kind = \"ucs\"\n");
  CHECK(error_of([&] { resume(dir / "case.h5"); }).find("not an HDF5 file") != std::string::npos);
  spit(dir / "truncated.h5", bytes.substr(0, bytes.size() / 2));
  CHECK(error_of([&] { resume(dir / "truncated.h5"); }).find(dir.string()) != std::string::npos);

  // Byte flips: the metadata is read, so a flip there must not crash; the history values carry no
  // checksum in a results file, so a flip in them may change a value (the checkpoint's hash is
  // what makes a restart safe) and only crashes are counted here.
  const fs::path p = dir / "flipped.h5";
  int n_error = 0, n_crash = 0;
  for (const std::size_t at : flip_positions(bytes.size())) {
    std::string damaged = bytes;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x5a);
    spit(p, damaged);
    const ChildResult r = in_child(
        [&] {
          (void)resume(p);
          return true;
        },
        p);
    INFO("byte " << at << ": " << r.message);
    CHECK_MESSAGE(r.signal == 0, "crashed with signal " << r.signal);
    CHECK(r.ending != Ending::other_exception);
    n_error += r.ending == Ending::clear_error;
    n_crash += r.signal != 0;
  }
  MESSAGE("results file byte flips: " << n_error << " clear errors, " << n_crash << " crashes");
  CHECK(n_error > 0);
  fs::remove_all(dir);
}

TEST_CASE("stratum run --restart with a corrupt or foreign checkpoint stops with a clear error") {
  const fs::path dir = fresh_dir("cli");
  const Checkpoint original = sample_checkpoint();
  original.save(dir / "good.h5");
  const std::string bytes = slurp(dir / "good.h5");
  std::vector<std::pair<fs::path, std::string>> files; // file, reason fragment
  spit(dir / "truncated.h5", bytes.substr(0, bytes.size() / 2));
  files.push_back({dir / "truncated.h5", "truncated or corrupt"});
  std::mt19937 rng(7); // fixed seed: the same file every run
  std::string noise(2048, '\0');
  for (auto& ch : noise)
    ch = static_cast<char>(rng() & 0xff);
  spit(dir / "random.h5", noise);
  files.push_back({dir / "random.h5", "not an HDF5 file"});
  ResultsFile results(dir / "results.h5");
  results.write();
  files.push_back({dir / "results.h5", "not a Stratum checkpoint"});
  // One byte of the stored doubles flipped: HDF5 reads the file, the content hash catches it.
  double first = 0.5;
  const std::size_t at = bytes.find(std::string(reinterpret_cast<const char*>(&first), 8));
  REQUIRE(at != std::string::npos);
  std::string damaged = bytes;
  damaged[at + 2] = static_cast<char>(damaged[at + 2] ^ 0x01);
  spit(dir / "flipped.h5", damaged);
  files.push_back({dir / "flipped.h5", "content hash does not match"});
  // A checkpoint, but not the index of a run.
  files.push_back({dir / "good.h5", "not a run index"});
  fs::create_directories(dir / "a_directory.h5");
  files.push_back({dir / "a_directory.h5", "is a directory"});

  for (const char* case_file : {"brazilian/basic.toml", "ucs/basic.toml"}) {
    for (const auto& [file, reason] : files) {
      const fs::path out = dir / "out";
      const std::string cmd = "cd '" + dir.string() + "' && timeout -s KILL 120 '" +
                              std::string(STRATUM_BINARY) + "' run '" + STRATUM_SOURCE_DIR +
                              "/cases/" + case_file + "' --quiet --restart '" + file.string() +
                              "' --out '" + out.string() + "' 2>&1 >/dev/null";
      FILE* p = ::popen(cmd.c_str(), "r");
      REQUIRE(p != nullptr);
      std::string err;
      char buf[1024];
      while (std::fgets(buf, sizeof buf, p))
        err += buf;
      const int st = ::pclose(p);
      INFO(case_file << " --restart " << file.string() << ": " << err);
      // 2: the driver's error status (a signal or the timeout give >= 128, a sanitizer 1).
      CHECK(WIFEXITED(st));
      CHECK(WEXITSTATUS(st) == 2);
      CHECK(err.find("stratum: error: " + file.string()) != std::string::npos);
      CHECK(err.find(reason) != std::string::npos);
      CHECK_FALSE(fs::exists(out));
    }
  }
  fs::remove_all(dir);
}
