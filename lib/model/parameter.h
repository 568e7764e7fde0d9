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

struct Parameter {
  std::string name;
  std::string unit;
  double value;
  double min;
  double max;
  std::string description;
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
  /// Sets bounds and value together (TOML); InputError when min > max or value outside.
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
