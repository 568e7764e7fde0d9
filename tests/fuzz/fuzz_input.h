#pragma once
// What the fuzz harnesses share: the input bytes as a file (the readers take paths), and the rule
// that a reader may refuse its input only with an InputError. Any other exception (an
// EMADIAG_CHECK's logic_error, std::bad_alloc, an out_of_range) escapes the harness and libFuzzer
// reports it as a crash, with the input that caused it.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "lib/error.h"

namespace emadiag::fuzz {

/// `data` written to a file of this process's own (in TMPDIR or /tmp), its path.
inline std::string as_file(const std::uint8_t* data, std::size_t size, const char* suffix) {
  const char* dir = std::getenv("TMPDIR");
  const std::string path = std::string(dir ? dir : "/tmp") + "/emadiag-fuzz-" +
                           std::to_string(::getpid()) + suffix;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs `read`; an InputError is a refusal (fine), anything else escapes.
template <class F>
bool refused(F&& read) {
  try {
    read();
    return false;
  } catch (const InputError&) {
    return true;
  }
}

}  // namespace emadiag::fuzz
