// Long runs (voxelize, render, big evaluations) release the GIL; Ctrl-C still stops
// them at the libraries' natural hooks, their progress callbacks (an image row, a
// voxelisation stage's steps). An Interruptible is made on the calling Python thread;
// its poll(), called from the callbacks on any thread, runs Python's signal handlers on
// that thread (with the GIL, at most every 50 ms) and, once a handler raised
// (KeyboardInterrupt), throws Interrupted (errors.h) from every thread that polls, so
// the run unwinds (TBB cancels its work) and the binding raises the pending exception.
// Work between hooks (reading files, setting a render up, the bounds search, writing
// the file) is not interrupted.
#pragma once
#include <atomic>
#include <chrono>
#include <thread>

namespace fieldvol_py {

class Interruptible {
 public:
  Interruptible();  // on the Python thread that starts the run, holding the GIL
  // From any thread, without the GIL: throws Interrupted once a signal handler raised.
  // Never throws while an exception is already unwinding the stack.
  void poll();
  bool interrupted() const { return stop_.load(); }

 private:
  std::thread::id owner_;
  std::chrono::steady_clock::time_point last_;
  std::atomic<bool> stop_{false};
};

}  // namespace fieldvol_py
