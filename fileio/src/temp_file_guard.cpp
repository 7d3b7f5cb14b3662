// TempFileGuard (temp_file_guard.h): the paths in a static table of slots and an
// async-signal-safe handler (unlink every active slot, restore the default action,
// re-raise); the handlers are installed by the first live guard and restored by the
// last, under a mutex (never in the handler).
#include "fileio/temp_file_guard.h"

#include <atomic>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <mutex>

#include <unistd.h>

namespace fileio {

namespace {

constexpr int kSignals = 5;  // INT, TERM, HUP, QUIT, XFSZ
const int kGuarded[kSignals] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGXFSZ};

char gTempPath[TempFileGuard::kMaxGuards][4096];
std::atomic<bool> gActive[TempFileGuard::kMaxGuards];

std::mutex gMutex;  // the slots' claims, the count and the saved handlers
std::condition_variable gSlotFreed;
int gLive = 0;
struct sigaction gOld[kSignals];

extern "C" void onSignal(int sig) {
  for (int i = 0; i < TempFileGuard::kMaxGuards; ++i)
    if (gActive[i].load()) ::unlink(gTempPath[i]);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void installHandlers() {
  for (int i = 0; i < kSignals; ++i) {
    sigaction(kGuarded[i], nullptr, &gOld[i]);
    // A signal the process was started with ignored (nohup, a background job of a
    // shell without job control) stays ignored: the run must not die of it now.
    if (gOld[i].sa_handler == SIG_IGN) continue;
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = kGuarded[i] == SIGXFSZ ? SIG_IGN : onSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(kGuarded[i], &sa, nullptr);
  }
}

void restoreHandlers() {
  for (int i = 0; i < kSignals; ++i) sigaction(kGuarded[i], &gOld[i], nullptr);
}

}  // namespace

TempFileGuard::TempFileGuard(const std::string& tempPath) : slot_(-1) {
  std::unique_lock<std::mutex> lock(gMutex);
  for (;;) {
    for (int i = 0; i < kMaxGuards && slot_ < 0; ++i)
      if (!gActive[i].load()) slot_ = i;
    if (slot_ >= 0) break;
    gSlotFreed.wait(lock);
  }
  std::snprintf(gTempPath[slot_], sizeof gTempPath[slot_], "%s", tempPath.c_str());
  gActive[slot_] = true;  // after the path: the handler reads the path of an active slot
  if (gLive++ == 0) installHandlers();
}

TempFileGuard::~TempFileGuard() {
  std::lock_guard<std::mutex> lock(gMutex);
  gActive[slot_] = false;
  if (--gLive == 0) restoreHandlers();
  gSlotFreed.notify_one();
}

}  // namespace fileio
