#pragma once
// The EMA physics model: the base model of doc/model.md plus a list of catalog effects.
//
// States (SI): shaft angle theta [rad], shaft speed omega [rad/s], winding temperature T_w [K],
// nut temperature T_n [K]. Inputs: torque-producing current i [A] and the load force F on the rod
// [N, positive opposing extension]. Rod position x = l / (2 pi) theta.
//
//   theta' = omega
//   J omega' = K_t i - tau_screw(F, omega) - tau_f - tau_c
//   C_w T_w' = i^2 R - (T_w - T_amb) / R_w - G_wn (T_w - T_n)
//   C_n T_n' = P_screw + P_f - (T_n - T_amb) / R_n + G_wn (T_w - T_n)
//
// tau_screw applies the efficiency by power flow: with tau_s = l F / (2 pi), the motor supplies
// tau_s / eta_d while it drives the load (tau_s omega > 0) and receives tau_s eta_b while the load
// back-drives it. The switch is a logistic blend w(tau_s omega) that is smooth and keeps the screw
// loss P_screw = (tau_screw - tau_s) omega >= 0 at every instant (doc/model.md derives it).
// tau_f is every dissipative torque (viscous b omega and the friction effects), its power
// P_f = tau_f omega heats the nut; tau_c (cogging) is conservative.
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "lib/error.h"
#include "lib/model/effect.h"
#include "lib/model/effects_catalog.h"
#include "lib/model/parameter.h"
#include "lib/numerics/lane_dual.h"

namespace emadiag {

/// Indices of the base parameters in every model's ParameterSet (the base comes first).
enum BaseParameter : std::size_t {
  kScrewLead,
  kTorqueConstant,
  kInertia,
  kEfficiency,
  kViscousFriction,
  kWindingResistance,
  kWindingHeatCapacity,
  kWindingThermalResistance,
  kNutHeatCapacity,
  kNutThermalResistance,
  kAmbientTemperature,
  kBaseParameterCount
};

std::span<const ParameterSpec> base_parameter_specs();
/// The base parameters that explain frees with a candidate effect of domain d (domain_of) in its
/// refits with and without it (ParameterSpec::refitted_with_effects): K_t, J, efficiency and
/// viscous friction for a mechanical effect; the winding and thermal resistances for a thermal
/// one. In base-model order.
std::vector<std::string> parameters_refitted_with(ParameterDomain d);

/// Smoothing power of the driving/back-driven switch [W]: well below the test loads' power.
inline constexpr double kPowerFlowSmoothing = 1.0;
/// |s| = |tau_s omega| / kPowerFlowSmoothing beyond which the switch's blend is 0 or 1 to the last
/// bit (see EmaModel::rates): the screw there is purely driving or purely back-driven.
inline constexpr double kPowerFlowSaturated = 50.0;
/// The switch variable s = tau_s omega / kPowerFlowSmoothing, tau_s = (l / 2 pi) F the load's
/// torque on the shaft: positive while the motor drives the load, negative while the load
/// back-drives the motor. One order of operations for every caller that tests it against
/// kPowerFlowSaturated (the input gains, identification's input-noise term, explain).
template <class R, class F, class W, class P = double>
auto power_flow(const R& rod_per_radian, const F& load_force, const W& omega,
                const P& width = kPowerFlowSmoothing) {
  return rod_per_radian * load_force * omega / width;
}

/// What EmaModel::rates computes: everything; the mechanics (theta', omega' and the torques); or
/// only the torques and the losses that heat the nut (screw and friction).
enum class RatesScope { kFull, kMechanics, kLosses };

inline double value_of(double x) {
  return x;
}
template <class D>
double value_of(const Eigen::AutoDiffScalar<D>& x) {
  return x.value();
}

/// x > bound (every lane of a LaneDual).
template <class T>
bool everywhere_above(const T& x, double bound) {
  if constexpr (kIsLaneDual<T>)
    return (x.v > bound).all();
  else
    return value_of(x) > bound;
}
/// x < bound (every lane of a LaneDual).
template <class T>
bool everywhere_below(const T& x, double bound) {
  if constexpr (kIsLaneDual<T>)
    return (x.v < bound).all();
  else
    return value_of(x) < bound;
}

/// w = 1 / (1 + c exp(-s)), written per sign of s so that neither the value nor its derivative
/// overflows (LaneDual: per lane, from exp(-|s|)).
template <class T>
T power_flow_blend(const T& s, const T& c) {
  using std::exp;
  if constexpr (kIsLaneDual<T>) {
    const T e = exp(-abs(s));
    return where(s.v >= 0.0, 1.0 / (1.0 + c * e), e / (e + c));
  } else if (value_of(s) >= 0.0) {
    return 1.0 / (1.0 + c * exp(-s));
  } else {
    const T e = exp(s);
    return e / (e + c);
  }
}

template <class T>
struct EmaState {
  T theta, omega, winding_temperature, nut_temperature;
};

template <class T>
struct EmaInputs {
  T current, load_force;
};

/// Where the power goes at one instant [W]. Balance: electrical = mechanical + copper + screw +
/// friction + d(kinetic)/dt + conservative, exactly, by construction.
template <class T>
struct EmaPower {
  T electrical;     ///< i^2 R + K_t i omega: into the motor's terminals
  T mechanical;     ///< tau_s omega = F v: into the load
  T copper_loss;    ///< i^2 R, heats the winding
  T screw_loss;     ///< (tau_screw - tau_s) omega >= 0, heats the nut
  T friction_loss;  ///< tau_f omega, heats the nut
  T kinetic_rate;   ///< J omega omega'
  T conservative;   ///< tau_c omega, into the cogging field
  T winding_to_ambient, nut_to_ambient, winding_to_nut;
};

template <class T>
struct EmaRates {
  EmaState<T> derivative;
  EmaPower<T> power;
  T screw_torque;     ///< tau_screw: what the screw takes from the shaft [N m]
  T friction_torque;  ///< tau_f, every dissipative torque [N m]
  double backlash_gap = 0.0;
};

class EmaModel {
 public:
  /// The base model at its defaults.
  EmaModel();
  /// Base plus these effects (at their defaults); InputError on an unknown or repeated effect.
  explicit EmaModel(const std::vector<std::string>& effects);

  /// Adds an effect at its defaults; InputError when unknown or already present.
  void add_effect(const std::string& name);
  bool has_effect(std::string_view name) const;
  /// Effects in catalog order.
  const std::vector<const Effect*>& effects() const { return effects_; }
  std::vector<std::string> effect_names() const;
  /// Whether an effect models the load (EffectTraits::models_the_load): the recordings' load
  /// channel may then be absent.
  bool models_the_load() const { return models_the_load_; }

  ParameterSet& parameters() { return parameters_; }
  const ParameterSet& parameters() const { return parameters_; }
  double parameter(std::string_view name) const { return parameters_.value(name); }
  /// The parameter of the play between motor angle and rod (ParameterRole::kinematic_play), or
  /// nullptr when no effect of the model has one.
  const Parameter* kinematic_play() const;
  /// The first parameter of that role, or nullptr.
  const Parameter* parameter_with_role(ParameterRole role) const;

  /// Screw lead over 2 pi: rod metres per shaft radian.
  double rod_per_radian() const { return parameters_.all()[kScrewLead].value / (2.0 * M_PI); }

  /// Width of the power flow's switch [W]: power_flow_switch's, or kPowerFlowSmoothing.
  double power_flow_width() const {
    return has_effect("power_flow_switch") ? parameter("power_flow_width_W") : kPowerFlowSmoothing;
  }

  /// The load force on the rod the dynamics see [N] at shaft angle theta [rad] and speed omega
  /// [rad/s]: the measured one plus what an effect that models the load adds (unmeasured_load).
  double load_force(double theta, double omega, double measured) const;

  /// Rates and power flows with parameter vector p (in parameters() order). With
  /// RatesScope::kMechanics only theta', omega' and the torques are computed (the power flows and
  /// thermal rates are left unset): identification's hot loop needs no more. The inputs may be
  /// double while T is a Dual (measured inputs carry no derivative; products with them are
  /// cheaper).
  template <class T, RatesScope kScope = RatesScope::kFull, class U = T>
  EmaRates<T> rates(std::span<const T> p, const EmaState<T>& x, const EmaInputs<U>& u) const;
  EmaRates<double> rates(const EmaState<double>& x, const EmaInputs<double>& u) const;

  /// The shaft's gains from its two inputs at (x, u): d omega'/d i = K_t / J [rad/s^2 per A] and
  /// d omega'/d F = -(d tau_screw / d F) / J [rad/s^2 per N], the latter through the power-flow
  /// blend (d tau_screw / d tau_s = m + s (1/eta_d - eta_b) w (1 - w), m = w / eta_d + (1 - w)
  /// eta_b). No effect of the catalog reads the current or the load (the test
  /// EmaModel.InputGainsAreTheRatesDerivatives holds every effect to that).
  template <class T>
  EmaInputs<T> input_gains(std::span<const T> p, const EmaState<T>& x,
                           const EmaInputs<double>& u) const;

 private:
  // The base terms of p with every effect applied at (x, u).
  template <class T, class U>
  EmaTerms<T> terms(std::span<const T> p, const EmaState<T>& x, const EmaInputs<U>& u) const;
  void rebuild_parameters(const ParameterSet* previous);
  std::vector<const Effect*> effects_;
  std::vector<std::size_t> offsets_, counts_;  // first parameter and parameter count of each effect
  bool models_the_load_ = false;               // an effect adds an unmeasured load
  ParameterSet parameters_;
};

template <class T, class U>
EmaTerms<T> EmaModel::terms(std::span<const T> p, const EmaState<T>& x,
                            const EmaInputs<U>& u) const {
  // Member by member: a braced initializer has the compiler zero the whole struct first.
  EmaTerms<T> terms;
  terms.efficiency_drive = p[kEfficiency];
  terms.efficiency_backdrive = p[kEfficiency];
  terms.friction_torque = p[kViscousFriction] * x.omega;
  terms.conservative_torque = T(0.0);
  terms.winding_resistance = p[kWindingResistance];
  terms.winding_nut_conductance = T(0.0);
  terms.unmeasured_load_force = T(0.0);
  terms.power_flow_width = T(kPowerFlowSmoothing);
  terms.power_flow_centre = T(0.0);
  if constexpr (kIsLaneDual<T>) {
    EMADIAG_CHECK(effects_.empty(), "four-lane rates serve the base model only");
  } else if (!effects_.empty()) {
    const EmaOperatingPoint<T> op{x.theta,           p[kScrewLead] * (x.theta / (2.0 * M_PI)),
                                  x.omega,           T(u.current),
                                  T(u.load_force),   x.winding_temperature,
                                  x.nut_temperature, p[kAmbientTemperature]};
    for (std::size_t k = 0; k < effects_.size(); ++k)
      effects_[k]->apply(p.subspan(offsets_[k], counts_[k]), op, terms);
  }
  return terms;
}

template <class T>
EmaInputs<T> EmaModel::input_gains(std::span<const T> p, const EmaState<T>& x,
                                   const EmaInputs<double>& u) const {
  const EmaTerms<T> t = terms<T>(p, x, u);
  const T &eta_d = t.efficiency_drive, &eta_b = t.efficiency_backdrive;
  const T inv_eta_d = 1.0 / eta_d;
  const T lead = p[kScrewLead] / (2.0 * M_PI);
  // s_p = tau_s omega / P_w; the blend's variable s = s_p - P_c / P_w (the switch's centre)
  const T s_p =
      power_flow(lead, u.load_force + t.unmeasured_load_force, x.omega, t.power_flow_width);
  const T s = s_p - t.power_flow_centre / t.power_flow_width;
  T slope;  // d tau_screw / d tau_s
  if (everywhere_above(s, kPowerFlowSaturated)) {
    slope = inv_eta_d;
  } else if (everywhere_below(s, -kPowerFlowSaturated)) {
    slope = eta_b;
  } else {
    const T w = power_flow_blend<T>(s, (inv_eta_d - 1.0) / (1.0 - eta_b));
    slope = w * inv_eta_d + (1.0 - w) * eta_b + s_p * (inv_eta_d - eta_b) * w * (1.0 - w);
  }
  return {p[kTorqueConstant] / p[kInertia], -lead * slope / p[kInertia]};
}

template <class T, RatesScope kScope, class U>
EmaRates<T> EmaModel::rates(std::span<const T> p, const EmaState<T>& x,
                            const EmaInputs<U>& u) const {
  using std::exp;
  const EmaTerms<T> terms = this->terms<T>(p, x, u);

  T tau_s = p[kScrewLead] * (u.load_force / (2.0 * M_PI));
  // (the four-lane rates serve the base model, which has no unmeasured load)
  if constexpr (!kIsLaneDual<T>)
    if (models_the_load_) tau_s += p[kScrewLead] * (terms.unmeasured_load_force / (2.0 * M_PI));
  // The blend w = 1 / (1 + c exp(-s)) of the driving (w = 1) and back-driven (w = 0) torques, with
  // s = tau_s omega / P_eps and c = (1 - w*) / w* = (1 / eta_d - 1) / (1 - eta_b): w* makes the
  // loss vanish exactly where tau_s omega changes sign, and the blend keeps the sign of the loss
  // equal to the sign of tau_s omega (so the loss is never negative). Beyond |s| = 50 the blend is
  // 0 or 1 to the last bit (c e^-50 < 1e-16 for c < 5e5; c = 1 / eta with equal efficiencies) and
  // the exp, the dearest part of the rate, is skipped.
  const T &eta_d = terms.efficiency_drive, &eta_b = terms.efficiency_backdrive;
  const T inv_eta_d = 1.0 / eta_d;
  T s;
  if constexpr (kIsLaneDual<T>)
    s = tau_s * x.omega / kPowerFlowSmoothing;
  else
    s = (tau_s * x.omega - terms.power_flow_centre) / terms.power_flow_width;
  T tau_screw;
  if (everywhere_above(s, kPowerFlowSaturated)) {
    tau_screw = tau_s * inv_eta_d;
  } else if (everywhere_below(s, -kPowerFlowSaturated)) {
    tau_screw = tau_s * eta_b;
  } else {
    const T w = power_flow_blend<T>(s, (inv_eta_d - 1.0) / (1.0 - eta_b));
    tau_screw = tau_s * (w * inv_eta_d + (1.0 - w) * eta_b);
  }

  EmaRates<T> r;
  r.backlash_gap = terms.backlash_gap;
  r.screw_torque = tau_screw;
  r.friction_torque = terms.friction_torque;
  EmaPower<T>& pw = r.power;
  if constexpr (kScope != RatesScope::kMechanics) {
    pw.screw_loss = (tau_screw - tau_s) * x.omega;
    pw.friction_loss = terms.friction_torque * x.omega;
    if constexpr (kScope == RatesScope::kLosses) return r;
  }
  const U i = u.current;
  const T motor_torque = p[kTorqueConstant] * i;
  const T omega_dot =
      (motor_torque - tau_screw - terms.friction_torque - terms.conservative_torque) / p[kInertia];
  r.derivative.theta = x.omega;
  r.derivative.omega = omega_dot;
  if constexpr (kScope == RatesScope::kMechanics) return r;
  pw.copper_loss = i * i * terms.winding_resistance;
  pw.electrical = pw.copper_loss + motor_torque * x.omega;
  pw.mechanical = tau_s * x.omega;
  pw.kinetic_rate = p[kInertia] * x.omega * omega_dot;
  pw.conservative = terms.conservative_torque * x.omega;
  pw.winding_to_ambient =
      (x.winding_temperature - p[kAmbientTemperature]) / p[kWindingThermalResistance];
  pw.nut_to_ambient = (x.nut_temperature - p[kAmbientTemperature]) / p[kNutThermalResistance];
  pw.winding_to_nut = terms.winding_nut_conductance * (x.winding_temperature - x.nut_temperature);

  r.derivative.winding_temperature =
      (pw.copper_loss - pw.winding_to_ambient - pw.winding_to_nut) / p[kWindingHeatCapacity];
  r.derivative.nut_temperature =
      (pw.screw_loss + pw.friction_loss - pw.nut_to_ambient + pw.winding_to_nut) /
      p[kNutHeatCapacity];
  return r;
}

}  // namespace emadiag
