#include "cli/slow_step_notice.h"

#include <cstdio>
#include <cstdlib>

namespace cli {

namespace {

double delaySeconds() {
  const char* v = std::getenv("FIELDVOL_SLOW_STEP_AFTER");
  if (!v || !*v) return 1.0;
  char* end = nullptr;
  const double d = std::strtod(v, &end);
  return end != v && d >= 0 && d < 3600 ? d : 1.0;
}

}  // namespace

SlowStepNotice::SlowStepNotice(std::string text, bool enabled)
    : text_(std::move(text)), start_(std::chrono::steady_clock::now()) {
  if (!enabled) return;
  const double after = delaySeconds();
  if (after <= 0) {  // printed here, not by the watcher: a quick step must not race it
    print();
    return;
  }
  const auto delay = std::chrono::duration<double>(after);
  watcher_ = std::thread([this, delay] {
    std::unique_lock<std::mutex> lock(mu_);
    if (!cv_.wait_for(lock, delay, [this] { return done_; })) print();
  });
}

void SlowStepNotice::print() {
  std::fprintf(stderr, "%s ...", text_.c_str());
  std::fflush(stderr);
  printed_ = true;
}

SlowStepNotice::~SlowStepNotice() {
  if (watcher_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_ = true;
    }
    cv_.notify_all();
    watcher_.join();
  }
  if (printed_) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(stderr, " %.1f s\n", s);
  }
}

}  // namespace cli
