#pragma once
// The scenario catalog of the EMA-diagnostics paper: 8 conditions (sine/triangle x constant/spring
// x low/high load) times {nominal, ball_jam, spall, tc_drift, tc_bias, accel_z_scaling,
// accel_x_dead}: the 48 fault scenarios and the 8 nominal runs. Each runs 180 s: 90 s nominal, then
// 90 s with the fault. Names: <profile>-<load>-<level>-<fault>, e.g. sine-spring-low-ball_jam.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "datasets/test_stand.h"

namespace emadiag {

inline constexpr const char* kFaultClasses[] = {
    "nominal", "ball_jam", "spall", "tc_drift", "tc_bias", "accel_z_scaling", "accel_x_dead"};

/// A fault of the mechanics (ball_jam, spall), as opposed to a sensor's.
bool is_component_fault(std::string_view fault);

struct Scenario {
  TestCondition condition;
  std::string fault = "nominal";  ///< one of kFaultClasses
  double duration_s = 180.0;
  double onset_s = 90.0;
  std::string name() const;
};

/// All 56 scenarios (conditions outer, faults inner).
std::vector<Scenario> scenario_catalog();
/// Parses a name; InputError naming the part that is wrong and what is allowed.
Scenario parse_scenario(const std::string& name);

/// The stand configuration of a scenario: truth model (base + the component fault's effect),
/// sensor faults, labels in the metadata (scenario, class, fault_onset_s, profile, load, level,
/// peak_load_N). The seed of the run is derived from `seed` and the scenario name, so a scenario's
/// files do not depend on which others run with it.
TestStandConfig scenario_config(const Scenario& scenario, std::uint64_t seed,
                                const std::vector<std::string>& extra_truth_effects = {},
                                const std::vector<SensorFaultSpec>& extra_sensor_faults = {});

}  // namespace emadiag
