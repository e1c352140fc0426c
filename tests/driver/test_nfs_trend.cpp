// ctest-labels: unit verification
// The NFS trend rule (tools/stratum/nfs_trend.hpp) on the paper's Table 1: 23 measured curves.
#include "nfs_trend.hpp"

#include <doctest/doctest.h>

#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace {
struct Curve {
  std::string rock;
  std::string trend;
  std::vector<double> beta, strength;
};

// Reads ../shared/data/table1_brazilian_tests.csv (id,rock_class,rock,trend,source,beta,strength).
std::map<int, Curve> read_table1() {
  std::ifstream in(std::string(STRATUM_SHARED_DIR) + "/data/table1_brazilian_tests.csv");
  REQUIRE(in.good());
  std::map<int, Curve> curves;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      continue;
    }
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> f;
    std::string cell;
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') {
        quoted = !quoted;
      } else if (ch == ',' && !quoted) {
        f.push_back(cell);
        cell.clear();
      } else {
        cell += ch;
      }
    }
    f.push_back(cell);
    REQUIRE(f.size() == 7);
    Curve& c = curves[std::stoi(f[0])];
    c.rock = f[2];
    c.trend = f[3];
    c.beta.push_back(std::stod(f[5]));
    c.strength.push_back(std::stod(f[6]));
  }
  return curves;
}
} // namespace

TEST_CASE("trend rule on Table 1 agrees with the paper's labels") {
  const auto curves = read_table1();
  REQUIRE(curves.size() == 23);
  int agree = 0;
  std::map<std::string, int> per_class_agree;
  for (const auto& [id, c] : curves) {
    const auto got = stratum::driver::classify_nfs_trend(c.beta, c.strength);
    if (got == c.trend) {
      ++agree;
      ++per_class_agree[got];
    } else {
      std::cout << "  Table 1 curve " << id << " (" << c.rock << "): paper " << c.trend << ", rule "
                << got << "\n";
    }
  }
  std::cout << "trend rule agrees with the paper on " << agree << " of 23 curves\n";
  // 19 is what the rule reaches (see nfs_trend.hpp); the paper labels by eye and four of its labels
  // contradict its own definitions, so 23/23 would mean fitting the rule to the labels.
  CHECK(agree >= 19);
  // Every U-shaped (V) and every fluctuating (I) curve is recognised: those definitions are sharp.
  CHECK(per_class_agree["V"] == 1);
  CHECK(per_class_agree["I"] == 5);
}

TEST_CASE("trend rule on ideal shapes") {
  using stratum::driver::classify_nfs_trend;
  const std::vector<double> b{0, 15, 30, 45, 60, 75, 90};
  CHECK(classify_nfs_trend(b, {1.0, 0.97, 1.0, 0.98, 1.0, 0.99, 0.97}) == "I");
  CHECK(classify_nfs_trend(b, {0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}) == "II");
  CHECK(classify_nfs_trend(b, {0.5, 0.5, 0.5, 0.51, 0.66, 0.83, 1.0}) == "III");
  CHECK(classify_nfs_trend(b, {0.4, 0.6, 0.8, 0.97, 1.0, 0.98, 0.99}) == "IV");
  CHECK(classify_nfs_trend(b, {1.0, 0.8, 0.5, 0.4, 0.5, 0.8, 0.95}) == "V");
  CHECK_THROWS(classify_nfs_trend({0, 90}, {1, 2}));
}

TEST_CASE("trend rule: angles converted from radians are inside the windows' edges") {
  using stratum::driver::classify_nfs_trend;
  // A case file's "30 deg" reaches the rule as 30 * (pi/180) * (180/pi) = 29.999999999999996,
  // which a bare >= 30 test put outside the 30-60 deg window of the U-shape test: this U, deepest
  // at 30 deg, then read as fluctuating (I).
  std::vector<double> b;
  for (int k = 0; k <= 6; ++k)
    b.push_back((15.0 * k * std::numbers::pi / 180.0) * (180.0 / std::numbers::pi));
  REQUIRE(b[2] < 30.0); // the round-off this test is about
  const std::vector<double> u{1.0, 0.95, 0.5, 0.9, 0.92, 0.97, 1.0};
  CHECK(classify_nfs_trend(b, u) == "V");
  CHECK(classify_nfs_trend({0, 15, 30, 45, 60, 75, 90}, u) == "V");
}
