#include "lib/channels.h"

#include <array>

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

std::span<const ChannelSpec> canonical_channels() {
  return kChannels;
}

std::optional<ChannelSpec> find_canonical_channel(std::string_view name) {
  for (const ChannelSpec& c : kChannels)
    if (c.name == name) return c;
  return std::nullopt;
}

}  // namespace emadiag
