#include "lib/io/output_directory.h"

#include <fmt/format.h>

#include <filesystem>

#include "lib/error.h"

namespace emadiag {

void create_output_directory(const std::string& label, const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_directory(path, ec))
    throw InputError(fmt::format("{} {}: that is a file, not a directory", label, path));
  std::filesystem::create_directories(path, ec);
  if (ec)
    throw InputError(
        fmt::format("{} {}: cannot create the directory: {}", label, path, ec.message()));
}

}  // namespace emadiag
