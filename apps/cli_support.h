#pragma once
// Shared pieces of the emadiag subcommands: JSON output written whole or not at all, and the
// mapping of errors to exit status (1: the data or model is wrong; 2: usage).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "lib/recording.h"

namespace emadiag::cli {

/// This build's version ("0.1.0", the CMake project's).
std::string_view version();
/// The command line as given (main sets it), for the provenance of what the commands write.
void set_command_line(int argc, const char* const* argv);

/// What wrote an output: {"version", "format" (of the JSON outputs, doc/formats.md), "command"}.
nlohmann::json provenance();
/// Writes JSON to path atomically (pretty, 2-space indent). An object gets the key "emadiag":
/// its provenance().
void write_json(const std::string& path, const nlohmann::json& value);

/// A switch that is on or off by default: `on_name` sets `value`, `off_name` clears it (both
/// given is a usage error), and the help shows each with what it does instead of CLI11's
/// negated-flag form ("--a,--no-a{false}", which reads as if the default were off).
void add_switch(CLI::App* app, const std::string& on_name, const std::string& off_name, bool& value,
                const std::string& on_help, const std::string& off_help);

/// What a task needs of each recording it reads.
struct RecordingNeeds {
  const char* task;         ///< "the workbench", "identification": for the messages
  double min_seconds;       ///< of the velocity group
  double keep_seconds = 0;  ///< > 0: only the first this many seconds are used (identify --seconds)
};

/// Reads each path (one recording each), printing the reader's notices; an InputError naming the
/// file when its velocity group is shorter than needs.min_seconds or the shaft barely moves (its
/// speed spans under 1 rad/s: a stuck resolver, or a stand at rest), since neither compares nor
/// identifies a model of the motion.
std::vector<Recording> read_recordings(const std::vector<std::string>& paths,
                                       const RecordingNeeds& needs);

}  // namespace emadiag::cli
