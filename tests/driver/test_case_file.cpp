// ctest-labels: unit
// Case files (issue 4 "Driver and case files", "Bad input"; issue 7 "Workflow"): values with units
// or plain SI, defaults recorded in the resolved case, --set overrides, and every kind of bad input
// (unknown key, wrong unit, wrong type, missing key, NaN/inf/huge, out of range, broken TOML) is a
// CaseError that names the file, the line, the key, the value and the reason.
#include <doctest/doctest.h>

#include "case_file.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

using namespace stratum::driver;
namespace fs = std::filesystem;

namespace {

// Unit conversion is one multiplication by an exact power of ten: within 2 ulp of the decimal.
constexpr double rel_tol = 4.5e-16;

const char* const base_case = R"(kind = "brazilian"
seed = 7

[specimen]
diameter = "50 mm"
thickness = 1.0

[rock.flat_joint]
tensile_strength = "5 MPa"
cohesion = 20e6
normal_stiffness = "20000 GPa/m"

[loading]
angles = ["0 deg", "15 deg", 30]
platen_velocity = "1e-3 m/s"
quasi_static = true
)";

// The message of the CaseError that `f` throws, or "" when it does not throw one.
template <typename F> std::string error_of(F&& f) {
  try {
    f();
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

fs::path scratch_dir() {
  fs::path d = fs::temp_directory_path() / ("stratum_test_case_file_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

} // namespace

TEST_CASE("quantities with units and plain SI numbers are read in SI") {
  Case c = Case::from_string(base_case, "base.toml");
  CHECK(c.name() == "base.toml");
  CHECK(c.string("kind", std::nullopt, {"brazilian", "ucs"}) == "brazilian");
  CHECK(c.integer("seed") == 7);
  CHECK(c.quantity("specimen.diameter", Dim::length) == doctest::Approx(0.05).epsilon(rel_tol));
  CHECK(c.quantity("specimen.thickness", Dim::length) == 1.0);
  CHECK(c.quantity("rock.flat_joint.tensile_strength", Dim::stress, {}, Range::positive()) ==
        doctest::Approx(5e6).epsilon(rel_tol));
  CHECK(c.quantity("rock.flat_joint.cohesion", Dim::stress) == 20e6);
  CHECK(c.quantity("rock.flat_joint.normal_stiffness", Dim::stiffness_per_area) ==
        doctest::Approx(2e13).epsilon(rel_tol));
  const auto angles = c.quantity_list("loading.angles", Dim::angle);
  REQUIRE(angles.size() == 3);
  CHECK(angles[0] == 0.0);
  CHECK(angles[1] == doctest::Approx(std::numbers::pi / 12).epsilon(rel_tol));
  CHECK(angles[2] == 30.0); // a bare number is SI: radians (range checks catch "30 meaning deg")
  CHECK(c.quantity("loading.platen_velocity", Dim::velocity) ==
        doctest::Approx(1e-3).epsilon(rel_tol));
  CHECK(c.boolean("loading.quasi_static"));
  CHECK_NOTHROW(c.finish());
}

TEST_CASE("defaults are returned, recorded in the resolved case, and the resolved case reloads") {
  Case c = Case::from_string(base_case, "base.toml");
  CHECK(c.quantity("loading.stop_fraction", Dim::dimensionless, 0.7) == 0.7);
  CHECK(c.integer("loading.max_steps", 2000000) == 2000000);
  CHECK(c.boolean("output.vtk", true));
  CHECK(c.string("output.format", std::string("hdf5")) == "hdf5");
  CHECK(c.quantity_list("loading.extra", Dim::angle, std::vector<double>{0.5, 1.0}).size() == 2);
  CHECK(c.integer_list("seeds", std::vector<std::int64_t>{1, 2, 3}).size() == 3);
  const std::string resolved = c.resolved_toml();
  CHECK_FALSE(contains(resolved, "[rock]\n")); // only sub-tables: no empty header
  CHECK(contains(resolved, "stop_fraction = 0.7"));
  CHECK(contains(resolved, "max_steps = 2000000"));
  CHECK(contains(resolved, "tensile_strength = \"5 MPa\"")); // the file's value, as written
  Case again = Case::from_string(resolved, "resolved.toml");
  CHECK(again.quantity("loading.stop_fraction", Dim::dimensionless) == 0.7);
  CHECK(again.integer("loading.max_steps") == 2000000);
  CHECK(again.boolean("output.vtk") == true);
  CHECK(again.string("output.format") == "hdf5");
  CHECK(again.quantity("rock.flat_joint.tensile_strength", Dim::stress) ==
        doctest::Approx(5e6).epsilon(rel_tol));
  CHECK(again.integer_list("seeds") == std::vector<std::int64_t>{1, 2, 3});
}

TEST_CASE("an unknown key names file, line and key, and suggests the near known key") {
  Case c = Case::from_string("kind = \"ucs\"\n[rock]\ntensile_strenght = \"5 MPa\"\n", "typo.toml");
  c.string("kind");
  c.quantity("rock.tensile_strength", Dim::stress, 1e6);
  const std::string e = error_of([&] { c.finish(); });
  CHECK(contains(e, "typo.toml:3: rock.tensile_strenght = 5 MPa: unknown key"));
  CHECK(contains(e, "did you mean 'rock.tensile_strength'"));
  // A key far from any known one gets no suggestion; the count of further unknown keys is given.
  Case d = Case::from_string("kind = \"ucs\"\nbanana = 1\ncherry = 2\n", "fruit.toml");
  d.string("kind");
  const std::string e2 = error_of([&] { d.finish(); });
  CHECK(contains(e2, "fruit.toml:2: banana = 1: unknown key; 1 more unknown key after it"));
  CHECK(!contains(e2, "did you mean"));
  // skip() marks a table (a rock library's other rocks) as deliberately unused.
  Case s = Case::from_string("[rocks.a]\nx = 1\n[rocks.b]\ny = 2\n", "lib.toml");
  s.integer("rocks.a.x");
  s.skip("rocks.b");
  CHECK_NOTHROW(s.finish());
}

TEST_CASE("wrong unit, wrong type, missing key: file, line, key, value and reason") {
  Case c = Case::from_string(base_case, "base.toml");
  CHECK(error_of([&] { c.quantity("specimen.diameter", Dim::stress); }) ==
        "base.toml:5: specimen.diameter = 50 mm: unit 'mm' is a length unit, expected a stress "
        "(Pa, kPa, MPa, GPa)");
  CHECK(contains(error_of([&] { c.quantity("kind", Dim::length); }),
                 "base.toml:1: kind = brazilian: 'brazilian' does not start with a number"));
  CHECK(contains(error_of([&] { c.boolean("seed"); }),
                 "base.toml:2: seed = 7: expected true or false, got an integer"));
  CHECK(contains(error_of([&] { c.integer("specimen.diameter"); }),
                 "base.toml:5: specimen.diameter = 50 mm: expected an integer, got a string"));
  CHECK(contains(error_of([&] { c.string("seed"); }), "expected a string, got an integer"));
  CHECK(
      contains(error_of([&] { c.quantity("specimen", Dim::length); }), "base.toml:4: specimen = "));
  CHECK(contains(error_of([&] { c.quantity("specimen", Dim::length); }), "got a table"));
  CHECK(error_of([&] { c.quantity("rock.density", Dim::density); }) ==
        "base.toml: rock.density: required key is missing (a density in kg/m3, kg/m^3, g/cm3, "
        "g/cm^3, t/m3)");
  CHECK(contains(error_of([&] {
                   c.string("kind", std::nullopt, {"ucs", "sweep"});
                 }),
                 "base.toml:1: kind = brazilian: must be one of: ucs, sweep"));
  CHECK(contains(
      error_of([&] { c.quantity_list("loading.angles", Dim::length); }),
      "loading.angles = [\"0 deg\", \"15 deg\", 30]: element 0: unit 'deg' is an angle unit"));
}

TEST_CASE("NaN, infinity, huge values and out-of-range values are rejected") {
  Case c = Case::from_string("a = nan\nb = inf\nc = -inf\nd = 1e40\ne = \"1e25 GPa\"\n"
                             "f = \"-5 MPa\"\ng = \"95 deg\"\nh = 0\ni = 1.5\nj = 12\n"
                             "k = [\"10 deg\", \"100 deg\"]\n",
                             "bad.toml");
  CHECK(error_of([&] { c.quantity("a", Dim::stress); }) ==
        "bad.toml:1: a = nan: must be a finite number");
  CHECK(contains(error_of([&] { c.quantity("b", Dim::stress); }),
                 "bad.toml:2: b = inf: must be a finite"));
  CHECK(contains(error_of([&] { c.quantity("c", Dim::stress); }),
                 "bad.toml:3: c = -inf: must be a finite"));
  CHECK(contains(error_of([&] { c.quantity("d", Dim::stress); }),
                 "bad.toml:4: d = 1e+40: magnitude"));
  CHECK(contains(error_of([&] { c.quantity("e", Dim::stress); }), "implausibly large"));
  // Range messages are in the user's unit when one was given.
  CHECK(error_of([&] { c.quantity("f", Dim::stress, {}, Range::positive()); }) ==
        "bad.toml:6: f = -5 MPa: must be > 0 MPa");
  CHECK(error_of([&] {
          c.quantity("g", Dim::angle, {}, Range::closed(0.0, std::numbers::pi / 2));
        }) == "bad.toml:7: g = 95 deg: must be in [0 deg, 90 deg]");
  CHECK(error_of([&] { c.quantity("h", Dim::length, {}, Range::positive()); }) ==
        "bad.toml:8: h = 0: must be > 0 m");
  CHECK(contains(error_of([&] { c.integer("i"); }), "bad.toml:9: i = 1.5: expected an integer"));
  CHECK(error_of([&] { c.integer("j", {}, 1, 10); }) == "bad.toml:10: j = 12: must be in [1, 10]");
  CHECK(contains(error_of([&] {
                   c.quantity_list("k", Dim::angle, {}, Range::closed(0.0, std::numbers::pi / 2));
                 }),
                 "element 1: must be in [0 deg, 90 deg]"));
  // An integer-valued float is an integer (1e6 is a float in TOML).
  Case f = Case::from_string("n = 1e6\n", "f.toml");
  CHECK(f.integer("n") == 1000000);
}

TEST_CASE("--set overrides: types are inferred and errors point at the override") {
  Case c = Case::from_string(base_case, "base.toml",
                             {"rock.flat_joint.tensile_strength=7 MPa", "seed=11",
                              "loading.quasi_static=false", "kind=\"ucs\"",
                              "loading.angles=[0, 0.5]", "specimen.thickness=2.5",
                              "output.dir=runs/a", "rock.smooth_joint.friction=-1"});
  CHECK(c.quantity("rock.flat_joint.tensile_strength", Dim::stress) ==
        doctest::Approx(7e6).epsilon(rel_tol));
  CHECK(c.integer("seed") == 11);
  CHECK_FALSE(c.boolean("loading.quasi_static"));
  CHECK(c.string("kind") == "ucs");
  CHECK(c.quantity_list("loading.angles", Dim::angle) == std::vector<double>{0.0, 0.5});
  CHECK(c.quantity("specimen.thickness", Dim::length) == 2.5);
  CHECK(c.string("output.dir") == "runs/a"); // not TOML -> taken as a string
  CHECK(error_of([&] {
          c.quantity("rock.smooth_joint.friction", Dim::dimensionless, {}, Range::non_negative());
        }) == "base.toml (--set rock.smooth_joint.friction=-1): rock.smooth_joint.friction = -1: "
              "must be >= 0");
  CHECK(c.location("seed") == "base.toml (--set seed=11)");
  CHECK(c.location("specimen.diameter") == "base.toml:5");
  CHECK(contains(c.resolved_toml(), "# --set seed=11"));
  CHECK(contains(c.resolved_toml(), "seed = 11"));
  // Malformed overrides.
  CHECK(contains(error_of([&] { Case::from_string(base_case, "b.toml", {"seed"}); }),
                 "b.toml: --set seed: expected key.path=value"));
  CHECK(contains(error_of([&] { Case::from_string(base_case, "b.toml", {"a..b=1"}); }),
                 "is not a key path"));
  CHECK(contains(error_of([&] { Case::from_string(base_case, "b.toml", {"seed.x=1"}); }),
                 "a parent of 'seed.x' is not a table"));
  CHECK(contains(error_of([&] { Case::from_string(base_case, "b.toml", {"seed="}); }),
                 "empty value"));
  // An override of a key nobody reads is an unknown key, like a typo in the file.
  Case u = Case::from_string("a = 1\n", "u.toml", {"b=2"});
  u.integer("a");
  CHECK(contains(error_of([&] { u.finish(); }), "u.toml (--set b=2): b = 2: unknown key"));
}

TEST_CASE("keys_under lists a table's keys in file order") {
  Case c = Case::from_string("[rocks.zeta]\nx = 1\n[rocks.alpha]\nx = 2\n[rocks.mid]\nx = 3\n",
                             "rocks.toml");
  CHECK(c.keys_under("rocks") == std::vector<std::string>{"zeta", "alpha", "mid"});
  CHECK(c.keys_under("rocks.alpha") == std::vector<std::string>{"x"});
  CHECK(c.keys_under("nothing").empty());
  CHECK(contains(error_of([&] { (void)c.keys_under("rocks.mid.x"); }), "expected a table"));
  CHECK(c.has("rocks.mid.x"));
  CHECK_FALSE(c.has("rocks.mid.y"));
}

TEST_CASE(
    "broken TOML, binary garbage, empty and missing files are CaseErrors with file and line") {
  const fs::path dir = scratch_dir();
  write(dir / "truncated.toml", "kind = \"brazilian\"\n[rock]\ntensile_strength = \"5 MP");
  CHECK(contains(error_of([&] { Case::load(dir / "truncated.toml"); }),
                 (dir / "truncated.toml").string() + ":3:"));
  CHECK(contains(error_of([&] { Case::load(dir / "truncated.toml"); }), "TOML syntax error"));

  write(dir / "table.toml", "[rock\nx = 1\n");
  CHECK(contains(error_of([&] { Case::load(dir / "table.toml"); }), "table.toml:1:"));

  std::string garbage = "kind = 1\n";
  for (int i = 0; i < 256; ++i)
    garbage += static_cast<char>((i * 37 + 11) % 256);
  write(dir / "garbage.toml", garbage);
  const std::string g = error_of([&] { Case::load(dir / "garbage.toml"); });
  CHECK(contains(g, "garbage.toml:"));
  CHECK(contains(g, "TOML syntax error"));

  std::string no_nul = "a = 1\n\xff\xfe\x80 = 2\n"; // invalid UTF-8 without a NUL byte
  write(dir / "utf8.toml", no_nul);
  // toml++ reports the line before the bad byte here; the file and the reason are what matter.
  CHECK(contains(error_of([&] { Case::load(dir / "utf8.toml"); }), "utf8.toml:"));
  CHECK(contains(error_of([&] { Case::load(dir / "utf8.toml"); }), "invalid utf-8"));

  write(dir / "empty.toml", "");
  CHECK(contains(error_of([&] { Case::load(dir / "empty.toml"); }),
                 "empty.toml:1: the case file has no keys"));
  write(dir / "comments.toml", "# only a comment\n\n");
  CHECK(contains(error_of([&] { Case::load(dir / "comments.toml"); }), "has no keys"));

  CHECK(contains(error_of([&] { Case::load(dir / "missing.toml"); }),
                 "missing.toml: cannot open the case file: No such file or directory"));
  CHECK(contains(error_of([&] { Case::load(dir); }), "is a directory"));

  write(dir / "dup.toml", "a = 1\na = 2\n");
  CHECK(contains(error_of([&] { Case::load(dir / "dup.toml"); }), "dup.toml:2:"));
  write(dir / "bigint.toml", "a = 99999999999999999999\n");
  CHECK(contains(error_of([&] { Case::load(dir / "bigint.toml"); }), "bigint.toml:1:"));

  write(dir / "good.toml", base_case);
  Case c = Case::load(dir / "good.toml", {"seed=3"});
  CHECK(c.integer("seed") == 3);
  CHECK(c.location("kind") == (dir / "good.toml").string() + ":1");
  fs::remove_all(dir);
}

TEST_CASE("a copied case is independent") {
  Case a = Case::from_string(base_case, "base.toml");
  Case b = a;
  b.quantity("new.key", Dim::length, 1.0);
  CHECK(contains(b.resolved_toml(), "[new]"));
  CHECK_FALSE(contains(a.resolved_toml(), "[new]"));
  Case moved = std::move(b);
  CHECK(moved.has("kind"));
}

TEST_CASE("a bare number too small for its dimension is taken for a forgotten unit") {
  Case c = Case::from_string("s = 50\nt = \"50\"\nu = \"50 Pa\"\nz = 0\nd = 2.6\nk = [1e14, 100]\n"
                             "big = 30e9\nl = 0.05\nneg = -15\n",
                             "units.toml");
  // 50 written without a unit is 50 Pa: no rock stress, strength or modulus is that small.
  CHECK(contains(error_of([&] { c.quantity("s", Dim::stress); }),
                 "units.toml:1: s = 50: a number without a unit is in Pa, and 50 Pa is "
                 "implausibly small (non-zero, < 1000 Pa): the unit is probably missing"));
  CHECK(contains(error_of([&] { c.quantity("t", Dim::stress); }), "the unit is probably missing"));
  CHECK(contains(error_of([&] { c.quantity("neg", Dim::stress); }), "-15 Pa is implausibly"));
  CHECK(contains(error_of([&] { c.quantity("d", Dim::density); }), "2.6 kg/m3 is implausibly"));
  CHECK(contains(error_of([&] { c.quantity_list("k", Dim::stiffness_per_area); }),
                 "element 1: a number without a unit is in Pa/m"));
  // A written unit means it; zero, large SI numbers and other dimensions are not suspicious.
  CHECK(c.quantity("u", Dim::stress) == 50.0);
  CHECK(c.quantity("z", Dim::stress) == 0.0);
  CHECK(c.quantity("big", Dim::stress) == 30e9);
  CHECK(c.quantity("l", Dim::length) == 0.05);
  CHECK(c.quantity("s", Dim::dimensionless) == 50.0);
}

TEST_CASE("a syntax error quotes its line, so a truncated value still shows its key") {
  const std::string e =
      error_of([&] { Case::from_string("kind = \"ucs\"\n[rock]\nname = \"sla", "cut.toml"); });
  CHECK(contains(e, "cut.toml:3:"));
  CHECK(contains(e, "; line 3: name = \"sla"));
  // Control bytes and invalid UTF-8 in the quoted line are escaped, valid UTF-8 is kept.
  const std::string g =
      error_of([&] { Case::from_string("a = 1\nb = \"x\x01\" \xff\n", "bytes.toml"); });
  CHECK(contains(g, "bytes.toml:"));
  CHECK_FALSE(contains(g, "\x01"));
  CHECK_FALSE(contains(g, "\xff"));
  const std::string u = error_of([&] { Case::from_string("r = \"1 \xc2\xb5m\" x\n", "mu.toml"); });
  CHECK(contains(u, "line 1: r = \"1 \xc2\xb5m\" x"));
}

TEST_CASE("node() gives the value as written, with the --set overrides applied") {
  Case c = Case::from_string("[sweep]\nvalues = [1, 2]\n", "sweep.toml", {"sweep.values=[3]"});
  REQUIRE(c.node("sweep.values") != nullptr);
  REQUIRE(c.node("sweep.values")->as_array() != nullptr);
  CHECK(c.node("sweep.values")->as_array()->size() == 1);
  CHECK(c.node("sweep.nothing") == nullptr);
}
