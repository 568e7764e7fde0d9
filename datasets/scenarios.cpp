#include "datasets/scenarios.h"

#include <fmt/format.h>

#include <initializer_list>
#include <utility>

#include "lib/error.h"

namespace emadiag {

bool is_component_fault(std::string_view fault) {
  return fault == "ball_jam" || fault == "spall";
}

std::string Scenario::name() const {
  return condition.name() + "-" + fault;
}

std::vector<Scenario> scenario_catalog() {
  std::vector<Scenario> all;
  for (MotionProfile p : {MotionProfile::kSine, MotionProfile::kTriangle})
    for (LoadType l : {LoadType::kConstant, LoadType::kSpring})
      for (LoadLevel v : {LoadLevel::kLow, LoadLevel::kHigh})
        for (const char* f : kFaultClasses) all.push_back(Scenario{{p, l, v}, f});
  return all;
}

namespace {

// The value a name part spells, or an InputError: "scenario 'x': profile 'square' is not sine or
// triangle".
template <class E>
E one_of(const std::string& scenario, const char* what, const std::string& part,
         std::initializer_list<std::pair<const char*, E>> choices) {
  std::string allowed;
  for (const auto& [text, value] : choices) {
    if (part == text) return value;
    allowed += (allowed.empty() ? "" : " or ") + std::string(text);
  }
  throw InputError(fmt::format("scenario '{}': {} '{}' is not {}", scenario, what, part, allowed));
}

}  // namespace

Scenario parse_scenario(const std::string& name) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t dash = name.find('-', start);
    if (dash == std::string::npos)
      throw InputError(
          fmt::format("scenario '{}': expected <profile>-<load>-<level>-<fault>, e.g. "
                      "sine-spring-low-ball_jam (see `emadiag scenarios`)",
                      name));
    parts.push_back(name.substr(start, dash - start));
    start = dash + 1;
  }
  parts.push_back(name.substr(start));
  Scenario s;
  s.condition.profile = one_of<MotionProfile>(
      name, "profile", parts[0],
      {{"sine", MotionProfile::kSine}, {"triangle", MotionProfile::kTriangle}});
  s.condition.load = one_of<LoadType>(
      name, "load", parts[1], {{"constant", LoadType::kConstant}, {"spring", LoadType::kSpring}});
  s.condition.level = one_of<LoadLevel>(name, "level", parts[2],
                                        {{"low", LoadLevel::kLow}, {"high", LoadLevel::kHigh}});
  bool known = false;
  for (const char* f : kFaultClasses) known = known || parts[3] == f;
  if (!known)
    throw InputError(
        fmt::format("scenario '{}': fault '{}' is not one of nominal, ball_jam, spall, "
                    "tc_drift, tc_bias, accel_z_scaling, accel_x_dead",
                    name, parts[3]));
  s.fault = parts[3];
  return s;
}

TestStandConfig scenario_config(const Scenario& scenario, std::uint64_t seed,
                                const std::vector<std::string>& extra_truth_effects,
                                const std::vector<SensorFaultSpec>& extra_sensor_faults) {
  TestStandConfig c;
  c.condition = scenario.condition;
  c.duration_s = scenario.duration_s;
  c.truth = EmaModel(extra_truth_effects);
  const bool component = is_component_fault(scenario.fault);
  if (component) {
    if (!c.truth.has_effect(scenario.fault)) c.truth.add_effect(scenario.fault);
    c.component_fault = ComponentFault{scenario.fault, scenario.onset_s};
  } else if (scenario.fault != "nominal") {
    c.sensor_faults.push_back(paper_sensor_fault(scenario.fault, scenario.onset_s));
  }
  for (const SensorFaultSpec& f : extra_sensor_faults) {
    c.sensor_faults.push_back(f);
    c.metadata.set(
        "extra_sensor_fault_" + std::to_string(c.sensor_faults.size()),
        fmt::format("{} on {} from {} s", sensor_fault_kind_name(f.kind), f.channel, f.onset_s));
  }
  const std::string name = scenario.name();
  c.seed = Rng::derive(seed, name).next();
  c.metadata.set("scenario", name);
  c.metadata.set("class", scenario.fault);
  c.metadata.set("fault_onset_s",
                 scenario.fault == "nominal" ? "none" : fmt::format("{}", scenario.onset_s));
  c.metadata.set("condition", scenario.condition.name());
  c.metadata.set("peak_load_N", fmt::format("{}", scenario.condition.peak_load_N()));
  c.metadata.set("duration_s", fmt::format("{}", scenario.duration_s));
  c.metadata.set("study_seed", std::to_string(seed));
  return c;
}

}  // namespace emadiag
