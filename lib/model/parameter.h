#pragma once
// Named physical parameters with SI units (the unit is the name's suffix: `inertia_kg_m2`), bounds
// and a default. A ParameterSet is the ordered list a model carries; identification moves values
// inside the bounds, the TOML file stores them.
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace emadiag {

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
