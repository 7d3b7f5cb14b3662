// A line for a step of a tool that turns out slow. SlowStepNotice n("render: parsing
// blobs.cvg"), held for the step, prints its text on stderr if the step is still running
// after a second, and then, when it ends, the time it took on the same line; a quick
// step prints nothing. (A scene of 100 000 blobs spends 4 s parsing and 10 s building
// its region programs before the progress bar starts: 14 s of silence otherwise.)
// FIELDVOL_SLOW_STEP_AFTER=SECONDS sets the delay (0: always print, at once;
// for the tests).
#pragma once
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace cli {

class SlowStepNotice {
 public:
  // Nothing happens when `enabled` is false (--quiet, or a rank that does not speak).
  SlowStepNotice(std::string text, bool enabled);
  ~SlowStepNotice();
  SlowStepNotice(const SlowStepNotice&) = delete;
  SlowStepNotice& operator=(const SlowStepNotice&) = delete;

 private:
  void print();
  std::string text_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool done_ = false, printed_ = false;
  std::thread watcher_;
};

}  // namespace cli
