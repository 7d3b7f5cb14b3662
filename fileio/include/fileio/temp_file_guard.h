// The temporary file of an atomic write (write beside the output, then rename), removed
// when the process is killed by a signal while writing it. While any guard lives:
// SIGINT, SIGTERM, SIGHUP and SIGQUIT remove every guarded file and then act as they
// would have (the process dies by the same signal, so shells and schedulers see why);
// SIGXFSZ (over `ulimit -f`) is ignored, so exceeding the limit is a write error the
// writer reports and cleans up, not a silent death. A signal ignored when the first
// guard is made (nohup, background jobs) stays ignored. Up to kMaxGuards guards live
// at once (the frames of a sequence write concurrently: cli/frame_runner.h); one more
// waits until one ends. Plain C++ and POSIX.
#pragma once
#include <string>

namespace fileio {

class TempFileGuard {
 public:
  static constexpr int kMaxGuards = 64;
  explicit TempFileGuard(const std::string& tempPath);
  ~TempFileGuard();
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;

 private:
  int slot_;
};

}  // namespace fileio
