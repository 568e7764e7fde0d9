#pragma once
// The temporary files being written (PATH.part, renamed over PATH when complete: atomic_file.h,
// RecordingCsvWriter), removed when the process is stopped by a signal. A destructor removes
// one on an exception; a signal runs no destructor, and an interrupted `simulate` or `study`
// left NAME.*.csv.part files beside the finished ones.
//
// The registry is a fixed table that the signal handler reads with atomics only (it may do no
// more than unlink(2), re-raise and exit): at most kMaxPartFiles files of up to kMaxPathBytes at
// once; a file beyond either is written as before, just not removed on a signal.
#include <string>

namespace emadiag {

inline constexpr int kMaxPartFiles = 64;
inline constexpr int kMaxPathBytes = 4096;

/// While alive, `path` is removed if SIGINT, SIGTERM or SIGHUP stops the process (the handlers
/// are those of remove_part_files_on_signals()). It does not remove the file itself.
class PartFileRegistration {
 public:
  explicit PartFileRegistration(const std::string& path);
  ~PartFileRegistration() { release(); }
  PartFileRegistration(const PartFileRegistration&) = delete;
  PartFileRegistration& operator=(const PartFileRegistration&) = delete;

  /// Ends the registration early (once the file is renamed into place).
  void release();

 private:
  int slot_ = -1;  ///< -1: not registered (table full or path too long)
};

/// Installs the handlers: remove every registered file, then die of the signal as before (exit
/// status 128 + signal for the shell). A signal already ignored stays ignored. The command-line
/// tool calls it once at start.
void remove_part_files_on_signals();

}  // namespace emadiag
