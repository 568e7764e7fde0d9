#include "lib/io/recording_column.h"

#include <fmt/format.h>

#include "lib/channels.h"

namespace emadiag {

RecordingColumn classify_recording_column(const std::string& name) {
  using Kind = RecordingColumn::Kind;
  if (name == "time_s") return {Kind::kTime, {}, {}, {}};
  const auto parsed = parse_column_name(name);
  const auto spec = find_canonical_channel(parsed ? parsed->quantity : name);
  if (!parsed) {
    // A canonical name with an unknown unit is an error; anything else is ignored.
    const std::size_t split = name.rfind('_');
    const auto base =
        find_canonical_channel(split == std::string::npos ? name : name.substr(0, split));
    if (base || spec)
      return {Kind::kInvalid,
              {},
              {},
              fmt::format("unknown unit suffix; {} takes one of: {}", (base ? base : spec)->name,
                          allowed_suffixes((base ? base : spec)->dimension))};
    return {Kind::kIgnored, {}, {}, "no known unit suffix (<quantity>_<unit>); column ignored"};
  }
  if (!spec)
    return {Kind::kIgnored,
            {},
            {},
            "not a channel emadiag knows (doc/your-data.md lists them); column ignored"};
  if (spec->dimension != parsed->unit.dimension)
    return {Kind::kInvalid,
            {},
            {},
            fmt::format("'{}' is a {} unit but {} is a {}; allowed: {}", parsed->unit.suffix,
                        dimension_name(parsed->unit.dimension), spec->name,
                        dimension_name(spec->dimension), allowed_suffixes(spec->dimension))};
  return {Kind::kChannel, parsed->quantity, parsed->unit, {}};
}

}  // namespace emadiag
