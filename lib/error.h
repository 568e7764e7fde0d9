#pragma once
// Errors raised at the boundary: what the user gave (a file, a model, an option) is wrong.
//
// An InputError always says where (file, row, column or field) and what was expected, so that the
// command-line tool can print it as it is and exit with status 1. Preconditions inside the library
// are checked with EMADIAG_CHECK, which throws std::logic_error: those are programming errors.
#include <stdexcept>
#include <string>

namespace emadiag {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// A command-line option's value is wrong (an unknown scenario, a rate the stand cannot run, a
/// parameter --fix does not know): the tool exits with status 2, as for a malformed command line.
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

/// "file:row: column 'c': what" — row is 1-based as a text editor shows it; 0 omits it.
std::string located(const std::string& file, long row, const std::string& column,
                    const std::string& what);

[[noreturn]] void throw_logic_error(const char* condition, const char* file, int line,
                                    const std::string& message);

}  // namespace emadiag

#define EMADIAG_CHECK(condition, message)                                                      \
  do {                                                                                         \
    if (!(condition)) ::emadiag::throw_logic_error(#condition, __FILE__, __LINE__, (message)); \
  } while (false)
