#include "datasets/foreign_stand/family.h"

#include <array>
#include <stdexcept>

namespace foreign_stand {
namespace {

constexpr std::array kVariations{
    Variation{"reference", "continuous 2 kHz current loop, smooth power flow, no sensor effects",
              [](Config&) {}},
    Variation{"current_loop_1khz", "a continuous current loop of 1 kHz bandwidth",
              [](Config& c) { c.structure.current_bandwidth_hz = 1000; }},
    Variation{"current_loop_5khz", "a continuous current loop of 5 kHz bandwidth",
              [](Config& c) { c.structure.current_bandwidth_hz = 5000; }},
    Variation{"staircase_current", "the current is the command held between 12 kHz updates",
              [](Config& c) { c.structure.current_loop = CurrentLoop::kStaircase; }},
    Variation{"sharp_power_flow", "the efficiency switches with the sign of the power",
              [](Config& c) { c.structure.power_flow = PowerFlowSwitch::kSharp; }},
    Variation{"wide_friction_tanh", "dry friction smoothed as tanh(omega / 3 rad/s)",
              [](Config& c) { c.structure.friction_tanh_speed_rad_s = 3.0; }},
    Variation{"stiction", "dry friction as a sign with stiction (Karnopp, breakaway 1.4x)",
              [](Config& c) { c.structure.friction_shape = FrictionShape::kStiction; }},
    Variation{
        "skew_half_sample", "current and load sampled half a sample after the speed",
        [](Config& c) { c.sensors.current_skew_samples = c.sensors.load_skew_samples = 0.5; }},
    Variation{"skew_one_sample", "current sampled one sample after the speed",
              [](Config& c) { c.sensors.current_skew_samples = 1.0; }},
    Variation{"anti_alias", "every fast channel through a 2nd-order 800 Hz Butterworth",
              [](Config& c) { c.sensors.anti_alias_hz = 800; }},
    Variation{"quantized", "converters' LSBs: 5 um, 0.05 rad/s, 0.02 A, 10 N, 0.1 K",
              [](Config& c) { c.sensors.quantize = true; }},
    Variation{"parameters_30pct", "K_t +30 %, J -30 %, eta 0.7, b +30 %, R -30 %, thermal +30 %",
              [](Config& c) {
                Plant& p = c.plant;
                p.torque_constant_Nm_A *= 1.3, p.inertia_kg_m2 *= 0.7, p.efficiency = 0.7;
                p.viscous_Nm_s_rad *= 1.3, p.winding_resistance_ohm *= 0.7;
                p.winding_heat_capacity_J_K *= 1.3, p.nut_heat_capacity_J_K *= 1.3;
                p.winding_thermal_resistance_K_W *= 1.3, p.nut_thermal_resistance_K_W *= 1.3;
              }},
    Variation{"friction_heats_nut", "the nut is heated by friction alone, not the screw's loss",
              [](Config& c) { c.structure.thermal = ThermalTopology::kFrictionHeatsNut; }},
    Variation{"housing_node", "a housing node between winding, nut and ambient",
              [](Config& c) { c.structure.thermal = ThermalTopology::kHousingNode; }},
};

constexpr std::array kHidden{
    Hidden{"none", false, "nothing hidden", [](Config&) {}},
    Hidden{"coulomb_friction", true, "dry friction 0.08 N m",
           [](Config& c) { c.hidden.coulomb_Nm = 0.08; }},
    Hidden{"stribeck_friction", true, "0.12 N m excess at rest, falling as exp(-|omega| / 4)",
           [](Config& c) { c.hidden.stribeck_Nm = 0.12; }},
    Hidden{"efficiency_asymmetry", true, "back-driven efficiency 0.65",
           [](Config& c) { c.hidden.backdrive_efficiency = 0.65; }},
    Hidden{"backlash", true, "60 um of play whose flank the load force chooses",
           [](Config& c) { c.hidden.play_m = 60e-6; }},
    Hidden{"cogging_torque", true, "0.04 N m, 24 periods a revolution",
           [](Config& c) { c.hidden.cogging_Nm = 0.04; }},
    Hidden{"winding_resistance_temperature", true, "copper's 0.0039 / K",
           [](Config& c) { c.hidden.resistance_temp_coeff_1_K = 0.0039; }},
    Hidden{"thermal_coupling", true, "2 K/W between winding and nut",
           [](Config& c) { c.hidden.winding_nut_resistance_K_W = 2.0; }},
    Hidden{"churning_drag", true, "2.3e-5 N m s^2 omega |omega|",
           [](Config& c) { c.hidden.churning_drag_Nm_s2 = 2.3e-5; }},
    Hidden{"stroke_friction", false, "outside the catalog: 0.15 N m of dry friction at 8 +- 4 mm",
           [](Config& c) { c.hidden.stroke_friction_Nm = 0.15; }},
    Hidden{"torque_ripple", false,
           "outside the catalog: the motor's torque ripple, 3 % of K_t i at 18 periods a "
           "revolution",
           [](Config& c) { c.hidden.torque_ripple_fraction = 0.03; }},
};

template <class T, std::size_t N>
const T& find_named(const std::array<T, N>& all, std::string_view name, const char* what) {
  std::string names;
  for (const T& t : all) {
    if (t.name == name) return t;
    names += (names.empty() ? "" : ", ") + std::string(t.name);
  }
  throw std::invalid_argument("foreign_stand: unknown " + std::string(what) + " '" +
                              std::string(name) + "' (known: " + names + ")");
}

}  // namespace

std::span<const Variation> variations() {
  return kVariations;
}
std::span<const Hidden> hidden_effects() {
  return kHidden;
}
const Variation& find_variation(std::string_view name) {
  return find_named(kVariations, name, "variation");
}
const Hidden& find_hidden(std::string_view name) {
  return find_named(kHidden, name, "hidden effect");
}

Config case_config(const Case& k) {
  Config c;
  c.run.profile = k.profile;
  c.run.load = k.load;
  c.run.seconds = k.seconds;
  c.run.seed = k.seed;
  if (k.load == Load::kConstant) c.run.peak_load_N = 5000;
  find_variation(k.variation).apply(c);
  find_hidden(k.hidden).apply(c);
  return c;
}

std::string case_name(const Case& k) {
  return k.variation + "/" + k.hidden + "/" + (k.profile == Profile::kSine ? "sine" : "triangle") +
         "-" + (k.load == Load::kSpring ? "spring" : "constant") + "/" + std::to_string(k.seed);
}

std::vector<std::pair<std::string, std::string>> case_metadata(const Case& k) {
  return {{"source", "foreign_stand (datasets/foreign_stand, independent of lib/model)"},
          {"variation", k.variation},
          {"hidden_effect", k.hidden},
          {"profile", k.profile == Profile::kSine ? "sine" : "triangle"},
          {"load", k.load == Load::kSpring ? "spring" : "constant"},
          {"seed", std::to_string(k.seed)}};
}

}  // namespace foreign_stand
