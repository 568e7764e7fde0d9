#include "datasets/foreign_stand_run.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <stdexcept>

#include "datasets/foreign_stand/family.h"
#include "datasets/sensor_fault_sink.h"
#include "datasets/sensor_faults.h"
#include "datasets/test_stand.h"
#include "lib/error.h"
#include "lib/random.h"

namespace emadiag {
namespace {

// Sensor noise at the fast rate: the rate the test stand's accelerometers sample at.
constexpr int kFastPerSample = 8;
constexpr double kChunkS = 0.5;

foreign_stand::Config stand_config(const std::string& variation, const Scenario& s,
                                   std::uint64_t seed, const std::vector<std::string>& effects) {
  foreign_stand::Case k;
  k.variation = variation;
  k.profile = s.condition.profile == MotionProfile::kSine ? foreign_stand::Profile::kSine
                                                          : foreign_stand::Profile::kTriangle;
  k.load = s.condition.load == LoadType::kSpring ? foreign_stand::Load::kSpring
                                                 : foreign_stand::Load::kConstant;
  k.seconds = s.duration_s;
  // a sensor fault's run is the nominal run, the fault on its outputs
  const bool component = is_component_fault(s.fault);
  const Scenario run{s.condition, component ? s.fault : "nominal", s.duration_s, s.onset_s};
  k.seed = Rng::derive(seed, "foreign/" + variation + "/" + run.name()).next();
  foreign_stand::Config c;
  try {
    c = foreign_stand::case_config(k);
    for (const std::string& e : effects) {
      const foreign_stand::Hidden& h = foreign_stand::find_hidden(e);
      if (!h.in_catalog)
        throw std::invalid_argument(fmt::format("foreign_stand: '{}' is not a catalog effect", e));
      h.apply(c);
    }
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  c.run.peak_load_N = s.condition.peak_load_N();
  c.fast.per_sample = kFastPerSample;
  if (component) {
    c.fault.kind = s.fault == "ball_jam" ? foreign_stand::ComponentFault::kBallJam
                                         : foreign_stand::ComponentFault::kSpall;
    c.fault.onset_s = s.onset_s;
  }
  return c;
}

Metadata run_metadata(const std::string& variation, const Scenario& s, std::uint64_t seed) {
  Metadata m;
  m.set("source", "foreign_stand (datasets/foreign_stand, independent of lib/model)");
  m.set("variation", variation);
  m.set("scenario", s.name());
  m.set("class", s.fault);
  m.set("fault_onset_s", s.fault == "nominal" ? "none" : fmt::format("{}", s.onset_s));
  m.set("condition", s.condition.name());
  m.set("peak_load_N", fmt::format("{}", s.condition.peak_load_N()));
  m.set("duration_s", fmt::format("{}", s.duration_s));
  m.set("study_seed", std::to_string(seed));
  return m;
}

// The stand's chunks as the two rate groups of the test stand's layout.
void stream(const foreign_stand::Config& c, const Metadata& metadata, RecordingSink& sink) {
  TestStandConfig layout;
  layout.fast_rate_hz = c.run.sample_rate_hz * c.fast.per_sample;
  layout.slow_decimation = c.fast.per_sample;
  sink.begin(metadata, test_stand_layouts(layout));
  foreign_stand::simulate(c, kChunkS, [&](foreign_stand::Record&& r) {
    sink.write(0, {r.position_cmd_m, r.position_m, r.velocity_rad_s, r.current_A, r.load_N,
                   r.temp_motor_K, r.temp_nut_K});
    sink.write(1, {r.accel_x, r.accel_y, r.accel_z, r.accel_nut, r.phase_a, r.phase_b, r.phase_c});
  });
  sink.end();
}

}  // namespace

std::vector<std::string> foreign_stand_variations() {
  std::vector<std::string> out;
  for (const foreign_stand::Variation& v : foreign_stand::variations()) out.emplace_back(v.name);
  return out;
}

std::vector<std::string> foreign_stand_effects() {
  std::vector<std::string> out;
  for (const foreign_stand::Hidden& h : foreign_stand::hidden_effects())
    if (h.in_catalog) out.emplace_back(h.name);
  return out;
}

void simulate_foreign_scenario(const std::string& variation, const Scenario& s, std::uint64_t seed,
                               RecordingSink& sink, const std::vector<std::string>& effects) {
  const foreign_stand::Config c = stand_config(variation, s, seed, effects);
  Metadata metadata = run_metadata(variation, s, seed);
  if (!effects.empty()) metadata.set("hidden_effects", fmt::format("{}", fmt::join(effects, " ")));
  if (s.fault == "nominal" || is_component_fault(s.fault)) return stream(c, metadata, sink);
  SensorFaultSink faulty(sink, {paper_sensor_fault(s.fault, s.onset_s)}, c.run.seed, s.duration_s);
  stream(c, metadata, faulty);
}

Recording foreign_scenario_recording(const std::string& variation, const Scenario& s,
                                     std::uint64_t seed, const std::vector<std::string>& effects) {
  MemoryRecordingSink sink;
  simulate_foreign_scenario(variation, s, seed, sink, effects);
  return std::move(sink.recording());
}

EmaModel foreign_stand_datasheet() {
  const foreign_stand::Plant p;
  EmaModel m;
  ParameterSet& q = m.parameters();
  q.set_value("screw_lead_m", p.lead_m);
  q.set_value("winding_resistance_ohm", p.winding_resistance_ohm);
  q.set_value("winding_heat_capacity_J_K", p.winding_heat_capacity_J_K);
  q.set_value("winding_thermal_resistance_K_W", p.winding_thermal_resistance_K_W);
  q.set_value("nut_heat_capacity_J_K", p.nut_heat_capacity_J_K);
  q.set_value("nut_thermal_resistance_K_W", p.nut_thermal_resistance_K_W);
  q.set_value("ambient_temperature_K", p.ambient_K);
  return m;
}

}  // namespace emadiag
