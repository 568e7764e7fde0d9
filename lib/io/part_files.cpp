#include "lib/io/part_files.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace emadiag {
namespace {

// A slot's state: free, being filled (the handler skips it), or holding a path.
enum SlotState : int { kFree = 0, kBusy = 1, kReady = 2 };

struct Slot {
  std::atomic<int> state{kFree};
  char path[kMaxPathBytes];
};
Slot g_slots[kMaxPartFiles];

extern "C" void remove_part_files_and_die(int signal) {
  for (Slot& s : g_slots)
    if (s.state.load(std::memory_order_acquire) == kReady) ::unlink(s.path);
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

}  // namespace

PartFileRegistration::PartFileRegistration(const std::string& path) {
  if (path.size() + 1 > static_cast<std::size_t>(kMaxPathBytes)) return;
  for (int k = 0; k < kMaxPartFiles; ++k) {
    int expected = kFree;
    if (!g_slots[k].state.compare_exchange_strong(expected, kBusy, std::memory_order_acq_rel))
      continue;
    std::memcpy(g_slots[k].path, path.c_str(), path.size() + 1);
    g_slots[k].state.store(kReady, std::memory_order_release);
    slot_ = k;
    return;
  }
}

void PartFileRegistration::release() {
  if (slot_ < 0) return;
  g_slots[slot_].state.store(kFree, std::memory_order_release);
  slot_ = -1;
}

void remove_part_files_on_signals() {
  // A signal the process was started ignoring (nohup's SIGHUP, a background job's SIGINT) stays
  // ignored.
  for (int s : {SIGINT, SIGTERM, SIGHUP})
    if (std::signal(s, remove_part_files_and_die) == SIG_IGN) std::signal(s, SIG_IGN);
}

}  // namespace emadiag
