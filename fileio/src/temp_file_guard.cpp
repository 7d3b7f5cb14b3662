// TempFileGuard (temp_file_guard.h): the path in a static buffer and an async-signal-safe
// handler (unlink, restore the default action, re-raise).
#include "fileio/temp_file_guard.h"

#include <atomic>
#include <cstdio>
#include <cstring>

#include <unistd.h>

namespace fileio {

namespace {

char gTempPath[4096];
std::atomic<bool> gTempActive{false};
const int kGuarded[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGXFSZ};

extern "C" void onSignal(int sig) {
  if (gTempActive.load()) ::unlink(gTempPath);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

TempFileGuard::TempFileGuard(const std::string& tempPath) {
  std::snprintf(gTempPath, sizeof gTempPath, "%s", tempPath.c_str());
  gTempActive = true;
  for (int i = 0; i < kSignals; ++i) {
    sigaction(kGuarded[i], nullptr, &old_[i]);
    // A signal the process was started with ignored (nohup, a background job of a
    // shell without job control) stays ignored: the run must not die of it now.
    if (old_[i].sa_handler == SIG_IGN) continue;
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = kGuarded[i] == SIGXFSZ ? SIG_IGN : onSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(kGuarded[i], &sa, nullptr);
  }
}

TempFileGuard::~TempFileGuard() {
  for (int i = 0; i < kSignals; ++i) sigaction(kGuarded[i], &old_[i], nullptr);
  gTempActive = false;
}

}  // namespace fileio
