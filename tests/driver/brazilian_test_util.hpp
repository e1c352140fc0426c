#pragma once
// In-process Brazilian runs for the driver tests that read a DiscResult directly.
#include "scenario_brazilian.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <string>

namespace scenario_test {

/// Runs the Brazilian case `text` (one angle, one seed) in-process into dir/out, with
/// dir/case.toml as the file name of its error messages, and returns its one disc.
inline stratum::driver::DiscResult run_one_disc(const std::string& text,
                                                const std::filesystem::path& dir) {
  using namespace stratum::driver;
  Case c = Case::from_string(text, (dir / "case.toml").string());
  (void)c.string("kind"); // read by the scenario registry in `stratum run`
  const BrazilianInputs in = read_brazilian_inputs(c);
  const BrazilianResults r = run_brazilian(in, dir / "out", true);
  REQUIRE(r.discs.size() == 1);
  return r.discs.front();
}

} // namespace scenario_test
