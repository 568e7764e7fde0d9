#pragma once
// Small helpers shared by the tests: temporary directories and file contents.
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>
#include "lib/error.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace emadiag::testing {

/// A fresh directory under the system temp dir, removed when the object goes.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    path_ = std::filesystem::temp_directory_path() /
            ("emadiag-test-" + tag + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs f, expects an InputError (lib/error.h), and returns its message.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

/// One bad-input case of a table-driven test: a name, the input text, and words the error message
/// must contain (file, row, field, what is allowed).
struct BadInputCase {
  const char* name;
  const char* text;
  std::vector<const char*> must_mention;
  friend void PrintTo(const BadInputCase& c, std::ostream* os) { *os << c.name; }
};

/// Expects every word of the case in the message.
inline void expect_mentions(const std::string& message, const BadInputCase& c) {
  for (const char* word : c.must_mention)
    EXPECT_NE(message.find(word), std::string::npos) << "'" << word << "' not in: " << message;
}

}  // namespace emadiag::testing
