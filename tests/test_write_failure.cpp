// A write the system refuses (here: past RLIMIT_FSIZE, errno EFBIG, the way a full disk gives
// ENOSPC) is reported with the system's reason and the file's name, removes its .part file and
// leaves what was already at the path untouched. Each case runs in a forked child, so the limit
// never reaches the test process.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>

#include "lib/error.h"
#include "lib/io/atomic_file.h"
#include "lib/io/recording_csv.h"
#include "test_helpers.h"

namespace emadiag {
namespace {
using namespace emadiag::testing;

constexpr rlim_t kFileSizeLimit = 64 * 1024;

// Runs `write` in a child whose files may not grow past kFileSizeLimit; returns the message of the
// InputError it threw, or a text starting "no error" / "child" when it did not.
std::string error_of_limited_write(const std::function<void()>& write) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ::signal(SIGXFSZ, SIG_IGN);  // the write then fails with EFBIG instead of killing the child
    const rlimit limit{kFileSizeLimit, kFileSizeLimit};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    std::string message = "no error";
    try {
      write();
    } catch (const InputError& e) {
      message = e.what();
    } catch (const std::exception& e) {
      message = std::string("child: not an InputError: ") + e.what();
    }
    const ssize_t n = ::write(fds[1], message.data(), message.size());
    ::_exit(n == static_cast<ssize_t>(message.size()) ? 0 : 1);
  }
  ::close(fds[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof buffer)) > 0;) message.append(buffer, n);
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  return message;
}

TEST(WriteFailure, AtomicFileNamesTheSystemsReasonAndKeepsTheOldFile) {
  TempDir dir("write-failure");
  const std::string path = dir.file("model.toml");
  write_text(path, "the old contents\n");
  const std::string message =
      error_of_limited_write([&] { write_file_atomically(path, std::string(1 << 20, 'x')); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find(std::strerror(EFBIG)), std::string::npos) << message;
  EXPECT_EQ(read_text(path), "the old contents\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
}

TEST(WriteFailure, RecordingWriterNamesTheSystemsReasonAndKeepsTheOldFile) {
  TempDir dir("write-failure-csv");
  const std::string path = dir.file("run.csv");
  write_text(path, "time_s,position_m\n0,0\n");
  const std::string message = error_of_limited_write([&] {
    RecordingCsvWriter w(path, Metadata(), {"position"}, {*find_unit("m")}, 1000.0, 0.0);
    const std::vector<double> v(200000, 0.123456789);
    w.write({std::span<const double>(v)});
    w.commit();
  });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find(std::strerror(EFBIG)), std::string::npos) << message;
  EXPECT_EQ(read_text(path), "time_s,position_m\n0,0\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
}

}  // namespace
}  // namespace emadiag
