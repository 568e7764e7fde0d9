#pragma once
// Reading a TOML file a user names (a model, a study configuration, a column mapping): the checks
// that come before the parser, then toml++.
//
// The path must be a regular file (a directory or a device is refused, not read as an empty
// document or without end) of at most kMaxTomlFileBytes, its bytes valid UTF-8 (RFC 3629), and
// any character beyond ASCII inside a string or a comment, where TOML 1.0 allows them: toml++ 3.3
// (Debian 12's package, kept) has undefined behaviour on some non-ASCII input outside strings
// (U+032A in a bare key; fixed upstream after 3.3), and this pre-check keeps such bytes from it.
// Each refusal is an InputError naming the file and, for the bytes, the line and column.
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
