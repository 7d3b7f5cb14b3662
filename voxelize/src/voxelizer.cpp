// The voxeliser: a scene's fields -> sparse OpenVDB grids, top-down and interval-pruned.
//
// Algorithm
//  1. Geometry: voxel size h (from --res over the longest side of the bounds, or given);
//     voxel (i, j, k) is centred at world (i h, j h, k h); the index box is every voxel
//     whose cell meets the bounds. Far from the world origin (the bounds' centre farther
//     than 16 times their longest side) the fields are compiled in a local frame whose
//     origin is the voxel centre o h nearest the bounds' centre (x -> x' + o h in the
//     DAG) and every point and interval evaluation below uses local coordinates
//     (i - o) h; near the origin o = 0 and nothing changes.
//  2. Density topology, top-down: an octree over index space aligned to the VDB tree
//     (boxes of 4096, 2048, ..., 16, 8 voxels; the VDB node sizes 4096/128/8 are among
//     them). Each box of voxel centres is interval-evaluated with the opacity program
//     shortened for its parent box:
//       - opacity provably <= 0          -> nothing (never sampled);
//       - interval narrower than the tile tolerance and the box inside the index box
//                                         -> active constant tile(s) (VDB tiles at levels
//                                            1/2/3, several of them for 16..64 and
//                                            256..2048 boxes);
//       - else recurse; 8^3 boxes become leaf work items carrying the program shortened
//         for them (min/max/select branches decided over the box are dropped and values
//         constant over it folded, Program::shorten: a new program only when it is at
//         least 25% shorter, otherwise the parent's).
//     The boxes of 128 voxels are the parallel tasks (TBB). The number of leaves gives the
//     memory estimate; the recursion stops as soon as it exceeds the limit.
//  3. Density values: the leaves are filled in parallel with the batch evaluator (one per
//     thread and tape), 512 points per call; a voxel is active where O > 0.
//  4. Attributes: the density topology (tiles included) dilated by one voxel
//     (26-neighbourhood, tiles preserved) is the attribute support. Its tiles are
//     interval-checked for constancy (else split down to leaves); its leaves are grouped
//     by 64^3 block, the programs are shortened top-down over the boxes holding leaves
//     (each box from its parent's: from the 4096^3 root boxes down to 128^3, then
//     blocks, 32^3, 16^3, leaves), constant leaves need no
//     samples, and other leaves are evaluated at their active voxels only (the colour
//     and every attribute but the geometry: at those in matter only).
//     Then the apron (the support's voxels outside matter) of the colour and of every
//     attribute but the geometry is set to the density-weighted mean of its neighbours
//     in matter (attribute_apron.h), in parallel over the leaves, tiles over the apron
//     split first: plain trilinear clients see no fringe of another object's attribute.
//     A stored scene field (--store-fields) is built as steps 2 and 3 build the density,
//     but on the field itself, unmapped: active where it is not 0 (stored_field.h).
//  5. The grids are turned into the file's axes (the scene's up onto +Z, Blender's;
//     fileio/scene_axes.h) and written atomically: temporary file in the output
//     directory, rename (fileio/grid_file_write.h, shared with `vdbtools convert`: a
//     .vdb, or NanoVDB for an output named .nvdb).
//
// In parts (voxelize --brick i/N, mpirun voxelize; voxel/voxelize_parts.h): step 2's
// serial top is run whole and its bricks dealt (part_plan.*); the part runs its bricks
// and the density one leaf beyond them, keeps its bricks' nodes (brick_copy.h) and
// leaves the apron of step 4 to the merge (voxelize_parts.cpp); part_key.* names the
// voxelisation a part belongs to.
//
// Files: this one runs the steps (checks, bounds, the lattice and its local frame, the
// memory check with a resolution that fits, the statistics), split in two (build.h:
// buildGrids steps 0-4, writeGrids step 5) for tolerance.cpp, which builds at several
// resolutions, measures each (reconstruction_error.*) and writes one; field_plan.* which grids
// (step 0), bounds.cpp deriveBounds, density_topology.* step 2, density_values.* step 3,
// attributes.*, attribute_apron.* and grid_assembly.* step 4, file_metadata.* the
// metadata of step 5; lattice.h, programs.h and reporting.* the shared pieces.
#include "voxel/voxelizer.h"

#include "build.h"
#include "density_topology.h"
#include "density_values.h"
#include "field_plan.h"
#include "file_metadata.h"
#include "grid_assembly.h"
#include "lattice.h"
#include "part_key.h"
#include "part_plan.h"
#include "programs.h"
#include "reporting.h"

#include "fileio/grid_contract.h"
#include "fileio/output_path.h"
#include "fileio/grid_file_write.h"
#include "fileio/nanovdb_write.h"
#include "fileio/scene_axes.h"

#include <openvdb/openvdb.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <unordered_map>
#include <unistd.h>

namespace voxel {

namespace {

constexpr double kLeafBytesFloat = sizeof(FloatLeaf) + 512 * sizeof(float);
constexpr double kApronFactor = 1.5;  // attribute leaves per density leaf (estimate)

uint64_t defaultMemoryLimit() {
  long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return uint64_t(4) << 30;
  return uint64_t(pages) * uint64_t(page) / 2;
}

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

uint64_t memoryLimit(const Options& opt) {
  return opt.maxMemoryBytes ? opt.maxMemoryBytes : defaultMemoryLimit();
}

// The lattice of voxel size h over the bounds, with its local frame (step 1 and "The
// local frame" below).
Geometry latticeFor(const double lo[3], const double hi[3], double h) {
  double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  double far = 0;
  for (int d = 0; d < 3; ++d) far = std::max(far, std::fabs(0.5 * (lo[d] + hi[d])));
  const bool farAway = far > 16 * extent;
  Geometry g;
  g.h = h;
  for (int d = 0; d < 3; ++d) {
    double a = std::floor(lo[d] / h + 0.5), b = std::ceil(hi[d] / h - 0.5);
    if (std::fabs(a) > (1 << 30) || std::fabs(b) > (1 << 30))
      throw VoxelizeError("voxel size " + fmtDouble(h) + " is too small for the bounds " +
                          boundsString(lo, hi) + " (index coordinates beyond 2^30)");
    g.imin[d] = int(a);
    g.imax[d] = std::max(int(a), int(b));
    if (farAway)
      g.o[d] = std::clamp(int(std::lround(0.5 * (lo[d] + hi[d]) / h)), g.imin[d], g.imax[d]);
  }
  return g;
}

ProgPtr compileInFrame(const field::Scene& scene, const Geometry& g,
                       std::unordered_map<field::NodeId, field::NodeId>& memo, field::NodeId node) {
  field::Dag& dag = *scene.dag;
  if (g.isLocal())
    node = dag.substitute(node, dag.add(dag.x(), dag.constant(g.origin(0))),
                          dag.add(dag.y(), dag.constant(g.origin(1))),
                          dag.add(dag.z(), dag.constant(g.origin(2))), memo);
  return makeProg(field::Program::compile(dag, node));
}

void checkOutputPath(const field::Scene& scene, const Options& opt, const std::string& outPath) {
  if (opt.skipWrite) return;
  try {
    fileio::checkGridFileWritable(outPath);  // a .nvdb needs NanoVDB support
    // Not the scene, an included file or a data file the scene read.
    std::vector<std::string> inputs = scene.files;
    inputs.push_back(scene.path);
    inputs.insert(inputs.end(), scene.dataFiles.begin(), scene.dataFiles.end());
    fileio::checkNotAnInput(outPath, inputs);
  } catch (const std::runtime_error& e) {
    throw VoxelizeError(e.what());
  }
}

BuiltGrids buildGrids(const field::Scene& scene, const Options& opt, const std::string& outPath,
                      bool suggestResolution) {
  BuiltGrids out;
  out.startSeconds = steadySeconds();
  openvdb::initialize();
  Stats& st = out.stats;
  if (!scene.dag || scene.root.opacity == field::kNoNode)
    throw VoxelizeError("the scene has no object to voxelise");
  const double delta = scene.render.samplingDistance;
  if (!(delta > 0) || !std::isfinite(delta))
    throw VoxelizeError("the scene's sampling_distance must be positive, got " + fmtDouble(delta));
  if (opt.voxelSize == 0 && opt.resolution <= 0)
    throw VoxelizeError("resolution must be a positive number of voxels, got " +
                        std::to_string(opt.resolution));
  if (opt.voxelSize < 0 || !std::isfinite(opt.voxelSize))
    throw VoxelizeError("voxel size must be positive, got " + fmtDouble(opt.voxelSize));
  if (!(opt.tileTolerance >= 0))
    throw VoxelizeError("tile tolerance must be >= 0");
  const bool inParts = opt.partCount > 0;
  if (inParts && (opt.partIndex < 0 || opt.partIndex >= opt.partCount))
    throw VoxelizeError("part " + std::to_string(opt.partIndex) + "/" +
                        std::to_string(opt.partCount) + " is out of range (0 to " +
                        std::to_string(opt.partCount - 1) + ")");
  if (inParts && !opt.skipWrite && fileio::isNanoVdbPath(outPath))
    throw VoxelizeError("'" + outPath + "': a part (--brick) is a .vdb file; merge the parts "
                        "with vdbtools merge, which writes .nvdb");

  // Step 0: the fields to write.
  std::vector<Plan> plans = planFields(scene, opt);

  // Bounds.
  double lo[3], hi[3];
  bool empty = false;
  if (opt.hasBounds) {
    for (int d = 0; d < 3; ++d) lo[d] = opt.boundsMin[d], hi[d] = opt.boundsMax[d];
  } else if (scene.render.hasBounds) {
    lo[0] = scene.render.boundsMin.x, lo[1] = scene.render.boundsMin.y, lo[2] = scene.render.boundsMin.z;
    hi[0] = scene.render.boundsMax.x, hi[1] = scene.render.boundsMax.y, hi[2] = scene.render.boundsMax.z;
  } else if (!deriveBounds(scene, lo, hi)) {
    empty = true;  // opacity provably 0 everywhere: an empty (valid) file
    for (int d = 0; d < 3; ++d) lo[d] = -1, hi[d] = 1;
  }
  for (int d = 0; d < 3; ++d) {
    if (!std::isfinite(lo[d]) || !std::isfinite(hi[d]) || !(lo[d] < hi[d]) ||
        std::fabs(lo[d]) > 1e9 || std::fabs(hi[d]) > 1e9)
      throw VoxelizeError("bad bounds " + boundsString(lo, hi) +
                          ": need finite x0 < x1, y0 < y1, z0 < z1 within +-1e9");
  }
  double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});

  checkOutputPath(scene, opt, outPath);

  uint64_t limit = memoryLimit(opt);
  double attrLeafBytes = 0;
  for (auto& p : plans)
    if (p.kind != Plan::Density)
      attrLeafBytes += kApronFactor * (p.kind == Plan::Color ? sizeof(Vec3Tree::LeafNodeType) + 512 * 12.0
                                                             : kLeafBytesFloat);
  double perLeaf = kLeafBytesFloat + attrLeafBytes + sizeof(DensityLeafItem) + 64;

  std::unique_ptr<tbb::global_control> gc;
  if (opt.threads > 0)
    gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               size_t(opt.threads));

  // The local frame: when the bounds' centre lies farther from the world origin than 16
  // times their longest side (the rule of render::localFrameOrigin), the fields are
  // compiled with x -> x' + ox (etc.) and evaluated at x' = x - ox, where (ox, oy, oz) is
  // the voxel centre nearest the bounds' centre: float coordinates around 1e5 are 0.008
  // apart, local ones keep the object's detail. Constant offsets fold in double in the
  // DAG ((x' + ox) - c = x' + (ox - c)). Otherwise the world frame is kept, and with it
  // exactly the programs and sample coordinates of an object near the origin.
  auto geometryFor = [&](double h) { return latticeFor(lo, hi, h); };
  // A field compiled in g's local frame; `memo` is shared by the fields of one frame.
  auto compileIn = [&](const Geometry& g, std::unordered_map<field::NodeId, field::NodeId>& memo,
                       field::NodeId node) { return compileInFrame(scene, g, memo, node); };
  double h = opt.voxelSize > 0 ? opt.voxelSize : extent / opt.resolution;
  if (!(h > 0) || !std::isfinite(h)) throw VoxelizeError("bad voxel size " + fmtDouble(h));
  if (h < fileio::kMinVoxelSize)
    throw VoxelizeError("voxel size " + fmtDouble(h) + " (bounds " + boundsString(lo, hi) +
                        ") is below " + fmtDouble(fileio::kMinVoxelSize) +
                        ", the smallest an OpenVDB transform takes; scale the scene up, or "
                        "give larger --bounds or a smaller --res");
  Geometry geo = geometryFor(h);
  std::unordered_map<field::NodeId, field::NodeId> localMemo;
  // The density support: where any class of rays sees matter (the opacity itself for a
  // scene without effect flags).
  const field::NodeId supportOpacity = scene.root.anyView(*scene.dag);
  ProgPtr opacity = compileIn(geo, localMemo, supportOpacity);
  for (auto& p : plans)
    for (field::NodeId n : p.spec.nodes)
      p.spec.progs.push_back(n == field::kNoNode ? nullptr : compileIn(geo, localMemo, n));

  // Step 2: density topology, with the memory check.
  DensityCollect dc;
  {
    auto runTopology = [&](const Geometry& g, uint64_t maxLeaves, bool& aborted, uint64_t& leaves) {
      DensityBuilder db{g, delta, opt.tileTolerance, maxLeaves};
      ProgPtr prog = opacity;
      if (g.o[0] != geo.o[0] || g.o[1] != geo.o[1] || g.o[2] != geo.o[2]) {
        std::unordered_map<field::NodeId, field::NodeId> memo;  // another lattice, another frame
        prog = compileIn(g, memo, supportOpacity);
      }
      DensityCollect c;
      if (inParts && &g == &geo) {
        // A part: every part runs the serial top and deals the bricks alike
        // (part_plan.h), then runs its own bricks and their halo.
        c = db.top(prog);
        out.part = planParts(c, g, opt.partIndex, opt.partCount);
        if (!opt.partPlanPath.empty()) writePartPlan(out.part, opt.partPlanPath);
        db.runTasks(c, &out.part);
      } else {
        c = db.run(prog);
      }
      aborted = db.aborted.load();
      leaves = db.leafCount.load();
      return c;
    };
    uint64_t maxLeaves = uint64_t(double(limit) / perLeaf);
    const double res = extent / h;
    // A resolution that fits (verified by running the topology), searched down from
    // `start`, shrinking by at least 30% a step; "" when none is found.
    auto findFit = [&](double start, double est) {
      std::string suggestion;
      double r = start;
      for (int iter = 0; iter < 24 && suggestion.empty() && suggestResolution; ++iter) {
        r = std::floor(r * std::min(0.7, 0.9 * std::cbrt(double(limit) / est)));
        if (r < 1) break;
        Geometry g2 = geometryFor(extent / r);
        bool ab2 = false;
        uint64_t l2 = 0;
        dc = runTopology(g2, maxLeaves, ab2, l2);
        est = std::max(double(l2) * perLeaf, 1.0);
        if (!ab2)
          suggestion = "--res " + std::to_string(int(r)) + " (voxel size " +
                       fmtDouble(extent / r) + ", about " + fmtBytes(est) + ")";
      }
      return suggestion;
    };
    // Step 2a, for a fine lattice: two coarse passes (--res 128 and 256) measure how the
    // leaf count grows, and extrapolate it with an exponent clamped to [1, 2] (a curve
    // grows as res, a surface as res^2, a volume as res^3: a lower bound for all but
    // sub-voxel points). When even that is over the limit, refuse now, before the fine
    // pass would spend minutes reaching the limit.
    // (A part's limit is its own: no extrapolation of the whole.)
    constexpr double kCoarse = 256;
    if (!empty && res > 4 * kCoarse && !inParts) {
      bool ab1 = false, ab2 = false;
      uint64_t l1 = 0, l2 = 0;
      runTopology(geometryFor(extent / (kCoarse / 2)), maxLeaves, ab1, l1);
      runTopology(geometryFor(extent / kCoarse), maxLeaves, ab2, l2);
      double k = l1 > 0 && l2 > 0 ? std::log2(double(l2) / double(l1)) : 1;
      k = std::clamp(k, 1.0, 2.0);
      double lower = double(std::max<uint64_t>(l2, 1)) * std::pow(res / kCoarse, k) * perLeaf;
      if (lower > double(limit)) {
        double start = kCoarse * std::pow(double(limit) / (double(std::max<uint64_t>(l2, 1)) * perLeaf), 1 / k);
        std::string suggestion = findFit(std::max(start / 0.7, 1.0), double(limit));
        throw MemoryLimitError(
            "voxelising at voxel size " + fmtDouble(h) + " (--res " + fmtDouble(std::round(res)) +
            ") needs at least " + fmtBytes(lower) + " (extrapolated from passes at --res 128 and 256), over the memory limit of " +
            fmtBytes(double(limit)) + " (--max-memory)" +
            (suggestion.empty() ? std::string() : "; a resolution that fits: " + suggestion));
      }
    }
    bool aborted = false;
    uint64_t leaves = 0;
    if (opt.progress) opt.progress("topology", 0.0);
    if (!empty) dc = runTopology(geo, maxLeaves, aborted, leaves);
    if (opt.progress) opt.progress("topology", 1.0);
    st.estimatedBytes = uint64_t(double(leaves) * perLeaf);
    if (aborted) {
      // `est` is only a lower bound while the recursion aborts: findFit shrinks by 30%+.
      std::string suggestion = inParts ? std::string() : findFit(res, double(leaves) * perLeaf);
      throw MemoryLimitError("voxelising at voxel size " + fmtDouble(h) + " needs more than " +
                          fmtBytes(double(leaves) * perLeaf) + ", over the memory limit of " +
                          fmtBytes(double(limit)) + " (--max-memory)" +
                          (suggestion.empty() ? std::string() : "; a resolution that fits: " + suggestion));
    }
  }
  st.intervalEvaluations += dc.intervals;

  // Step 3: density values.
  const double frameOrigin[3] = {geo.origin(0), geo.origin(1), geo.origin(2)};
  NanTracker nans(frameOrigin);
  DensityValues dv = fillDensity(dc, geo, delta, nans, opt);
  st.intervalEvaluations += dv.intervals;
  const FloatTree::Ptr& density = dv.tree;
  const uint64_t densityEvals = dv.evaluations;

  // Step 4: the grids, attributes on the dilated support (a part's: on its bricks).
  if (inParts) {
    out.part.index = opt.partIndex;  // (an empty scene ran no topology)
    out.part.count = opt.partCount;
  }
  AssembledGrids assembled =
      assembleGrids(plans, density, densityEvals, geo, nans, opt, out.part,
                    uint64_t(double(limit) / perLeaf));
  openvdb::GridPtrVec& grids = assembled.grids;
  const std::vector<GridStats>& gstats = assembled.stats;
  st.intervalEvaluations += assembled.intervals;
  st.warnings = assembled.warnings;

  // Non-finite values.
  st.nonFinite = nans.reports();
  for (auto& r : st.nonFinite)
    r.replacement = "NaN written as 0, +inf as 3.40282e+38 (FLT_MAX), -inf as -3.40282e+38";
  if (!st.nonFinite.empty() && !opt.allowNonFinite) {
    std::ostringstream m;
    m << "non-finite values (NaN or infinity) produced by the scene's expressions:";
    for (auto& r : st.nonFinite)
      m << "\n  field '" << r.field << "': " << r.count << " value(s), e.g. at (" << r.x << ", "
        << r.y << ", " << r.z << "); they would be written as: " << r.replacement;
    m << "\n  (fix the expression, or pass --allow-nonfinite to write the replacements)";
    throw VoxelizeError(m.str());
  }

  st.grids = gstats;
  for (auto& g : gstats) {
    st.activeVoxels += g.activeVoxels;
    st.activeTiles += g.activeTiles;
    st.memoryBytes += g.memoryBytes;
    st.fieldEvaluations += g.evaluations;
  }
  if (std::none_of(gstats.begin(), gstats.end(), [](const GridStats& g) { return g.name == fileio::kDensityGrid; }))
    st.fieldEvaluations += densityEvals;
  uint64_t densityActive = density->activeVoxelCount();
  st.evaluationsPerActiveVoxel = st.activeVoxels ? double(st.fieldEvaluations) / double(st.activeVoxels) : 0;
  st.densityEvaluationsPerActiveVoxel = densityActive ? double(densityEvals) / double(densityActive) : 0;
  st.voxelSize = geo.h;
  st.resolution = int(std::lround(extent / geo.h));
  for (int d = 0; d < 3; ++d) {
    st.boundsMin[d] = lo[d], st.boundsMax[d] = hi[d];
    st.indexMin[d] = geo.imin[d], st.indexMax[d] = geo.imax[d];
    st.localOrigin[d] = geo.origin(d);
  }
  if (inParts) {
    // The part's metadata (grid_contract.h); its grids store full floats.
    out.partMeta.insertMeta(fileio::kMetaPartKey, openvdb::StringMetadata(partKey(scene, opt)));
    out.partMeta.insertMeta(fileio::kMetaPartIndex, openvdb::Int32Metadata(opt.partIndex));
    out.partMeta.insertMeta(fileio::kMetaPartCount, openvdb::Int32Metadata(opt.partCount));
    out.partMeta.insertMeta(fileio::kMetaPartBricks,
                            openvdb::Int64Metadata(int64_t(out.part.bricks.size())));
    out.partMeta.insertMeta(fileio::kMetaPartOwnBricks,
                            openvdb::Int64Metadata(int64_t(out.part.own.size())));
    out.partMeta.insertMeta(fileio::kMetaPartHalf, openvdb::BoolMetadata(opt.half));
    for (size_t i = 0; i < grids.size(); ++i) {
      grids[i]->setSaveFloatAsHalf(false);
      grids[i]->insertMeta(fileio::kMetaPartGridIndex, openvdb::Int32Metadata(int32_t(i)));
    }
  }
  out.grids = std::move(grids);
  out.plans = std::move(plans);
  out.density = assembled.density ? assembled.density : density;
  out.opacity = opacity;
  out.geo = geo;
  out.delta = delta;
  for (int d = 0; d < 3; ++d) out.lo[d] = lo[d], out.hi[d] = hi[d];
  out.extent = extent;
  out.empty = empty;
  st.seconds = steadySeconds() - out.startSeconds;
  return out;
}

Stats writeGrids(BuiltGrids& b, const field::Scene& scene, const Options& opt,
                 const std::string& outPath, const openvdb::MetaMap& extraMeta,
                 openvdb::MetaMap* metaOut) {
  // Step 5: metadata, then the file.
  openvdb::MetaMap meta = fileMetadata(scene, b.delta, b.stats.resolution, b.geo.h, b.lo, b.hi);
  for (const openvdb::MetaMap* m : {static_cast<const openvdb::MetaMap*>(&b.partMeta), &extraMeta})
    for (auto it = m->beginMeta(); it != m->endMeta(); ++it) meta.insertMeta(it->first, *it->second);
  // The file's axes: the scene's up onto +Z (Blender's), unless kept. Composed into the
  // transforms only now: every step before (the tolerance's measurement included) works
  // in the scene's axes.
  const double up[3] = {scene.camera.up.x, scene.camera.up.y, scene.camera.up.z};
  const fileio::SceneAxes axes = opt.sceneAxes ? fileio::SceneAxes() : fileio::sceneAxesForUp(up);
  fileio::applySceneAxes(b.grids, axes);
  fileio::writeSceneAxes(meta, axes);
  meta.insertMeta(fileio::kMetaView, openvdb::StringMetadata(viewDescription(scene, axes)));
  stampGrids(b.grids, meta);
  if (metaOut) *metaOut = meta;
  if (!opt.skipWrite) {
    try {
      fileio::writeGridFileAtomically(b.grids, meta, outPath);  // .vdb, or .nvdb by the name
    } catch (const std::runtime_error& e) {
      throw VoxelizeError(e.what());
    }
  }
  Stats st = b.stats;
  st.axes = axes.describe();
  st.seconds = steadySeconds() - b.startSeconds;
  return st;
}

Stats voxelizeScene(const field::Scene& scene, const Options& opt, const std::string& outPath) {
  BuiltGrids b = buildGrids(scene, opt, outPath);
  return writeGrids(b, scene, opt, outPath);
}

}  // namespace voxel
