#pragma once
// Text split on one separator character into views of it: "a:b:" gives "a", "b", "". Shared by
// the CSV reader (commas) and the sensor-fault option (colons), which had each spelled the loop.
#include <string_view>
#include <vector>

namespace emadiag {

/// Clears `parts` and fills it with the pieces of `text` between `separator`s (no quoting, no
/// trimming); the views point into `text`.
inline void split_text(std::string_view text, char separator,
                       std::vector<std::string_view>& parts) {
  parts.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = text.find(separator, start);
    parts.push_back(text.substr(start, at == std::string_view::npos ? at : at - start));
    if (at == std::string_view::npos) return;
    start = at + 1;
  }
}

}  // namespace emadiag
