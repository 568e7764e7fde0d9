#include "lib/io/csv_fields.h"

#include <fmt/format.h>

#include <charconv>

#include "lib/error.h"

namespace emadiag {

std::string_view trim_csv_blank(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::pair<std::string, std::string> metadata_entry(std::string_view after_hash) {
  const std::string_view body = trim_csv_blank(after_hash);
  const std::size_t colon = body.find(':');
  if (colon == std::string_view::npos) return {std::string(body), ""};
  return {std::string(trim_csv_blank(body.substr(0, colon))),
          std::string(trim_csv_blank(body.substr(colon + 1)))};
}

char detect_csv_separator(std::string_view header_line) {
  if (header_line.find(',') != std::string_view::npos) return ',';
  if (header_line.find(';') != std::string_view::npos) return ';';
  if (header_line.find('\t') != std::string_view::npos) return '\t';
  return ',';
}

std::string_view without_byte_order_mark(std::string_view line) {
  constexpr std::string_view kBom = "\xEF\xBB\xBF";
  if (line.substr(0, kBom.size()) == kBom) line.remove_prefix(kBom.size());
  return line;
}

bool split_csv_fields(std::string_view line, char separator,
                      std::vector<std::string_view>& fields) {
  fields.clear();
  // A tab separator must not be trimmed away as a blank.
  auto trim_field = [separator](std::string_view s) {
    if (separator != '\t') return trim_csv_blank(s);
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.remove_suffix(1);
    return s;
  };
  std::size_t start = 0;
  for (;;) {
    std::size_t at = line.find(separator, start);
    std::string_view field = trim_field(
        line.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start));
    if (!field.empty() && field.front() == '"') {
      // The field runs to the quote that is not doubled, wherever the separators are.
      const std::size_t open = static_cast<std::size_t>(field.data() - line.data());
      std::size_t close = open + 1;
      for (;;) {
        close = line.find('"', close);
        if (close == std::string_view::npos) return false;
        if (close + 1 < line.size() && line[close + 1] == '"') {
          close += 2;
          continue;
        }
        break;
      }
      field = line.substr(open + 1, close - open - 1);
      at = line.find(separator, close + 1);
    }
    fields.push_back(field);
    if (at == std::string_view::npos) return true;
    start = at + 1;
  }
}

void check_csv_line_length(const std::string& path, long line, std::size_t bytes) {
  if (bytes > kMaxCsvLineBytes)
    throw InputError(located(path, line, "",
                             fmt::format("the line is {} bytes long, more than the {} MB a "
                                         "recording's line may hold",
                                         bytes, kMaxCsvLineBytes >> 20)));
}

std::string cell_excerpt(std::string_view cell) {
  constexpr std::size_t kShown = 40;
  std::string out = "'";
  for (char c : cell.substr(0, kShown)) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f)
      out += fmt::format("\\x{:02x}", u);
    else
      out += c;
  }
  out += cell.size() > kShown ? fmt::format("...' ({} bytes)", cell.size()) : "'";
  return out;
}

std::string why_not_a_number(std::string_view cell) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (ec == std::errc::result_out_of_range && end == cell.data() + cell.size()) {
    // from_chars leaves v unchanged on a range error: tell the two apart by the exponent's sign
    const std::size_t e = cell.find_first_of("eE");
    const bool small = e != std::string_view::npos && e + 1 < cell.size() && cell[e + 1] == '-';
    return small ? fmt::format("{} is smaller than a double holds (about 1e-308): write 0",
                               cell_excerpt(cell))
                 : fmt::format("{} is larger than a double holds (about 1.8e308)",
                               cell_excerpt(cell));
  }
  return fmt::format("{} is not a number", cell_excerpt(cell));
}

}  // namespace emadiag
