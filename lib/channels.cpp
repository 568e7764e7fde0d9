#include "lib/channels.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <utility>

namespace emadiag {
namespace {

using D = Dimension;
using G = RateGroupKind;
constexpr std::array kChannels{
    ChannelSpec{"position_cmd", D::kLength, G::kSlow3k, "commanded rod position"},
    ChannelSpec{"position", D::kLength, G::kSlow3k, "rod position (LVDT)"},
    ChannelSpec{"velocity", D::kAngularSpeed, G::kSlow3k, "motor shaft speed (resolver)"},
    ChannelSpec{"current", D::kCurrent, G::kSlow3k, "torque-producing current (drive output)"},
    ChannelSpec{"load", D::kForce, G::kSlow3k,
                "load cell, positive = force on the rod toward retraction"},
    ChannelSpec{"temp_motor", D::kTemperature, G::kSlow3k, "stator RTD"},
    ChannelSpec{"temp_nut", D::kTemperature, G::kSlow3k, "nut thermocouple (T-type)"},
    ChannelSpec{"accel_x", D::kAcceleration, G::kFast24k, "motor housing accelerometer, X"},
    ChannelSpec{"accel_y", D::kAcceleration, G::kFast24k, "motor housing accelerometer, Y"},
    ChannelSpec{"accel_z", D::kAcceleration, G::kFast24k, "motor housing accelerometer, Z"},
    ChannelSpec{"accel_nut", D::kAcceleration, G::kFast24k, "nut accelerometer, Z direction"},
    ChannelSpec{"phase_a", D::kCurrent, G::kFast24k, "phase A current (LEM LA 25-P)"},
    ChannelSpec{"phase_b", D::kCurrent, G::kFast24k, "phase B current (LEM LA 25-P)"},
    ChannelSpec{"phase_c", D::kCurrent, G::kFast24k, "phase C current (LEM LA 25-P)"},
};

}  // namespace

std::optional<std::string> implausible_reading(Dimension dimension, double si) {
  if (dimension == Dimension::kTemperature && si < -0.01)
    return fmt::format("{:.2f} K is below absolute zero; is the unit right?", si);
  constexpr std::pair<Dimension, double> kLargest[] = {
      {Dimension::kLength, 100.0},     {Dimension::kForce, 1e9},   {Dimension::kTemperature, 1e4},
      {Dimension::kAngularSpeed, 1e6}, {Dimension::kCurrent, 1e6}, {Dimension::kAcceleration, 1e8},
      {Dimension::kVoltage, 1e7}};
  double limit = 0;
  for (const auto& [d, largest] : kLargest)
    if (d == dimension) limit = largest;
  if (std::abs(si) > limit)
    return fmt::format(
        "{:g} {} is beyond what any actuator's {} reads (up to {:g}): a corrupt "
        "cell or a wrong unit?",
        si, si_unit(dimension).suffix, dimension_name(dimension), limit);
  return std::nullopt;
}

std::span<const ChannelSpec> canonical_channels() {
  return kChannels;
}

std::optional<ChannelSpec> find_canonical_channel(std::string_view name) {
  for (const ChannelSpec& c : kChannels)
    if (c.name == name) return c;
  return std::nullopt;
}

}  // namespace emadiag
