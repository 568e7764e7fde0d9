#pragma once
// What one named column of a canonical recording is (doc/formats.md): a CSV header field or a
// .mat variable, both named `<quantity>_<unit>` (`position_m`, `temp_nut_F`) beside `time_s`.
//
// A canonical quantity with a known unit of its dimension is a channel; a canonical quantity with
// an unknown unit, or a unit of the wrong dimension, is invalid (the message lists the units it
// takes); anything else is ignored, with the reason. Duplicates are the caller's to find.
#include <string>

#include "lib/units.h"

namespace emadiag {

struct RecordingColumn {
  enum class Kind { kTime, kChannel, kIgnored, kInvalid };
  Kind kind = Kind::kIgnored;
  std::string quantity;  ///< kChannel: the canonical name, e.g. "temp_nut"
  Unit unit{};           ///< kChannel: the unit the values are written in
  std::string message;   ///< kIgnored: why; kInvalid: what is wrong and what was expected
};

RecordingColumn classify_recording_column(const std::string& name);

}  // namespace emadiag
