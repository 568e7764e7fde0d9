#pragma once
// Reading a TOML file a user names (a model, a study configuration, a column mapping): the checks
// that come before the parser, then toml++.
//
// The path must be a regular file (a directory or a device is refused, not read as an empty
// document or without end) of at most kMaxTomlFileBytes, and its bytes valid UTF-8 (RFC 3629),
// so that malformed sequences never reach toml++ (3.3 in Debian 12 mishandles some non-ASCII
// input; valid non-ASCII text still goes to it). Each refusal is an InputError naming the file
// and, for the bytes, the line and column.
#include <cstddef>
#include <string>
#include <string_view>

#include <toml++/toml.h>

namespace emadiag {

inline constexpr std::size_t kMaxTomlFileBytes = 16u << 20;

/// The file at `path` parsed; `what` names it in errors ("model file", "study configuration").
toml::table read_toml_file(const std::string& path, std::string_view what);

/// Parses TOML text read from `source` after the UTF-8 check above (InputError when it fails).
toml::table parse_toml_text(std::string_view text, const std::string& source);

}  // namespace emadiag
