#include "lib/error.h"

#include <fmt/format.h>

namespace emadiag {

std::string located(const std::string& file, long row, const std::string& column,
                    const std::string& what) {
  std::string where = file;
  if (row > 0) where += fmt::format(":{}", row);
  if (!column.empty()) where += fmt::format(": column '{}'", column);
  return fmt::format("{}: {}", where, what);
}

void throw_logic_error(const char* condition, const char* file, int line,
                       const std::string& message) {
  throw std::logic_error(
      fmt::format("{}:{}: precondition '{}' failed: {}", file, line, condition, message));
}

}  // namespace emadiag
