// Running the frames of a sequence (`voxelize --frames`, `render --frames`), several at
// once when cores are free, under one thread budget.
//
// Frames run in batches. A batch's frames are prepared one by one (`prepare`: loading
// the frame's scene, which may read files in a child process: nothing else runs then),
// then their work runs concurrently (tbb::parallel_for, one frame per task; each
// frame's own parallel loops nest in the same thread pool, so a frame too small to
// keep every core busy leaves them to the others). The whole run is held to
// `threads` threads (tbb::global_control). With `jobs` 0 (auto) the first frame runs
// alone, and the process's peak memory after it decides how many frames fit in
// `memoryBudget` at once (at most the thread count, and kMaxJobs); each frame's result
// is the same as when it runs alone.
//
// Each frame's report is printed whole, under a lock, as the frame finishes (so lines
// of concurrent frames never mix; their order follows completion). A frame that fails
// stops the run: no frame starts after it, frames running at that moment finish (their
// files are complete), and the failure is thrown as FrameFailure with the frame number.
// Exceptions never cross TBB's task boundaries (each frame catches its own), so TBB's
// cancellation never cuts a running frame's loops short.
#pragma once
#include <cstdint>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cli {

inline constexpr int kMaxJobs = 16;

// A frame's work: does it and returns its report (printed as it is; "" prints nothing).
// Throws on failure.
using FrameWork = std::function<std::string()>;

struct FrameRunOptions {
  int threads = 0;           // the run's threads (0: all cores), shared by its frames
  int jobs = 0;              // frames at once; 0: auto (above)
  uint64_t memoryBudget = 0; // auto: peak memory of the frames at once (0: half the RAM)
  std::function<void(const std::string&)> print;  // a report; default: stderr
};

struct FrameRunStats {
  int jobs = 1;              // frames at once after the first batch
  size_t frames = 0;         // frames done
  double seconds = 0;        // wall clock
};

// The failure of frame `frame`: what() is "frame N: MESSAGE"; `cause` the exception the
// frame threw; `finished` the frames done before the run stopped (their files kept).
class FrameFailure : public std::runtime_error {
 public:
  FrameFailure(long frame, std::exception_ptr cause, size_t finished, const std::string& what);
  long frame;
  std::exception_ptr cause;
  size_t finished;
};

// Runs `prepare(f)` and then its work for every f of `frames` (above). Throws
// FrameFailure for the first failing frame (in frame order among those that failed).
FrameRunStats runFrames(const std::vector<long>& frames, const FrameRunOptions& options,
                        const std::function<FrameWork(long frame)>& prepare);

// Prints a FrameFailure the one way both tools do: "TOOL: error: frame N failed; ...
// K finished frame(s) kept" and then the frame's own error (cli::printError, a scene
// error with its location). Returns 1.
int printFrameFailure(const std::string& tool, const FrameFailure& failure);

}  // namespace cli
