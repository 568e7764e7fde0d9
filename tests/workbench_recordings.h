#pragma once
// The recordings the workbench tests share: nominal runs of our stand with effects in the truth.
#include <cstdint>
#include <string>
#include <vector>

#include "datasets/scenarios.h"
#include "datasets/sensor_faults.h"
#include "workbench/explain.h"

namespace emadiag::testing {

/// `seconds` of the nominal run of `condition` (e.g. "triangle-constant-low") with `effects` in
/// the truth.
inline Recording simulated(const std::string& condition,
                           const std::vector<std::string>& effects = {}, std::uint64_t seed = 1,
                           std::vector<SensorFaultSpec> faults = {}, double seconds = 10.0) {
  const Scenario s = parse_scenario(condition + "-nominal");
  return simulate_recording(
      scenario_config({s.condition, "nominal", seconds, 5.0}, seed, effects, faults));
}

/// 10 s of sine-spring-high (speed and load both swing, back-driving half the time).
inline Recording hidden(const std::vector<std::string>& effects, std::uint64_t seed = 1,
                        std::vector<SensorFaultSpec> faults = {}, double seconds = 10.0) {
  return simulated("sine-spring-high", effects, seed, std::move(faults), seconds);
}

/// The candidate for `effect` among x's, or nullptr.
inline const CandidateEffect* candidate(const Explanation& x, const std::string& effect) {
  for (const CandidateEffect& c : x.candidates)
    if (c.effect == effect) return &c;
  return nullptr;
}

}  // namespace emadiag::testing
