// The effects of the catalog. Each one: its parameters (name, unit, default, bounds, meaning), what
// it adds to the terms, and what excitation reveals it. Equations and value reasoning:
// doc/model.md.
#include "lib/model/effects_catalog.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <type_traits>

#include "lib/error.h"

namespace emadiag {
namespace {

template <class T>
T smooth_sign(const T& omega) {
  using std::tanh;
  return tanh(omega / kFrictionSmoothingSpeed);
}

// tau = T_c tanh(omega / omega_eps)
class CoulombFriction : public EffectImpl<CoulombFriction> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"coulomb_friction_Nm", "N m", 0.05, 0.0, 5.0,
                    "Coulomb (dry) friction torque on the motor shaft, independent of speed", 0.0}};
  static constexpr std::string_view kName = "coulomb_friction";
  static constexpr std::string_view kSummary =
      "dry friction: a constant torque opposing motion that flips sign with the speed";
  // Under a constant opposing load (F ~ F0 sign(v)) the dry torque is a constant times the load
  // torque wherever the speed is not near zero, i.e. a change of efficiency; only the reversals
  // tell them apart, and only where the samples resolve them (not a triangle's, where speed and
  // load flip within a sample).
  static constexpr std::string_view kExcitation =
      "speed reversals the samples resolve (slow ones: a sine profile), or a load that does not "
      "follow the speed's sign (a spring load)";
  static constexpr EffectTraits kTraits{.mimics_efficiency_under_opposing_load = true,
                                        .misfit_shape = "dry_friction"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    t.friction_torque += p[0] * smooth_sign(x.omega);
  }
};

// tau = T_s exp(-(omega / omega_s)^2) tanh(omega / omega_eps): friction in excess of Coulomb at
// low speed, falling off over the Stribeck speed.
class StribeckFriction : public EffectImpl<StribeckFriction> {
  // explain's screen tries a slow, a middling and a fast fall-off
  static constexpr std::array kSpeeds{1.0, 5.0, 20.0};

 public:
  static constexpr std::array kParams{
      ParameterSpec{"stribeck_friction_Nm", "N m", 0.05, 0.0, 5.0,
                    "breakaway friction in excess of the Coulomb level, at zero speed", 0.0},
      ParameterSpec{"stribeck_speed_rad_s", "rad/s", 5.0, 0.1, 100.0,
                    "speed over which the excess friction falls off"}
          .as_shape(kSpeeds)
          .estimated_by_the_fit()};
  static constexpr std::string_view kName = "stribeck_friction";
  static constexpr std::string_view kSummary =
      "Stribeck friction: extra friction at low speed that falls off as the speed grows";
  static constexpr std::string_view kExcitation =
      "speed reversals and a range of speeds (slow and fast passes)";
  static constexpr EffectTraits kTraits{.acts_at_low_speed_only = true,
                                        .misfit_shape = "low_speed_friction"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    using std::exp;
    const T r = x.omega / p[1];
    t.friction_torque += p[0] * exp(-(r * r)) * smooth_sign(x.omega);
  }
};

// The back-driven efficiency becomes a parameter of its own (the base uses one efficiency both
// ways).
class EfficiencyAsymmetry : public EffectImpl<EfficiencyAsymmetry> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"backdrive_efficiency", "-", 0.8, 0.2, 0.99,
                    "screw efficiency while the load back-drives the motor"}
          .absent_at_value_of("efficiency")};
  static constexpr std::string_view kName = "efficiency_asymmetry";
  static constexpr std::string_view kSummary =
      "the screw's efficiency differs between driving and being back-driven";
  static constexpr std::string_view kExcitation =
      "both power-flow directions: an aiding load (spring returning, load sign changes)";
  static constexpr EffectTraits kTraits{.needs_back_driven_power = true,
                                        .acts_on_the_screw_efficiency = true,
                                        .misfit_shape = "back_driven_load"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>&, EmaTerms<T>& t) {
    t.efficiency_backdrive = p[0];
  }
};

// A dead zone between nut and rod: the rod (LVDT) lags the nut by up to half the gap either way.
class Backlash : public EffectImpl<Backlash> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"backlash_m", "m", 2e-5, 0.0, 1e-3, "total axial play between nut and rod", 0.0}
          .as_kinematic_play()};
  static constexpr std::string_view kName = "backlash";
  static constexpr std::string_view kSummary =
      "axial play between nut and rod: the rod stops while the nut crosses the gap";
  static constexpr std::string_view kExcitation = "position reversals";
  static constexpr EffectTraits kTraits{.needs_a_motor_side_angle = true};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>&, EmaTerms<T>& t) {
    if constexpr (std::is_same_v<T, double>)
      t.backlash_gap = p[0];
    else
      t.backlash_gap = p[0].value();
  }
};

// tau = T_cog sin(N theta): the magnets' preference for some rotor positions; conservative.
class CoggingTorque : public EffectImpl<CoggingTorque> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"cogging_torque_Nm", "N m", 0.02, 0.0, 1.0, "cogging torque amplitude", 0.0},
      ParameterSpec{"cogging_periods_per_rev", "1/rev", 36.0, 1.0, 200.0,
                    "cogging periods per motor revolution (lcm of slots and poles)"}
          .as_shape()};
  static constexpr std::string_view kName = "cogging_torque";
  static constexpr std::string_view kSummary =
      "cogging: a torque ripple periodic in the rotor angle";
  static constexpr std::string_view kExcitation = "slow motion over many revolutions";
  static constexpr EffectTraits kTraits{.depends_on_rotor_angle = true,
                                        .periods_per_rev_parameter = "cogging_periods_per_rev"};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    using std::sin;
    t.conservative_torque += p[0] * sin(p[1] * x.theta);
  }
};

// R = R_0 (1 + alpha (T_w - T_amb)): copper's resistance grows with its temperature.
class WindingResistanceTemperature : public EffectImpl<WindingResistanceTemperature> {
 public:
  static constexpr std::array kParams{ParameterSpec{
      "winding_temperature_coefficient_1_K", "1/K", 0.00393, 0.0, 0.01,
      "relative change of winding resistance per kelvin above ambient (copper: 0.00393)", 0.0}
                                          .as_thermal()};
  static constexpr std::string_view kName = "winding_resistance_temperature";
  static constexpr std::string_view kSummary =
      "the winding resistance rises with winding temperature, so heating accelerates";
  // At a steady mean current the coefficient is the base model with another resistance and
  // thermal resistance (doc/workbench.md): the swing alone does not show it.
  static constexpr std::string_view kExcitation =
      "a winding warm-up of several kelvin during which the current's level changes (a cold "
      "start with a load step)";
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    t.winding_resistance *= 1.0 + p[0] * (x.winding_temperature - x.ambient_temperature);
  }
};

// A heat path between winding and nut (through shaft, bearings and housing).
class ThermalCoupling : public EffectImpl<ThermalCoupling> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"winding_nut_thermal_resistance_K_W", "K/W", 4.0, 0.05, 1e4,
                    "thermal resistance of the heat path from winding to nut", 1e4}
          .as_thermal()};
  static constexpr std::string_view kName = "thermal_coupling";
  static constexpr std::string_view kSummary =
      "winding and nut exchange heat, so each temperature follows the other's losses";
  static constexpr std::string_view kExcitation =
      "winding and nut temperatures that differ and change at different rates";
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>&, EmaTerms<T>& t) {
    t.winding_nut_conductance += 1.0 / p[0];
  }
};

// A jammed ball return: balls stop recirculating in one circuit and slide, so the screw behaves
// more like a less efficient (towards a jackscrew) one in both power-flow directions.
class BallJam : public EffectImpl<BallJam> {
 public:
  static constexpr std::array kParams{ParameterSpec{
      "jam_efficiency_factor", "-", 0.7, 0.1, 1.0,
      "factor on the screw efficiency (both directions) with one ball return jammed", 1.0}};
  static constexpr std::string_view kName = "ball_jam";
  static constexpr std::string_view kSummary =
      "ball return jam: lower screw efficiency, more current and nut heat";
  static constexpr std::string_view kExcitation = "load (the loss scales with the load power)";
  static constexpr EffectTraits kTraits{.acts_on_the_screw_efficiency = true};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>&, EmaTerms<T>& t) {
    t.efficiency_drive *= p[0];
    t.efficiency_backdrive *= p[0];
  }
};

// A spall on the screw: each time a ball rolls over the flaw it drags, a narrow friction pulse
// periodic in the shaft angle: tau = A ((1 + cos(N theta)) / 2)^16 tanh(omega / omega_eps).
class Spall : public EffectImpl<Spall> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"spall_torque_Nm", "N m", 0.15, 0.0, 5.0,
                    "peak drag torque while a ball crosses the spall", 0.0},
      ParameterSpec{"spall_events_per_rev", "1/rev", 3.0, 0.1, 50.0,
                    "ball crossings of the spall per screw revolution"}
          .as_shape()};
  static constexpr std::string_view kName = "spall";
  static constexpr std::string_view kSummary =
      "spall: friction pulses (and vibration impulses) each time a ball crosses the flaw";
  static constexpr std::string_view kExcitation = "motion across the spalled region";
  static constexpr EffectTraits kTraits{.depends_on_rotor_angle = true,
                                        .periods_per_rev_parameter = "spall_events_per_rev",
                                        .impacts_the_structure = true};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    using std::cos;
    T bump = 0.5 * (1.0 + cos(p[1] * x.theta));
    bump = bump * bump;  // ^2
    bump = bump * bump;  // ^4
    bump = bump * bump;  // ^8
    bump = bump * bump;  // ^16
    t.friction_torque += p[0] * bump * smooth_sign(x.omega);
  }
};

// A load on the rod that the recording's load channel does not hold (no load cell, or one with an
// offset): F = F_measured + F0 + k x, a constant and a spring in the rod position. Its parameters
// are estimated with the actuator's, the load then a known-structure disturbance. A load of
// constant magnitude that always opposes the motion (F0 sign(v)) is not in it: that is a torque
// of the same shape as dry friction, which no fit can tell apart without a load cell.
class UnmeasuredLoad : public EffectImpl<UnmeasuredLoad> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"unmeasured_load_N", "N", 0.0, -1e5, 1e5,
                    "constant load on the rod beyond the measured one, positive opposing extension",
                    0.0},
      ParameterSpec{"unmeasured_load_stiffness_N_per_m", "N/m", 0.0, -1e7, 1e7,
                    "load per metre of rod position beyond the measured one (a spring)", 0.0}};
  static constexpr std::string_view kName = "unmeasured_load";
  static constexpr std::string_view kSummary =
      "a load the recording does not measure: a constant plus a spring in the rod position";
  static constexpr std::string_view kExcitation =
      "motion over the stroke (the spring) and both directions of motion (the constant, apart "
      "from friction)";
  static constexpr EffectTraits kTraits{
      .depends_on_rotor_angle = true,
      .models_the_load = true,
      .fit_caution =
          "the load is estimated as F = F0 + k x ({0}: {1}). A load of constant magnitude that "
          "always opposes the motion is not in that structure: it has the shape of dry "
          "friction, and shows as friction."};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>& x, EmaTerms<T>& t) {
    t.unmeasured_load_force += p[0] + p[1] * x.rod_position;
  }
};

// The width of the power flow's switch (ema_model.h: the blend w(tau_s omega / P_w) between the
// driving and the back-driven efficiency), as a parameter: a rig's screw changes over with its
// own sharpness (the balls' load reversing, the preload), and near every speed reversal under
// load the torque difference (1/eta - eta) tau_s across the switch dwarfs a friction effect.
class PowerFlowSwitch : public EffectImpl<PowerFlowSwitch> {
 public:
  static constexpr std::array kParams{
      ParameterSpec{"power_flow_width_W", "W", 1.0, 0.01, 100.0,
                    "power over which the screw's efficiency switches between driving and "
                    "back-driven"}
          .as_shape()
          .estimated_by_the_fit(),
      ParameterSpec{"power_flow_centre_W", "W", 0.0, -100.0, 100.0,
                    "power at which the switch is centred, from where the screw's loss changes "
                    "sign (a switch centred elsewhere has a loss of the other sign within it)",
                    0.0}};
  static constexpr std::string_view kName = "power_flow_switch";
  static constexpr std::string_view kSummary =
      "the power flow's switch between the driving and back-driven efficiency, its width fitted";
  static constexpr std::string_view kExcitation =
      "speed reversals or load sign changes under load, which the samples resolve";
  static constexpr EffectTraits kTraits{.shapes_the_base_model = true,
                                        .acts_at_the_power_flow_switch = true};
  template <class T>
  static void contribute(std::span<const T> p, const EmaOperatingPoint<T>&, EmaTerms<T>& t) {
    t.power_flow_width = p[0];
    t.power_flow_centre = p[1];
  }
};

const CoulombFriction kCoulomb;
const StribeckFriction kStribeck;
const EfficiencyAsymmetry kAsymmetry;
const Backlash kBacklash;
const CoggingTorque kCogging;
const WindingResistanceTemperature kWindingRt;
const ThermalCoupling kThermalCoupling;
const BallJam kBallJam;
const Spall kSpall;
const UnmeasuredLoad kUnmeasuredLoad;
const PowerFlowSwitch kPowerFlowSwitch;

// Order matters where effects modify the same term: efficiency_asymmetry sets the back-driven
// efficiency before ball_jam scales both.
const std::array<const Effect*, 11> kCatalog{
    &kCoulomb,         &kStribeck, &kAsymmetry, &kBacklash,       &kCogging,        &kWindingRt,
    &kThermalCoupling, &kBallJam,  &kSpall,     &kUnmeasuredLoad, &kPowerFlowSwitch};

}  // namespace

std::span<const Effect* const> effects_catalog() {
  return kCatalog;
}

std::string effect_names() {
  std::string out;
  for (const Effect* e : kCatalog) out += (out.empty() ? "" : ", ") + std::string(e->name());
  return out;
}

const Effect& find_effect(std::string_view name) {
  for (const Effect* e : kCatalog)
    if (e->name() == name) return *e;
  throw InputError(fmt::format("unknown effect '{}'; the catalog has: {}", name, effect_names()));
}

const ParameterSpec* catalog_parameter_with_role(ParameterRole role) {
  for (const Effect* e : kCatalog)
    if (const ParameterSpec* s = parameter_with_role(*e, role)) return s;
  return nullptr;
}

std::size_t catalog_position(const Effect& effect) {
  for (std::size_t k = 0; k < kCatalog.size(); ++k)
    if (kCatalog[k] == &effect) return k;
  EMADIAG_CHECK(false, "effect not in the catalog");
  return 0;
}

}  // namespace emadiag
