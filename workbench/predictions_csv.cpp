#include "workbench/predictions_csv.h"

#include <fmt/format.h>

#include <iterator>
#include <map>
#include <optional>

#include "lib/channels.h"
#include "lib/error.h"
#include "lib/units.h"

namespace emadiag {

std::string predictions_csv(const ModelFit& fit) {
  std::string out = "recording,channel,time_s,unit,measured,predicted\n";
  std::map<std::string, std::size_t> next;  // per channel: its next measured/modelled value
  for (const ResidualRow& row : fit.rows) {
    const auto& [measured, modelled] = fit.channels.at(row.channel);
    std::size_t& k = next[row.channel];
    EMADIAG_CHECK(k < measured.size() && measured.size() == modelled.size(),
                  "one measured and one modelled value per row of the channel");
    const std::optional<ChannelSpec> spec = find_canonical_channel(row.channel);
    EMADIAG_CHECK(spec.has_value(), "a fit's channels are canonical channels");
    const std::string_view unit = si_unit(spec->dimension).suffix;
    fmt::format_to(std::back_inserter(out), "{},{},{},{},{},{}\n", row.recording + 1, row.channel,
                   row.time_s, unit, measured[k], modelled[k]);
    ++k;
  }
  return out;
}

}  // namespace emadiag
