// The frame runner (frame_runner.h): batches prepared serially and run with
// tbb::parallel_for, the first alone to measure the memory a frame needs.
#include "cli/frame_runner.h"

#include "cli/cli_args.h"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>

namespace cli {

namespace {

uint64_t halfTheRam() {
  long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return uint64_t(4) << 30;
  return uint64_t(pages) * uint64_t(page) / 2;
}

uint64_t peakResidentBytes() {
  rusage ru{};
  if (::getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return uint64_t(ru.ru_maxrss) * 1024;  // KiB on Linux
}

std::string what(std::exception_ptr e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return x.what();
  } catch (...) {
    return "unknown error";
  }
}

}  // namespace

FrameFailure::FrameFailure(long f, std::exception_ptr c, size_t n, const std::string& w)
    : std::runtime_error(w), frame(f), cause(std::move(c)), finished(n) {}

FrameRunStats runFrames(const std::vector<long>& frames, const FrameRunOptions& opt,
                        const std::function<FrameWork(long)>& prepare) {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<tbb::global_control> gc;
  if (opt.threads > 0)
    gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               size_t(opt.threads));
  const int threads = opt.threads > 0 ? opt.threads : std::max(1, tbb::info::default_concurrency());
  std::mutex printMutex;
  auto print = [&](const std::string& report) {
    if (report.empty()) return;
    std::lock_guard<std::mutex> lock(printMutex);
    if (opt.print) opt.print(report);
    else std::fputs(report.c_str(), stderr);
  };

  FrameRunStats st;
  int jobs = opt.jobs > 0 ? std::min(opt.jobs, kMaxJobs) : 1;  // auto: the first frame alone
  std::optional<size_t> failedAt;  // index into `frames` of the first failure
  std::exception_ptr failure;
  size_t next = 0;
  while (next < frames.size() && !failedAt) {
    const size_t n = std::min(frames.size() - next, size_t(jobs));
    // Prepared one by one: a scene's volume("x.vdb") forks a child for its trial read,
    // which must not happen while other frames' threads hold locks.
    std::vector<FrameWork> work;
    for (size_t i = 0; i < n && !failedAt; ++i) {
      try {
        work.push_back(prepare(frames[next + i]));
      } catch (...) {
        failedAt = next + i;
        failure = std::current_exception();
      }
    }
    // Each task catches its own exception: one escaping would cancel the others' loops.
    std::vector<std::exception_ptr> errors(work.size());
    std::vector<char> done(work.size(), 0);
    auto runOne = [&](size_t i) {
      try {
        print(work[i]());
        done[i] = 1;
      } catch (...) {
        errors[i] = std::current_exception();
      }
    };
    if (work.size() == 1) runOne(0);
    else
      tbb::parallel_for(size_t(0), work.size(), [&](size_t i) { runOne(i); },
                        tbb::simple_partitioner());
    for (size_t i = 0; i < work.size(); ++i) {
      if (done[i]) ++st.frames;
      if (errors[i] && (!failedAt || next + i < *failedAt)) {
        failedAt = next + i;
        failure = errors[i];
      }
    }
    if (next == 0 && opt.jobs <= 0) {
      // How many frames fit at once: the peak memory of the process after one frame
      // (its libraries included: an over-estimate of one frame's own).
      const uint64_t budget = opt.memoryBudget ? opt.memoryBudget : halfTheRam();
      const uint64_t peak = std::max<uint64_t>(peakResidentBytes(), 1);
      const uint64_t fit = std::max<uint64_t>(budget / peak, 1);
      jobs = int(std::min<uint64_t>({fit, uint64_t(threads), uint64_t(kMaxJobs)}));
    }
    next += n;
  }
  st.jobs = jobs;
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (failedAt) {
    const long f = frames[*failedAt];
    throw FrameFailure(f, failure, st.frames, "frame " + std::to_string(f) + ": " + what(failure));
  }
  return st;
}

int printFrameFailure(const std::string& tool, const FrameFailure& f) {
  std::fprintf(stderr,
               "%s: error: frame %ld failed; it left no file, the run stopped there "
               "(%zu finished frame(s) kept)\n",
               tool.c_str(), f.frame, f.finished);
  try {
    std::rethrow_exception(f.cause);
  } catch (const std::exception& e) {
    return printError(tool, e);
  } catch (...) {
    return printError(tool, std::string("unknown error"));
  }
}

}  // namespace cli
