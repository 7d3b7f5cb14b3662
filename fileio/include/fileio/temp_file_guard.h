// The temporary file of an atomic write (write beside the output, then rename), removed
// when the process is killed by a signal while writing it. For the life of a guard:
// SIGINT, SIGTERM, SIGHUP and SIGQUIT remove the file and then act as they would have
// (the process dies by the same signal, so shells and schedulers see why); SIGXFSZ
// (over `ulimit -f`) is ignored, so exceeding the limit is a write error the writer
// reports and cleans up, not a silent death. A signal ignored when the guard is made
// (nohup, background jobs) stays ignored. One guard at a time per process (the tools
// write one file at a time); plain C++ and POSIX.
#pragma once
#include <csignal>
#include <string>

namespace fileio {

class TempFileGuard {
 public:
  explicit TempFileGuard(const std::string& tempPath);
  ~TempFileGuard();
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;

 private:
  static constexpr int kSignals = 5;  // INT, TERM, HUP, QUIT, XFSZ
  struct sigaction old_[kSignals];
};

}  // namespace fileio
