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

void check_output_file(const std::string& label, const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(fmt::format("{} {}: that is a directory, not a file", label, path));
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    throw InputError(
        fmt::format("{} {}: its directory {} does not exist", label, path, parent.string()));
}

}  // namespace emadiag
