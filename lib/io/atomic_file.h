#pragma once
// Whole-file writes that never leave a half file: write to PATH.part, then rename over PATH.
#include <string>

namespace emadiag {

void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace emadiag
