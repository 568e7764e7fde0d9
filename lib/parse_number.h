#pragma once
// A number written out whole: the text is one decimal floating-point number and nothing else
// (std::from_chars: locale-free, no leading blanks or '+'). Shared by the boundary's parsers, the
// CSV cells and the option values, so that they all accept the same spellings.
#include <charconv>
#include <optional>
#include <string_view>
#include <system_error>

namespace emadiag {

inline std::optional<double> parse_whole_number(std::string_view text) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

}  // namespace emadiag
