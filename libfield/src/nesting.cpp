// The nesting bounds and the deep-stack thread (see nesting.h).
#include "field/nesting.h"

#include <pthread.h>

#include <cstdint>
#include <exception>
#include <string>

namespace field {

namespace {

struct StackBounds {
  bool known = false;
  std::uintptr_t low = 0;  // the lowest usable address (stacks grow down here)
};

StackBounds& bounds() {
  thread_local StackBounds b = [] {
    StackBounds r;
    pthread_attr_t attr;
    if (pthread_getattr_np(pthread_self(), &attr) != 0) return r;
    void* addr = nullptr;
    std::size_t size = 0;
    if (pthread_attr_getstack(&attr, &addr, &size) == 0 && addr && size > 0) {
      r.known = true;
      r.low = reinterpret_cast<std::uintptr_t>(addr);
    }
    pthread_attr_destroy(&attr);
    return r;
  }();
  return b;
}

struct Job {
  const std::function<void()>* fn;
  std::exception_ptr error;
};

void* runJob(void* p) {
  Job* job = static_cast<Job*>(p);
  try {
    (*job->fn)();
  } catch (...) {
    job->error = std::current_exception();
  }
  return nullptr;
}

}  // namespace

std::size_t stackLeft() {
  const StackBounds& b = bounds();
  if (!b.known) return SIZE_MAX;
  auto here = reinterpret_cast<std::uintptr_t>(__builtin_frame_address(0));
  return here > b.low ? here - b.low : 0;
}

void runOnDeepStack(const std::function<void()>& fn) {
  pthread_attr_t attr;
  if (pthread_attr_init(&attr) != 0) return fn();
  pthread_t thread;
  Job job{&fn, nullptr};
  bool started = pthread_attr_setstacksize(&attr, kDeepStackBytes) == 0 &&
                 pthread_create(&thread, &attr, runJob, &job) == 0;
  pthread_attr_destroy(&attr);
  if (!started) return fn();  // e.g. under `ulimit -v`: the guards still hold
  pthread_join(thread, nullptr);
  if (job.error) std::rethrow_exception(job.error);
}

NestingGuard::NestingGuard(int& depth, int limit, const SourceLoc& loc, const char* what)
    : depth_(depth) {
  if (++depth_ > limit) {
    --depth_;
    throw SceneError(loc, std::string(what) + " nested deeper than " + std::to_string(limit) +
                              " levels");
  }
  if (stackLeft() < kStackReserve) {
    --depth_;
    throw SceneError(loc, std::string(what) + " nested too deeply for the stack (" +
                              std::to_string(depth_ + 1) + " levels)");
  }
}

}  // namespace field
