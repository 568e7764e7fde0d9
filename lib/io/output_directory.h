#pragma once
// The directory a command writes its outputs into, made before any work so that a path that
// cannot be one (an existing file, no permission) is an error naming it, not a crash at the end.
#include <string>

namespace emadiag {

/// Creates `path` and its parents if they do not exist. InputError "LABEL PATH: cannot create the
/// directory: REASON" otherwise (label: the option that named it, e.g. "--out").
void create_output_directory(const std::string& label, const std::string& path);

}  // namespace emadiag
