#include "lib/io/toml_file.h"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "lib/error.h"
#include "lib/io/input_file.h"

namespace emadiag {
namespace {

// The length of the UTF-8 sequence starting at text[k] (RFC 3629: no overlong forms, no
// surrogates, nothing above U+10FFFF), or 0 when it is malformed.
std::size_t utf8_sequence_length(std::string_view text, std::size_t k) {
  const auto byte = [&](std::size_t j) { return static_cast<unsigned char>(text[j]); };
  const unsigned char b0 = byte(k);
  if (b0 < 0x80) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the second byte's range
  if (b0 >= 0xC2 && b0 <= 0xDF)
    n = 2;
  else if (b0 == 0xE0)
    n = 3, lo = 0xA0;
  else if (b0 >= 0xE1 && b0 <= 0xEC)
    n = 3;
  else if (b0 == 0xED)
    n = 3, hi = 0x9F;
  else if (b0 >= 0xEE && b0 <= 0xEF)
    n = 3;
  else if (b0 == 0xF0)
    n = 4, lo = 0x90;
  else if (b0 >= 0xF1 && b0 <= 0xF3)
    n = 4;
  else if (b0 == 0xF4)
    n = 4, hi = 0x8F;
  else
    return 0;
  if (k + n > text.size()) return 0;
  if (byte(k + 1) < lo || byte(k + 1) > hi) return 0;
  for (std::size_t j = 2; j < n; ++j)
    if (byte(k + j) < 0x80 || byte(k + j) > 0xBF) return 0;
  return n;
}

void require_utf8(std::string_view text, const std::string& source) {
  std::size_t line = 1, column = 1;
  for (std::size_t k = 0; k < text.size();) {
    const std::size_t n = utf8_sequence_length(text, k);
    if (n == 0)
      throw InputError(
          fmt::format("{}:{}:{}: byte 0x{:02X} is not valid UTF-8 (a TOML file must be UTF-8 text)",
                      source, line, column, static_cast<unsigned char>(text[k])));
    if (text[k] == '\n') ++line, column = 0;
    k += n, ++column;
  }
}

}  // namespace

toml::table parse_toml_text(std::string_view text, const std::string& source) {
  require_utf8(text, source);
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
}

toml::table read_toml_file(const std::string& path, std::string_view what) {
  check_input_file(path, what);
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec || bytes > kMaxTomlFileBytes)
    throw InputError(
        fmt::format("{}: the {} is larger than {} MB, more than a TOML file of "
                    "emadiag's holds",
                    path, what, kMaxTomlFileBytes >> 20));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the {}", path, what));
  std::stringstream text;
  text << in.rdbuf();
  return parse_toml_text(text.str(), path);
}

}  // namespace emadiag
