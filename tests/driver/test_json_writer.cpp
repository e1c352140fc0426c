// ctest-labels: unit
// summary.json writer (issue 4: every run writes DIR/summary.json): structure, escaping, full
// precision of doubles, and NaN/inf rejected with the key path.
#include <doctest/doctest.h>

#include "json_writer.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>

using namespace stratum::driver;

TEST_CASE("a nested document with every value type") {
  JsonWriter w;
  w.begin_object();
  w.field("rock", "poster sandstone");
  w.field("angles_deg", std::vector<double>{0, 15, 30});
  w.field("seeds", std::vector<std::int64_t>{1, 2});
  w.field("pattern", std::vector<std::string>{"LA", "MF"});
  w.field("converged", true);
  w.field("steps", 120000);
  w.key("nothing").null();
  w.key("per_angle").begin_array();
  w.begin_object().field("beta_deg", 0.0).end_object();
  w.begin_object().end_object();
  w.end_array();
  w.key("empty").begin_array().end_array();
  w.end_object();
  const std::string expected = R"({
  "rock": "poster sandstone",
  "angles_deg": [0, 15, 30],
  "seeds": [1, 2],
  "pattern": ["LA", "MF"],
  "converged": true,
  "steps": 120000,
  "nothing": null,
  "per_angle": [
    {
      "beta_deg": 0
    },
    {}
  ],
  "empty": []
})";
  CHECK(w.str() == expected);
}

TEST_CASE("every integer type is written as an integer") {
  JsonWriter w;
  w.begin_object();
  w.field("int", -3);
  w.field("size", std::size_t{18446744073709551615ULL});
  w.field("long_long", -9223372036854775807LL - 1);
  w.field("short", static_cast<short>(7));
  w.field("flag", false);
  w.end_object();
  CHECK(w.str() == "{\n  \"int\": -3,\n  \"size\": 18446744073709551615,\n"
                   "  \"long_long\": -9223372036854775808,\n  \"short\": 7,\n  \"flag\": false\n}");
}

TEST_CASE("doubles keep full precision (%.17g reads back bit for bit)") {
  const double values[] = {0.1,
                           1.0 / 3.0,
                           2.0 / 3.0 * 1e-300,
                           6.02214076e23,
                           -0.0,
                           std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::denorm_min()};
  for (double v : values) {
    JsonWriter w;
    w.value(v);
    const std::string text = w.str();
    CHECK(std::strtod(text.c_str(), nullptr) == v); // exact: the point of %.17g
  }
}

TEST_CASE("strings are escaped") {
  CHECK(json_quote("a\"b\\c") == R"("a\"b\\c")");
  CHECK(json_quote("line\nnext\ttab\r") == R"("line\nnext\ttab\r")");
  CHECK(json_quote(std::string("\x01\x1f", 2)) == R"("\u0001\u001f")");
  CHECK(json_quote("\u03b2 = 45\u00b0") == "\"\u03b2 = 45\u00b0\""); // UTF-8 passes through
  JsonWriter w;
  w.begin_object().field("k\"ey", "v").end_object();
  CHECK(w.str() == "{\n  \"k\\\"ey\": \"v\"\n}");
}

TEST_CASE("NaN and infinity are rejected with the key path") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  JsonWriter w;
  w.begin_object();
  w.key("sweep").begin_object();
  try {
    w.field("sigma_t_Pa", std::vector<double>{1e6, 2e6, nan});
    FAIL("NaN accepted");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()) ==
          "JSON output: sweep.sigma_t_Pa[2] = nan: not a finite number (JSON has no NaN/Infinity)");
  }
  JsonWriter w2;
  w2.begin_object();
  CHECK_THROWS_WITH_AS(w2.field("E50_Pa", std::numeric_limits<double>::infinity()),
                       "JSON output: E50_Pa = inf: not a finite number (JSON has no NaN/Infinity)",
                       std::invalid_argument);
}

TEST_CASE("misuse is a logic error, and an incomplete document is not returned") {
  JsonWriter a;
  a.begin_object();
  CHECK_THROWS_AS(a.value(1.0), std::logic_error); // value without key
  CHECK_THROWS_AS(a.str(), std::logic_error);      // still open
  CHECK_THROWS_AS(a.end_array(), std::logic_error);
  JsonWriter b;
  CHECK_THROWS_AS(b.key("x"), std::logic_error); // key outside an object
  b.value(1.0);
  CHECK_THROWS_AS(b.value(2.0), std::logic_error); // second root value
}

TEST_CASE("save writes the document and a newline") {
  const auto path = std::filesystem::temp_directory_path() /
                    ("stratum_json_" + std::to_string(::getpid()) + ".json");
  JsonWriter w;
  w.begin_object().field("wall_s", 1.5).end_object();
  w.save(path);
  std::ifstream in(path);
  std::stringstream buf;
  buf << in.rdbuf();
  CHECK(buf.str() == "{\n  \"wall_s\": 1.5\n}\n");
  std::filesystem::remove(path);
}
