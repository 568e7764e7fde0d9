#pragma once
// The checks on a file a user names for reading (a recording, a model, a configuration), before
// any byte is read: it exists and is a regular file. A directory read as a stream is empty (a
// model file then read as the base model), and a device such as /dev/zero never ends.
#include <string>
#include <string_view>

namespace emadiag {

/// InputError "PATH: cannot open the WHAT" when `path` does not exist or cannot be examined, and
/// "PATH: the WHAT is not a regular file (a directory or a device)" when it is not one.
void check_input_file(const std::string& path, std::string_view what);

}  // namespace emadiag
