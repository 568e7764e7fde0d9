#include "apps/cli_support.h"

#include "lib/io/atomic_file.h"

namespace emadiag::cli {

void write_json(const std::string& path, const nlohmann::json& value) {
  write_file_atomically(path, value.dump(2) + "\n");
}

}  // namespace emadiag::cli
