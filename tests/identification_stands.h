#pragma once
// The simulated stands the identification tests fit: a scenario's nominal run with effects in the
// truth, its slow group only, and the options that free only some parameters.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "datasets/scenarios.h"
#include "estimation/ema_identification.h"

namespace emadiag::testing {

inline const std::vector<std::string> kMechanics{"screw_lead_m", "torque_constant_Nm_A",
                                                 "inertia_kg_m2", "efficiency",
                                                 "viscous_friction_Nm_s_rad"};

// The stand running `scenario` for `seconds` (its fault, if any, never starting).
inline TestStandConfig stand(const std::string& scenario, double seconds,
                             const std::vector<std::string>& truth_effects = {},
                             std::uint64_t seed = 7) {
  Scenario s = parse_scenario(scenario);
  s.duration_s = seconds;
  s.onset_s = seconds;
  return scenario_config(s, seed, truth_effects);
}

// The stand's recording, its slow group only (identification reads that one).
inline Recording slow_group_of(const TestStandConfig& c) {
  Recording r = simulate_recording(c);
  r.groups.resize(1);
  return r;
}

inline Recording simulate(const std::string& scenario, double seconds,
                          const std::vector<std::string>& truth_effects = {}, bool warm = true,
                          std::uint64_t seed = 7) {
  TestStandConfig c = stand(scenario, seconds, truth_effects, seed);
  c.warm_start = warm;
  return slow_group_of(c);
}

// Everything but `free` held fixed.
inline IdentificationOptions fitting_only(const EmaModel& m, const std::vector<std::string>& free) {
  IdentificationOptions o;
  for (const Parameter& p : m.parameters().all())
    if (std::find(free.begin(), free.end(), p.name) == free.end()) o.fixed.push_back(p.name);
  return o;
}

}  // namespace emadiag::testing
