#include "lib/io/input_file.h"

#include <fmt/format.h>

#include <filesystem>
#include <system_error>

#include "lib/error.h"

namespace emadiag {

void check_input_file(const std::string& path, std::string_view what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw InputError(fmt::format("{}: cannot open the {}", path, what));
  if (!std::filesystem::is_regular_file(status))
    throw InputError(
        fmt::format("{}: the {} is not a regular file (a directory or a device)", path, what));
}

}  // namespace emadiag
