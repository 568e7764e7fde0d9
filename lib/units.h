#pragma once
// Units at the boundary. Inside emadiag every value is SI; a unit suffix on a CSV column (or a
// degF/lbf figure from the papers) is converted here and nowhere else.
//
// A unit is an affine map to SI: si = scale * value + offset (offset only for temperatures).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace emadiag {

enum class Dimension {
  kLength,
  kForce,
  kTemperature,
  kAngularSpeed,
  kCurrent,
  kAcceleration,
  kVoltage
};

struct Unit {
  std::string_view suffix;  ///< as written in a column name, e.g. "lbf", "rad_s"
  Dimension dimension;
  double scale;   ///< SI per unit
  double offset;  ///< SI at value 0 (temperatures only)
};

/// The unit with this suffix, if emadiag knows it.
std::optional<Unit> find_unit(std::string_view suffix);
/// The SI unit of a dimension (m, N, K, rad_s, A, m_s2, V).
const Unit& si_unit(Dimension dimension);
/// Every suffix of one dimension, comma-separated, for error messages.
std::string allowed_suffixes(Dimension dimension);
std::string_view dimension_name(Dimension dimension);

double to_si(const Unit& unit, double value);
double from_si(const Unit& unit, double value_si);

/// Papers' units, at the boundary.
double fahrenheit_to_kelvin(double degF);
double kelvin_to_fahrenheit(double kelvin);
/// A temperature *difference* or rate (degF -> K).
constexpr double kKelvinPerFahrenheitDegree = 5.0 / 9.0;
constexpr double kNewtonPerPoundForce = 4.4482216152605;
constexpr double kStandardGravity = 9.80665;

/// A CSV column "<quantity>_<unit>" split into its parts; the longest unit suffix wins
/// ("velocity_rad_s" is velocity in rad_s). Nothing when no known unit ends the name.
struct ColumnName {
  std::string quantity;
  Unit unit;
};
std::optional<ColumnName> parse_column_name(std::string_view column);

}  // namespace emadiag
