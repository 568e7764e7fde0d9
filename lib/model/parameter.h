#pragma once
// Named physical parameters with SI units (the unit is the name's suffix: `inertia_kg_m2`), bounds
// and a default. A ParameterSet is the ordered list a model carries; identification moves values
// inside the bounds, the TOML file stores them.
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace emadiag {

/// What a parameter is to the effect (or base model) that declares it; identification and the
/// workbench act on the role, never on the parameter's name.
enum class ParameterRole : unsigned char {
  /// A size fitted with the rest (a friction torque, an inertia, a thermal resistance); for an
  /// effect's parameter, the effect vanishes at its absent value.
  amplitude,
  /// Where or how the effect acts (a Stribeck speed, periods per revolution, a switch's width):
  /// the one-step fit holds it (unless the spec says the fit estimates it), explain tries it on
  /// the spec's refit grid and never takes it into a score test.
  shape,
  /// The play between the motor's angle and the rod's position: the one-step rows take the rod
  /// from its sensor at each step and cannot see it, so identification estimates it after the fit
  /// on the kinematic parity (estimation/kinematic_parity.h), and explain screens it there.
  kinematic_play,
  /// Which flank model the play follows (estimation/kinematic_parity.h's PlayFlank: 0 the motion
  /// chooses the flank, 1 the load's force): a choice, not a quantity, decided with the play on the
  /// kinematic parity; the one-step rows never read it.
  kinematic_flank,
};

/// Which rows of identification read a parameter: the mechanics (the speed's one-step rows and
/// the kinematics), or only the temperatures' (a heat capacity, the winding resistance that only
/// the i^2 R heat reads, since the current is measured).
enum class ParameterDomain : unsigned char { mechanical, thermal };

/// A parameter's static description: the catalog's and base model's tables are lists of these.
/// The fluent setters below give the role, domain and grid where they are not the defaults
/// (an amplitude of the mechanics), e.g. `ParameterSpec{...}.as_shape(kSpeeds)`.
struct ParameterSpec {
  std::string_view name;
  std::string_view unit;
  double default_value;
  double min;
  double max;
  std::string_view description;
  /// The value at which the parameter's effect vanishes (a friction of 0, a jam factor of 1), or
  /// NaN for a shape parameter (a Stribeck speed) that has none. Faults switch on from it; the
  /// workbench tests candidate effects at it.
  double absent_value = std::numeric_limits<double>::quiet_NaN();
  ParameterRole role = ParameterRole::amplitude;
  ParameterDomain domain = ParameterDomain::mechanical;
  /// Where the effect vanishes at another parameter's value, not at a constant (a back-driven
  /// efficiency equal to the driving one): that parameter's name (absent_value is then NaN).
  std::string_view absent_at = {};
  /// A shape: the values explain's screen tries (empty: the default value alone).
  std::span<const double> refit_grid = {};
  /// A shape that the one-step fit estimates where the recordings determine it (the power
  /// flow's switch width), rather than holds.
  bool fitted_by_identification = false;
  /// A base parameter that explain frees together with a candidate effect of its domain in the
  /// refits with and without it (the parameters a missing effect trades off with: K_t, J, the
  /// efficiency and viscous friction; the winding and thermal resistances).
  bool refitted_with_effects = false;

  /// The parameter is a shape tried on `grid` (empty: its default alone) and held in the fit.
  constexpr ParameterSpec as_shape(std::span<const double> grid = {}) const {
    ParameterSpec s = *this;
    s.role = ParameterRole::shape;
    s.refit_grid = grid;
    return s;
  }
  /// A shape that identification estimates (not held): a smooth one the gradient can follow.
  constexpr ParameterSpec estimated_by_the_fit() const {
    ParameterSpec s = *this;
    s.fitted_by_identification = true;
    return s;
  }
  constexpr ParameterSpec as_kinematic_play() const {
    ParameterSpec s = *this;
    s.role = ParameterRole::kinematic_play;
    return s;
  }
  constexpr ParameterSpec as_kinematic_flank() const {
    ParameterSpec s = *this;
    s.role = ParameterRole::kinematic_flank;
    return s;
  }
  constexpr ParameterSpec as_thermal() const {
    ParameterSpec s = *this;
    s.domain = ParameterDomain::thermal;
    return s;
  }
  /// The effect vanishes where this parameter equals the base parameter `base`.
  constexpr ParameterSpec absent_at_value_of(std::string_view base) const {
    ParameterSpec s = *this;
    s.absent_at = base;
    return s;
  }
  constexpr ParameterSpec refitted_with_candidates() const {
    ParameterSpec s = *this;
    s.refitted_with_effects = true;
    return s;
  }
  bool is_shape() const { return role == ParameterRole::shape; }
  bool is_thermal() const { return domain == ParameterDomain::thermal; }
};

/// Where a parameter's bounds may lie at all, whatever a model file asks: no negative inertia, no
/// efficiency of 0 or above 1. It follows from the spec's default bounds: a default lower bound
/// above 0 makes the parameter positive (a lead, an inertia, a heat capacity), one at 0 makes it
/// non-negative (a friction, a play), one below 0 leaves it free; a dimensionless parameter ("-")
/// whose default upper bound is at most 1 is also at most 1 (an efficiency, a factor).
//
// Within it, a value or bound must also be finite and plausible: at most kPlausibleDecades
// decades beyond the spec's default bounds (a positive parameter's below its default lower bound
// divided by 10^6, any parameter's magnitude above 10^6 times its default bounds' largest). An
// inertia of 1e-300 kg m^2 or a lead of 5 km/rev is a unit slip, and the solver's errors on it
// later blame the recording, not the file.
struct PhysicalRange {
  static constexpr double kPlausibleDecades = 6;
  double lower = -std::numeric_limits<double>::infinity();
  bool lower_open = false;  ///< the lower end itself excluded (x > lower)
  double upper = std::numeric_limits<double>::infinity();
  double plausible_lower = -std::numeric_limits<double>::max();
  double plausible_upper = std::numeric_limits<double>::max();

  static PhysicalRange of(const ParameterSpec& spec);
  bool contains(double x) const { return (lower_open ? x > lower : x >= lower) && x <= upper; }
  /// Finite and within [plausible_lower, plausible_upper].
  bool is_plausible(double x) const {
    return x >= plausible_lower && x <= plausible_upper;  // false for NaN and +-inf
  }
  std::string text() const;  ///< "(0, 1]", "[0, inf)"
};

struct Parameter {
  std::string name;
  std::string unit;
  double value;
  double min;
  double max;
  std::string description;
  PhysicalRange physical;
  /// The catalog's default value: a typical magnitude, whatever value a model file sets (the
  /// identification judges what a recording determines against it when the start is 0).
  double typical = 0.0;
  /// The static description it was made from (role, domain, grid; its strings are the catalog's).
  ParameterSpec spec;
  bool is_shape() const { return spec.is_shape(); }
  bool is_thermal() const { return spec.is_thermal(); }
};

class ParameterSet {
 public:
  /// Appends a parameter at its spec's default.
  void add(const ParameterSpec& spec);
  std::size_t size() const { return parameters_.size(); }
  bool has(std::string_view name) const { return find(name) != nullptr; }
  /// Index of `name`; InputError listing the known names when absent.
  std::size_t index(std::string_view name) const;
  double value(std::string_view name) const { return parameters_[index(name)].value; }
  /// Sets a value; InputError naming the parameter and its bounds when outside them.
  void set_value(std::string_view name, double value);
  /// Sets bounds and value together (TOML); InputError when min > max, value outside them, or a
  /// value or bound outside the parameter's physical range, not finite, or not plausible.
  void set(std::string_view name, double value, double min, double max);
  const Parameter* find(std::string_view name) const;
  const std::vector<Parameter>& all() const { return parameters_; }
  std::vector<double> values() const;
  /// Comma-separated names, for error messages.
  std::string names() const;

 private:
  std::vector<Parameter> parameters_;
};

}  // namespace emadiag
