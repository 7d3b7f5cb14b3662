// What the voxeliser tells its caller (private to voxelize/src): throttled progress,
// the non-finite values found while sampling, and the number formats of its messages.
// No OpenVDB types.
#pragma once
#include "voxel/voxelizer.h"

#include "field/batch_eval.h"

#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace voxel {

// 6 significant digits; bytes as "1.5 GiB"; bounds as "(x0, y0, z0) - (x1, y1, z1)".
std::string fmtDouble(double v);
std::string fmtBytes(double b);
std::string boundsString(const double lo[3], const double hi[3]);

// Throttled, serialised progress reporting.
class Progress {
 public:
  Progress(const Options& o, const char* stage, uint64_t total)
      : fn_(o.progress), stage_(stage), total_(total ? total : 1) {
    if (fn_) fn_(stage_, 0.0);
  }
  ~Progress() {
    if (fn_) fn_(stage_, 1.0);
  }
  void add(uint64_t n) {
    if (!fn_) return;
    uint64_t d = done_.fetch_add(n) + n;
    uint64_t step = total_ / 200 + 1;
    if (d / step != (d - n) / step) {
      std::unique_lock<std::mutex> lock(m_, std::try_to_lock);
      if (lock.owns_lock()) fn_(stage_, std::min(1.0, double(d) / double(total_)));
    }
  }

 private:
  const std::function<void(const char*, double)>& fn_;
  const char* stage_;
  uint64_t total_;
  std::atomic<uint64_t> done_{0};
  std::mutex m_;
};

// Non-finite values: counts per field and the first position (world coordinates; the
// samples are in the voxeliser's local frame, whose world origin the tracker is given).
class NanTracker {
 public:
  // `origin`: the world position of the local frame's origin (Geometry::origin).
  explicit NanTracker(const double origin[3]) {
    for (int d = 0; d < 3; ++d) origin_[d] = origin[d];
  }
  void record(const std::string& field, size_t count, field::BatchEvaluator& be,
              const float* xs, const float* ys, const float* zs, size_t n) {
    std::lock_guard<std::mutex> lock(m_);
    NonFiniteReport& r = reports_[field];
    bool first = r.count == 0;
    r.field = field;
    r.count += count;
    if (!first) return;
    size_t at = 0;
    for (size_t i = 0; i < n; ++i) {
      float v;
      if (be.eval(xs + i, ys + i, zs + i, &v, 1) > 0) {
        at = i;
        break;
      }
    }
    r.x = origin_[0] + xs[at], r.y = origin_[1] + ys[at], r.z = origin_[2] + zs[at];
  }
  std::vector<NonFiniteReport> reports() const {
    std::vector<NonFiniteReport> out;
    for (auto& kv : reports_) out.push_back(kv.second);
    return out;
  }

 private:
  double origin_[3] = {0, 0, 0};
  std::mutex m_;
  std::map<std::string, NonFiniteReport> reports_;
};

}  // namespace voxel
