// ctest-labels: unit
// Quantities with units in case files (issue 4 "Driver and case files"): every accepted unit maps
// to SI, a unit of the wrong dimension and an unknown unit are errors that say why.
#include <doctest/doctest.h>

#include "case_file.hpp"

#include <cmath>
#include <numbers>
#include <string>

using namespace stratum::driver;

namespace {
// Unit factors are exact powers of ten applied by one multiplication, so the result is within one
// rounding of the decimal value: 2 ulp relative covers the parse and the multiply.
constexpr double rel_tol = 4.5e-16;
void check_si(const char* text, Dim dim, double expected) {
  INFO(std::string(text));
  CHECK(parse_quantity(text, dim) == doctest::Approx(expected).epsilon(rel_tol));
}
std::string error_of(const char* text, Dim dim) {
  try {
    parse_quantity(text, dim);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
} // namespace

TEST_CASE("the issue's examples convert to SI") {
  check_si("50 MPa", Dim::stress, 50e6);
  check_si("0.2 mm", Dim::length, 0.2e-3);
  check_si("30 GPa", Dim::stress, 30e9);
  check_si("20000 GPa/m", Dim::stiffness_per_area, 2e13);
  check_si("5 deg", Dim::angle, 5.0 * std::numbers::pi / 180.0);
  check_si("1e-3 m/s", Dim::velocity, 1e-3);
}

TEST_CASE("bare numbers are SI, signs and exponents parse, spaces are optional") {
  check_si("30e9", Dim::stress, 30e9);
  check_si("-5 MPa", Dim::stress, -5e6);
  check_si("+2.5kPa", Dim::stress, 2500.0);
  check_si("  .5 mm  ", Dim::length, 5e-4);
  check_si("0.7", Dim::dimensionless, 0.7);
  check_si("70 %", Dim::dimensionless, 0.7);
}

TEST_CASE("every dimension's units") {
  check_si("3 cm", Dim::length, 0.03);
  check_si("20 um", Dim::length, 20e-6);
  check_si("20 \u00b5m", Dim::length, 20e-6);
  check_si("1 km", Dim::length, 1e3);
  check_si("7 Pa", Dim::stress, 7.0);
  check_si("3 MPa/m", Dim::stiffness_per_area, 3e6);
  check_si("4 N/m^3", Dim::stiffness_per_area, 4.0);
  check_si("2 kN/m", Dim::stiffness, 2e3);
  check_si("2 N/m/m", Dim::stiffness, 2.0);
  check_si("2 GN/m", Dim::stiffness, 2e9);
  check_si("1 rad", Dim::angle, 1.0);
  check_si("90 \u00b0", Dim::angle, std::numbers::pi / 2.0);
  check_si("6 mm/min", Dim::velocity, 1e-4);
  check_si("20 mm/s", Dim::velocity, 0.02);
  check_si("3 ms", Dim::time, 3e-3);
  check_si("2 us", Dim::time, 2e-6);
  check_si("2 min", Dim::time, 120.0);
  check_si("1 h", Dim::time, 3600.0);
  check_si("2650 kg/m3", Dim::density, 2650.0);
  check_si("2650 kg/m^3", Dim::density, 2650.0);
  check_si("2.65 g/cm3", Dim::density, 2650.0);
  check_si("3 MN/m", Dim::force_per_length, 3e6);
  check_si("0.01 1/s", Dim::strain_rate, 0.01);
}

TEST_CASE("a unit of the wrong dimension names both dimensions") {
  const std::string e = error_of("50 MPa", Dim::length);
  CHECK(e.find("'MPa' is a stress unit") != std::string::npos);
  CHECK(e.find("expected a length") != std::string::npos);
  CHECK(e.find("mm") != std::string::npos); // lists what is accepted
  CHECK(error_of("5 deg", Dim::stress).find("angle unit") != std::string::npos);
  CHECK(error_of("2 mm", Dim::dimensionless).find("length unit") != std::string::npos);
}

TEST_CASE("unknown units, missing numbers and non-numbers are rejected with the reason") {
  CHECK(error_of("50 Mpa", Dim::stress).find("unknown unit 'Mpa'") != std::string::npos);
  CHECK(error_of("MPa", Dim::stress).find("does not start with a number") != std::string::npos);
  CHECK(error_of("", Dim::stress).find("empty value") != std::string::npos);
  CHECK(error_of("nan", Dim::stress).find("does not start with a number") != std::string::npos);
  CHECK(error_of("inf MPa", Dim::stress).find("does not start with a number") != std::string::npos);
  CHECK(error_of("1e999 Pa", Dim::stress).find("out of the range") != std::string::npos);
  CHECK(error_of("5 5 MPa", Dim::stress).find("unknown unit") != std::string::npos);
  CHECK(error_of("1.2.3 mm", Dim::length).find("unknown unit '.3 mm'") != std::string::npos);
}

TEST_CASE("the unit factor is reported for messages in the user's unit") {
  const ParsedQuantity q = parse_quantity_with_unit("5 deg", Dim::angle);
  CHECK(q.unit == "deg");
  CHECK(q.factor == doctest::Approx(std::numbers::pi / 180.0).epsilon(rel_tol));
  const ParsedQuantity bare = parse_quantity_with_unit("5", Dim::angle);
  CHECK(bare.unit.empty());
  CHECK(bare.factor == 1.0);
  CHECK(si_unit(Dim::stress) == "Pa");
  CHECK(si_unit(Dim::dimensionless) == "1");
  CHECK(accepted_units(Dim::stress) == "Pa, kPa, MPa, GPa");
}
