#include "scenario.hpp"

#include "atomic_file.hpp"
#include "checkpoint_state.hpp"
#include "progress.hpp"

#include "stratum/dem/simulation.hpp"

#include <cstdio>

#include <sstream>

namespace stratum::driver {

// One factory per scenario file (tools/stratum/scenario_<kind>.cpp).
Scenario make_elastic_hole_scenario();      // scenario_elastic_hole.cpp
Scenario make_brazilian_scenario();         // scenario_brazilian.cpp
Scenario make_ucs_scenario();               // scenario_ucs.cpp
Scenario make_tunnel_scenario();            // scenario_tunnel.cpp
Scenario make_sweep_scenario();             // scenario_sweep.cpp
Scenario make_convergence_study_scenario(); // scenario_sweep.cpp

const std::vector<Scenario>& all_scenarios() {
  static const std::vector<Scenario> list = [] {
    std::vector<Scenario> v;
    v.push_back(make_elastic_hole_scenario());
    v.push_back(make_brazilian_scenario());
    v.push_back(make_ucs_scenario());
    v.push_back(make_tunnel_scenario());
    v.push_back(make_sweep_scenario());
    v.push_back(make_convergence_study_scenario());
    return v;
  }();
  return list;
}

Range timestep_safety_range() {
  return Range::left_open(0.0, dem::max_safety_factor);
}

double read_timestep_safety(Case& c, double default_value) {
  return c.quantity("run.timestep_safety", Dim::dimensionless, default_value,
                    timestep_safety_range());
}

const Scenario* find_scenario(const std::string& kind) {
  for (const auto& s : all_scenarios()) {
    if (s.kind == kind) {
      return &s;
    }
  }
  return nullptr;
}

const Scenario& scenario_for(Case& c) {
  std::vector<std::string> kinds;
  for (const auto& s : all_scenarios()) {
    kinds.push_back(s.kind);
  }
  const std::string kind = c.string("kind", std::nullopt, kinds);
  const Scenario* s = find_scenario(kind);
  if (s == nullptr) {
    c.fail("kind", "unknown scenario kind");
  }
  return *s;
}

int report_interrupted(const RunOptions& options) {
  if (std::filesystem::exists(options.out_dir / "checkpoint.h5")) {
    std::fprintf(stderr,
                 "stratum: interrupted by signal %d; checkpoints written, the run is incomplete, "
                 "so %s holds no summary.json yet. Resume with:\n  %s\n",
                 interrupt_signal(), options.out_dir.string().c_str(),
                 resume_command(options).c_str());
  } else {
    std::fprintf(stderr,
                 "stratum: interrupted by signal %d; the run is incomplete, so %s holds no "
                 "summary.json (this scenario writes no checkpoints: run the case again)\n",
                 interrupt_signal(), options.out_dir.string().c_str());
  }
  return 130;
}

void prepare_output_dir(const Case& c, const RunOptions& options) {
  std::filesystem::create_directories(options.out_dir);
  write_file_atomically(options.out_dir / "resolved_case.toml", c.resolved_toml());
}

} // namespace stratum::driver
