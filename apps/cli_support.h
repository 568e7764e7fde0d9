#pragma once
// Shared pieces of the emadiag subcommands: JSON output written whole or not at all, and the
// mapping of errors to exit status (1: the data or model is wrong; 2: usage).
#include <nlohmann/json.hpp>
#include <string>

namespace emadiag::cli {

/// Writes JSON to path atomically (pretty, 2-space indent).
void write_json(const std::string& path, const nlohmann::json& value);

}  // namespace emadiag::cli
