// voxelize --tolerance E (voxelizeToTolerance, voxel/voxelizer.h): the voxel size chosen
// for a reconstruction error instead of given.
//
// The criterion: for every measured quantity (the opacity, each written attribute; the
// definitions in voxel/voxelizer.h) the RMS of |live - reconstructed| over the samples
// in matter is <= E; the 99th percentile and the max are measured and reported, not
// required. Why the RMS: many scenes' opacity is discontinuous (fig1a's iso-bands are
// step functions, `isoband`; the smoke's floor slab is a box), and next to a jump the
// trilinear reconstruction is off by up to half the jump at any voxel size, so the max
// (and, once the edge band holds more than 1% of the samples, the p99) never converges.
// The RMS does: the edge band is about one voxel wide, so the squared error it adds
// shrinks like h, RMS ~ h^(1/2), while smooth parts converge like h^2.
//
// The refinement: level 0 at startResolution voxels along the longest side of the bounds
// (64 by default), each level built with buildGrids (the ordinary voxeliser, nothing
// written) and measured (reconstruction_error.h, 2^18 samples). While some quantity's
// RMS e exceeds E, its resolution need is res (e / E)^(1/p), where p is the convergence
// order measured between the last two levels, log(e_prev / e) / log(res / res_prev),
// clamped to [0.5, 2] (0.5 when the error did not fall; 1 before there are two levels);
// the next level is the largest need times 1.1, but at least 1.25 and at most 4 times the
// current resolution, and at most maxResolution. When level 0 already meets E, one
// coarser level is tried (res (e / E)^(1/2) times 1.1, at least res / 4 and 8, and only
// if 20% coarser) and kept if it meets E too: the file is then no finer than it needs. The grids of the last level that met E,
// or of the finest one built, are written, with the tolerance and the achieved error in
// the metadata (fileio/grid_contract.h, kMetaTolerance...).
//
// Limits: a level that exceeds the memory limit (--max-memory, less what the kept level
// occupies) ends the search, as does maxResolution; then the finest level built is
// written, ToleranceStats::met is false and capReason says why (the CLI warns, exit 0:
// the file is the best the limits allow, and the achieved error is in it). A tolerance
// that is not a finite number > 0, or below 1e-6 (what float voxel values of order 1
// resolve), is refused before any work; so is one whose need, predicted from the
// measured levels (after the first with the most favourable order, 2; later with the
// measured one), exceeds 4 x maxResolution: an error naming the estimate, nothing
// written. Refusing rather than writing the capped grid there: an error 4^p times over
// the tolerance is not a file the user asked for, and the search up to the cap would
// cost the most (the finest levels) for it.
#include "voxel/voxelizer.h"

#include "build.h"
#include "reconstruction_error.h"
#include "reporting.h"

#include "fileio/grid_contract.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace voxel {

namespace {

constexpr double kMinTolerance = 1e-6;
constexpr double kMinOrder = 0.5, kMaxOrder = 2.0, kFirstOrder = 1.0;
constexpr double kSafety = 1.1;
constexpr int kMinCoarse = 8;  // the coarsest level tried
constexpr double kMinStep = 1.25, kMaxStep = 4.0;
constexpr double kRefuseFactor = 4.0;  // predicted need beyond this x maxResolution: refuse

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const ErrorStats* find(const std::vector<ErrorStats>& v, const std::string& q) {
  for (auto& e : v)
    if (e.quantity == q) return &e;
  return nullptr;
}

const ErrorStats* worst(const std::vector<ErrorStats>& v) {
  const ErrorStats* w = nullptr;
  for (auto& e : v)
    if (!w || e.rms > w->rms) w = &e;
  return w;
}

std::string fmtFixed(double v) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << v;
  return s.str();
}

std::string errorLine(const ErrorStats& e) {
  std::ostringstream s;
  s << e.quantity << " rms " << fmtDouble(e.rms) << ", p99 " << fmtDouble(e.p99) << ", max "
    << fmtDouble(e.max) << " (" << e.samples << " samples)";
  return s.str();
}

std::string describe(const std::vector<ErrorStats>& errs) {
  std::string s;
  for (auto& e : errs) s += (s.empty() ? "" : "; ") + errorLine(e);
  return s.empty() ? "no samples in matter" : s;
}

}  // namespace

ToleranceStats voxelizeToTolerance(const field::Scene& scene, const Options& opt,
                                   const ToleranceOptions& topt, const std::string& outPath) {
  const double t0 = now();
  const double E = topt.tolerance;
  if (!std::isfinite(E) || !(E > 0))
    throw VoxelizeError("--tolerance must be a finite number > 0 (the RMS reconstruction error "
                        "allowed, in opacity units, e.g. 0.01), got " + fmtDouble(E));
  if (E < kMinTolerance)
    throw VoxelizeError("--tolerance " + fmtDouble(E) + " is below " + fmtDouble(kMinTolerance) +
                        ", finer than float voxel values resolve");
  if (topt.maxResolution < 1)
    throw VoxelizeError("--max-res must be a positive number of voxels, got " +
                        std::to_string(topt.maxResolution));
  if (topt.startResolution < 1)
    throw VoxelizeError("the first resolution of --tolerance must be positive");
  checkOutputPath(scene, opt, outPath);
  auto log = [&](const std::string& line) {
    if (topt.log) topt.log(line);
  };

  ToleranceStats ts;
  ts.tolerance = E;
  const uint64_t limit = memoryLimit(opt);
  Options lv = opt;
  lv.skipWrite = true;
  lv.voxelSize = 0;
  BuiltGrids best, previous;
  bool have = false, coarsening = false;
  int res = std::min(topt.startResolution, topt.maxResolution);
  for (;;) {
    const double l0 = now();
    lv.resolution = res;
    uint64_t kept = have ? best.stats.memoryBytes : 0;
    lv.maxMemoryBytes = limit > kept ? limit - kept : 1;
    BuiltGrids b;
    try {
      b = buildGrids(scene, lv, outPath, /*suggestResolution=*/!have);
    } catch (const MemoryLimitError& e) {
      if (!have) throw;
      ts.capReason = "resolution " + std::to_string(res) + " would exceed the memory limit of " +
                     fmtBytes(double(limit)) + " (--max-memory)";
      break;
    }
    std::vector<ErrorStats> errs =
        b.empty ? std::vector<ErrorStats>() : measureReconstructionError(measureTargetOf(b, opt), topt.samples, topt.seed);
    ToleranceLevel L;
    L.resolution = b.stats.resolution;
    L.voxelSize = b.stats.voxelSize;
    L.errors = errs;
    L.memoryBytes = b.stats.memoryBytes;
    L.seconds = now() - l0;
    log("tolerance: resolution " + std::to_string(L.resolution) + " (voxel size " +
        fmtDouble(L.voxelSize) + "): " + describe(errs) + " [" + fmtFixed(L.seconds) + " s]");
    ts.levels.push_back(L);
    if (coarsening) previous = std::move(best);
    best = std::move(b);
    have = true;
    ts.errors = errs;
    const ErrorStats* w = worst(errs);
    if (!w || w->rms <= E) {
      ts.met = true;
      // Met at the first level: one coarser level, predicted with order 2 (the least
      // coarsening for a smooth field), when that is at least 20% coarser.
      const bool first = ts.levels.size() == 1;
      double coarser = w && w->rms > 0 ? L.resolution * std::pow(w->rms / E, 1 / kMaxOrder) * kSafety : 0;
      coarser = std::max({coarser, L.resolution / kMaxStep, double(kMinCoarse)});
      if (!first || !(coarser < 0.8 * L.resolution)) break;
      res = int(std::ceil(coarser));
      coarsening = true;
      continue;
    }
    if (coarsening) {  // the coarser level missed: the one before is kept
      best = std::move(previous);
      ts.errors = ts.levels[ts.levels.size() - 2].errors;
      break;
    }
    // The need of each quantity over the tolerance, by the observed order.
    const ToleranceLevel* prev = ts.levels.size() >= 2 ? &ts.levels[ts.levels.size() - 2] : nullptr;
    double need = 0, optimistic = 0;
    for (auto& e : errs) {
      if (e.rms <= E) continue;
      double p = kFirstOrder;
      if (prev) {
        const ErrorStats* pe = find(prev->errors, e.quantity);
        p = kMinOrder;
        if (pe && pe->rms > e.rms && L.resolution > prev->resolution)
          p = std::clamp(std::log(pe->rms / e.rms) / std::log(double(L.resolution) / prev->resolution),
                         kMinOrder, kMaxOrder);
        optimistic = std::max(optimistic, L.resolution * std::pow(e.rms / E, 1 / p));
      } else {
        optimistic = std::max(optimistic, L.resolution * std::pow(e.rms / E, 1 / kMaxOrder));
      }
      need = std::max(need, L.resolution * std::pow(e.rms / E, 1 / p));
    }
    if (optimistic > kRefuseFactor * topt.maxResolution) {
      std::ostringstream m;
      m << "--tolerance " << fmtDouble(E) << " is out of reach: at resolution " << L.resolution
        << " the error is " << errorLine(*w) << ", and by its convergence"
        << (prev ? "" : " (at best h^2)") << " it would need a resolution of about "
        << fmtDouble(std::round(optimistic)) << " (voxel size " << fmtDouble(best.extent / optimistic)
        << "), beyond " << kRefuseFactor << " x --max-res " << topt.maxResolution
        << "; give a larger tolerance (or a larger --max-res)";
      throw VoxelizeError(m.str());
    }
    if (L.resolution >= topt.maxResolution) {
      ts.capReason = "--max-res " + std::to_string(topt.maxResolution) + " reached";
      break;
    }
    double next = std::clamp(need * kSafety, L.resolution * kMinStep, L.resolution * kMaxStep);
    res = int(std::min<double>(std::ceil(next), topt.maxResolution));
  }

  // The file, with the tolerance and the achieved error.
  openvdb::MetaMap extra;
  const ErrorStats* w = worst(ts.errors);
  extra.insertMeta(fileio::kMetaTolerance, openvdb::DoubleMetadata(E));
  extra.insertMeta(fileio::kMetaToleranceCriterion, openvdb::StringMetadata(fileio::kToleranceCriterionDescription));
  extra.insertMeta(fileio::kMetaToleranceMet, openvdb::BoolMetadata(ts.met));
  extra.insertMeta(fileio::kMetaAchievedError, openvdb::DoubleMetadata(w ? w->rms : 0.0));
  double p99 = 0, mx = 0;
  for (auto& e : ts.errors) p99 = std::max(p99, e.p99), mx = std::max(mx, e.max);
  extra.insertMeta(fileio::kMetaAchievedErrorP99, openvdb::DoubleMetadata(p99));
  extra.insertMeta(fileio::kMetaAchievedErrorMax, openvdb::DoubleMetadata(mx));
  extra.insertMeta(fileio::kMetaAchievedErrors, openvdb::StringMetadata(describe(ts.errors)));
  ts.stats = writeGrids(best, scene, opt, outPath, extra);
  ts.seconds = now() - t0;
  return ts;
}

std::string formatToleranceSummary(const ToleranceStats& ts) {
  std::ostringstream s;
  const ToleranceLevel* last = ts.levels.empty() ? nullptr : &ts.levels.back();
  s << "tolerance: " << fmtDouble(ts.tolerance) << " (RMS reconstruction error of every quantity below) "
    << (ts.met ? "met" : "NOT met") << " at resolution " << ts.stats.resolution << " (voxel size "
    << fmtDouble(ts.stats.voxelSize) << "), " << ts.levels.size() << " level(s) in "
    << fmtFixed(ts.seconds) << " s";
  if (last) {
    s << ":";
    for (auto& l : ts.levels) s << " " << l.resolution;
  }
  s << "\n";
  for (auto& e : ts.errors) s << "  " << errorLine(e) << "\n";
  if (!ts.met)
    s << "warning: --tolerance " << fmtDouble(ts.tolerance) << " not met: " << ts.capReason
      << "; wrote the finest grid built, RMS error " << fmtDouble(worst(ts.errors) ? worst(ts.errors)->rms : 0)
      << " (" << (worst(ts.errors) ? worst(ts.errors)->quantity : "") << ")\n";
  return s.str();
}

}  // namespace voxel
