#include "lib/io/atomic_file.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "lib/error.h"
#include "lib/io/part_files.h"

namespace emadiag {

void write_file_atomically(const std::string& path, const std::string& contents) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(fmt::format("{}: that is a directory, not a file", path));
  const std::string temp = path + ".part";
  const PartFileRegistration removed_on_a_signal(temp);
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f)
    throw InputError(fmt::format("{}: cannot open for writing: {}", temp, std::strerror(errno)));
  const bool written = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size();
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  const int close_errno = errno;
  if (!written || !closed) {
    std::filesystem::remove(temp, ec);
    throw InputError(fmt::format("{}: write failed: {}", path,
                                 std::strerror(written ? close_errno : write_errno)));
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);  // nothing half-written left beside it
    throw InputError(fmt::format("{}: cannot rename into place: {}", path, ec.message()));
  }
}

}  // namespace emadiag
