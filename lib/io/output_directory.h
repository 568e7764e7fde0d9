#pragma once
// The directory a command writes its outputs into, made before any work so that a path that
// cannot be one (an existing file, no permission) is an error naming it, not a crash at the end;
// and the same check for an output file.
#include <string>

namespace emadiag {

/// Creates `path` and its parents if they do not exist. InputError "LABEL PATH: cannot create the
/// directory: REASON" otherwise (label: the option that named it, e.g. "--out").
void create_output_directory(const std::string& label, const std::string& path);

/// Checks, before any work, that a file can be written at `path`: InputError "LABEL PATH: ..."
/// when it is an existing directory, or its parent directory does not exist. (Permissions and
/// space are known only when writing: write_file_atomically reports them.)
void check_output_file(const std::string& label, const std::string& path);

}  // namespace emadiag
