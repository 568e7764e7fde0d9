#pragma once
// The canonical channels of an EMA recording (doc/datasets.md, doc/your-data.md): name, physical
// dimension and the rate group it belongs to. A recording may hold other columns; these are the
// ones emadiag knows.
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "lib/units.h"

namespace emadiag {

enum class RateGroupKind { kSlow3k, kFast24k };

struct ChannelSpec {
  std::string_view name;
  Dimension dimension;
  RateGroupKind group;
  std::string_view description;
};

/// Why an SI reading of this dimension cannot be a measurement, or nothing when it can: a
/// temperature below absolute zero (by more than 0.01 K, a degF zero's written rounding; 0 K itself
/// is a dead sensor's zero output, a fault to diagnose), or a magnitude beyond what any actuator
/// emadiag models reads (100 m, 1e9 N, 1e4 K, 1e6 rad/s, 1e6 A, 1e8 m/s^2, 1e7 V). Such a cell is
/// a unit or file mistake: a load of 1e308 N in one row once became a diagnosis of the nut
/// thermocouple, and a degC temperature under _K drives the thermal fit anywhere.
std::optional<std::string> implausible_reading(Dimension dimension, double si);

/// The canonical channel list, in the order files are written.
std::span<const ChannelSpec> canonical_channels();
std::optional<ChannelSpec> find_canonical_channel(std::string_view name);

}  // namespace emadiag
