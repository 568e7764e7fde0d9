#include "lib/io/atomic_file.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "lib/error.h"
#include "lib/io/part_files.h"

namespace emadiag {

void write_file_atomically(const std::string& path, const std::string& contents) {
  const std::string temp = path + ".part";
  const PartFileRegistration removed_on_a_signal(temp);
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) throw InputError(fmt::format("{}: cannot open for writing", temp));
  const bool written = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size();
  const bool closed = std::fclose(f) == 0;
  std::error_code ec;
  if (!written || !closed) {
    std::filesystem::remove(temp, ec);
    throw InputError(fmt::format("{}: write failed (disk full?)", path));
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) throw InputError(fmt::format("{}: cannot rename into place: {}", path, ec.message()));
}

}  // namespace emadiag
