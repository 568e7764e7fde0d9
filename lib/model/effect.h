#pragma once
// A physical effect: a named, documented unit that adds terms and parameters to the base EMA model.
//
// The base model and every effect build an EmaTerms together at each instant: the base sets the
// efficiencies, viscous friction and winding resistance; each effect, in catalog order, adds to or
// modifies them (coulomb_friction adds a torque, efficiency_asymmetry replaces the back-driven
// efficiency, ball_jam scales both efficiencies, ...). The dynamics (ema_model.h) then use only the
// terms, so one catalog serves the simulator (the truth), identification (the fit) and the
// workbench (the candidates). doc/model.md has every effect's equations.
//
// Effects are evaluated for double and for Dual (forward-mode automatic differentiation), so
// identification gets exact derivatives through the same code the simulator runs.
#include <cmath>
#include <span>
#include <string_view>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "lib/model/parameter.h"

namespace emadiag {

/// Forward-mode dual number with up to kMaxDualDirections derivative directions, stored inline
/// (no heap allocation per operation).
inline constexpr int kMaxDualDirections = 40;
using DualVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDualDirections, 1>;
using Dual = Eigen::AutoDiffScalar<DualVector>;
/// Dual numbers of a fixed width: every operation is N-wide and unrolled, several times cheaper
/// than Dual's runtime width where the directions fit (identification picks the smallest that
/// holds its free parameters; unused directions stay zero).
template <int N>
using FixedDual = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;
using Dual8 = FixedDual<8>;
using Dual16 = FixedDual<16>;

/// What an effect may read at one instant (SI).
template <class T>
struct EmaOperatingPoint {
  T theta;                ///< motor shaft angle [rad]
  T rod_position;         ///< l theta / (2 pi), the rod's position the angle makes [m]
  T omega;                ///< motor shaft speed [rad/s]
  T current;              ///< torque-producing current [A]
  T load_force;           ///< load on the rod, positive opposing extension [N]
  T winding_temperature;  ///< [K]
  T nut_temperature;      ///< [K]
  T ambient_temperature;  ///< [K]
};

/// The terms the dynamics use, built by the base model and its effects.
template <class T>
struct EmaTerms {
  T efficiency_drive;      ///< screw efficiency while the motor drives the load [-]
  T efficiency_backdrive;  ///< while the load back-drives the motor [-]
  T friction_torque;       ///< dissipative torque on the shaft, sign of omega [N m]; heats the nut
  T conservative_torque;   ///< position-dependent torque that stores and returns energy [N m]
  T winding_resistance;    ///< [ohm]
  T winding_nut_conductance;  ///< heat path winding -> nut [W/K]
  /// Load force on the rod that the recording's load channel does not hold, added to it [N]
  /// (positive opposing extension; unmeasured_load).
  T unmeasured_load_force;
  /// Power over which the screw's efficiency switches between driving and back-driven [W]
  /// (kPowerFlowSmoothing unless power_flow_switch sets it).
  T power_flow_width;
  /// Power at which that switch is centred, against the model's own centre (0: where the screw's
  /// loss changes sign with tau_s omega) [W].
  T power_flow_centre;
  double backlash_gap = 0.0;  ///< dead zone between nut and rod [m] (a shape, not differentiated)
};

/// The flags of Effect below, as an effect's static description sets them (all false unless said).
struct EffectTraits {
  bool needs_back_driven_power = false;
  bool acts_at_low_speed_only = false;
  bool mimics_efficiency_under_opposing_load = false;
  bool depends_on_rotor_angle = false;
  /// The effect's torque is as large where the motor turns fast as where it turns slowly (a
  /// spall's drag at fixed rotor angles): its refit must gain outside the slowest quarter of the
  /// speed rows too, or what it absorbs acts at low speed only (explain's at-speed signature).
  /// Not for a drag growing with the speed: its one-step gain over the viscous friction it
  /// trades with lies mostly at middle speeds (churning drag in the truth on our own stand:
  /// dBIC +1 on the faster half, +41 on the slower).
  bool acts_where_fast = false;
  /// For an effect periodic in the rotor angle: the parameter that holds its periods per
  /// revolution, so that explain can tell whether the samples resolve that period at the
  /// recording's speeds (a period needs a few samples; empty otherwise).
  std::string_view periods_per_rev_parameter = {};
  /// The effect shows only where the motor's angle and the rod's position are measured apart
  /// (play between them): a recording whose speed was derived from the rod position
  /// (`velocity_derived_from` in its metadata, lib/io/column_mapping.h) cannot show it.
  bool needs_a_motor_side_angle = false;
  /// The effect describes the load on the rod, not the actuator: a model with it may be fitted to
  /// and compared with recordings that have no load channel (the measured load is then 0), and
  /// explain never offers it as a missing physical effect.
  bool models_the_load = false;
  /// The effect changes the screw's efficiency (a factor on the load torque, or a direction's
  /// own): against an estimated load (models_the_load, no load channel) it is a change of the
  /// load's scale, which no fit can tell from the load itself.
  bool acts_on_the_screw_efficiency = false;
  /// The effect is a choice of the model's structure that the data can decide (the power flow's
  /// switch width), not a physical effect a recording can lack: identify estimates it where the
  /// recordings determine it, and explain never names it.
  bool shapes_the_base_model = false;
  /// The effect acts only where the power flow tau_s omega passes through the switch between
  /// the driving and the back-driven efficiency: where the load back-drives the screw, or at a
  /// speed reversal under load; a recording that crosses it at neither (a constant load reversing
  /// between two samples) cannot fit it.
  bool acts_at_the_power_flow_switch = false;
  /// The effect's events (periods_per_rev_parameter of them a revolution, while its first
  /// amplitude is above 0) are impacts that excite the structure: the simulator's accelerometers
  /// ring at each one (datasets/vibration.h).
  bool impacts_the_structure = false;
  /// The key of the misfit shape (workbench/misfit_shapes.h) the effect's torque has, so that a
  /// misfit of that shape names the effect; empty when none of the dictionary's.
  std::string_view misfit_shape = {};
  /// What a fit with the effect should always say about it, a format with {0} the effect's name
  /// and {1} its parameters' estimates (identification's cautions; empty: nothing).
  std::string_view fit_caution = {};
};

class Effect {
 public:
  virtual ~Effect() = default;
  virtual std::string_view name() const = 0;
  /// One line: what the effect is, physically.
  virtual std::string_view summary() const = 0;
  /// What a recording must contain for the effect to show (speed reversals, a temperature swing).
  virtual std::string_view excitation() const = 0;
  virtual std::span<const ParameterSpec> parameters() const = 0;
  /// True when the effect acts only while the load back-drives the screw (tau_s omega < 0), and
  /// elsewhere only inside the power flow's smoothed switch: a recording whose load always
  /// opposes the motion cannot show it.
  virtual bool needs_back_driven_power() const = 0;
  /// True when the effect's torque acts only below a speed set by its shape parameter (a
  /// Stribeck curve) and vanishes well above it: a recording whose speed crosses that band
  /// within a sample or two at every pass (a triangle profile's reversals) cannot show it.
  virtual bool acts_at_low_speed_only() const = 0;
  /// True when, under a load of constant magnitude that always opposes the motion
  /// (F = F0 sign(v)), the effect's torque is a constant times the load torque, i.e. a change of
  /// the efficiency, except while the load reverses (dry friction): such a recording shows it
  /// only where its samples resolve the load's reversals.
  virtual bool mimics_efficiency_under_opposing_load() const = 0;
  /// True when the effect's torque depends on the rotor angle (periodic in it): the one-step
  /// prediction takes each step's angle from the rod position, so a recording without a position
  /// channel cannot show it, and a model with it cannot be fitted to or compared with one.
  virtual bool depends_on_rotor_angle() const = 0;
  /// Every flag above, and the data the flags leave out, as the effect's description sets them.
  virtual EffectTraits traits() const = 0;
  /// Adds the effect's terms; p holds its own parameters in the order of parameters().
  virtual void apply(std::span<const double> p, const EmaOperatingPoint<double>& x,
                     EmaTerms<double>& terms) const = 0;
  virtual void apply(std::span<const Dual> p, const EmaOperatingPoint<Dual>& x,
                     EmaTerms<Dual>& terms) const = 0;
  virtual void apply(std::span<const Dual8> p, const EmaOperatingPoint<Dual8>& x,
                     EmaTerms<Dual8>& terms) const = 0;
  virtual void apply(std::span<const Dual16> p, const EmaOperatingPoint<Dual16>& x,
                     EmaTerms<Dual16>& terms) const = 0;
};

/// Implements Effect from Derived's static description (kName, kSummary, kExcitation, kParams,
/// and kTraits where a flag is true) and one template `contribute<T>` that serves every apply()
/// overload.
template <class Derived>
class EffectImpl : public Effect {
  static constexpr EffectTraits static_traits() {
    if constexpr (requires { Derived::kTraits; })
      return Derived::kTraits;
    else
      return {};
  }

 public:
  std::string_view name() const override { return Derived::kName; }
  std::string_view summary() const override { return Derived::kSummary; }
  std::string_view excitation() const override { return Derived::kExcitation; }
  std::span<const ParameterSpec> parameters() const override { return Derived::kParams; }
  bool needs_back_driven_power() const override { return static_traits().needs_back_driven_power; }
  bool acts_at_low_speed_only() const override { return static_traits().acts_at_low_speed_only; }
  bool mimics_efficiency_under_opposing_load() const override {
    return static_traits().mimics_efficiency_under_opposing_load;
  }
  bool depends_on_rotor_angle() const override { return static_traits().depends_on_rotor_angle; }
  EffectTraits traits() const override { return static_traits(); }
  void apply(std::span<const double> p, const EmaOperatingPoint<double>& x,
             EmaTerms<double>& terms) const override {
    Derived::contribute(p, x, terms);
  }
  void apply(std::span<const Dual> p, const EmaOperatingPoint<Dual>& x,
             EmaTerms<Dual>& terms) const override {
    Derived::contribute(p, x, terms);
  }
  void apply(std::span<const Dual8> p, const EmaOperatingPoint<Dual8>& x,
             EmaTerms<Dual8>& terms) const override {
    Derived::contribute(p, x, terms);
  }
  void apply(std::span<const Dual16> p, const EmaOperatingPoint<Dual16>& x,
             EmaTerms<Dual16>& terms) const override {
    Derived::contribute(p, x, terms);
  }
};

/// An effect's domain: thermal when every parameter it declares is (it acts on the temperatures'
/// rows alone), else mechanical.
inline ParameterDomain domain_of(const Effect& e) {
  for (const ParameterSpec& s : e.parameters())
    if (!s.is_thermal()) return ParameterDomain::mechanical;
  return ParameterDomain::thermal;
}

/// The effect's first parameter with `role`, or nullptr.
inline const ParameterSpec* parameter_with_role(const Effect& e, ParameterRole role) {
  for (const ParameterSpec& s : e.parameters())
    if (s.role == role) return &s;
  return nullptr;
}

/// Friction sign functions are smoothed as tanh(omega / kFrictionSmoothingSpeed) so the dynamics
/// stay differentiable through a speed reversal [rad/s].
inline constexpr double kFrictionSmoothingSpeed = 0.5;

/// The smoothed sign of a speed, tanh(omega / kFrictionSmoothingSpeed), that every friction uses.
template <class T>
T smooth_sign(const T& omega) {
  using std::tanh;
  return tanh(omega / kFrictionSmoothingSpeed);
}

/// Defines `const Effect& NAME_effect()`, the one instance of effect class CLASS, by which the
/// catalog's list (lib/model/effects_catalog.cpp) finds it. One per file of lib/model/effects/.
#define EMADIAG_DEFINE_EFFECT(NAME, CLASS)   \
  const ::emadiag::Effect& NAME##_effect() { \
    static const CLASS effect;               \
    return effect;                           \
  }

}  // namespace emadiag
