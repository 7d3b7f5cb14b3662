// Voxelising in parts and merging them (voxel/voxelize_parts.h): the part as bytes, the
// checks of a set of parts, the merge of their nodes, the apron on the whole grids.
#include "voxel/voxelize_parts.h"

#include "attribute_apron.h"
#include "brick_copy.h"
#include "build.h"
#include "grid_assembly.h"
#include "reporting.h"

#include "fileio/grid_contract.h"
#include "fileio/grid_file_write.h"
#include "fileio/vdb_read.h"

#include <openvdb/io/Stream.h>

#include <algorithm>
#include <chrono>
#include <sstream>

namespace voxel {

namespace {

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct LoadedPart {
  std::string label;  // "'a.vdb'" or "rank 3"
  openvdb::GridPtrVec grids;
  openvdb::MetaMap meta;
  int index = 0, count = 0;
};

std::string metaText(const openvdb::MetaMap& m, const char* key) {
  openvdb::Metadata::ConstPtr v = m[key];
  return v ? v->str() : std::string("(none)");
}

// The keys a part adds, removed from the merged file and its grids.
const char* const kPartKeys[] = {fileio::kMetaPartKey, fileio::kMetaPartIndex,
                                 fileio::kMetaPartCount, fileio::kMetaPartBricks,
                                 fileio::kMetaPartOwnBricks, fileio::kMetaPartHalf,
                                 fileio::kMetaPartGridIndex};

// The grids in the order the part wrote them (OpenVDB's reader sorts them by name).
void fileOrder(LoadedPart& p) {
  auto place = [&](const openvdb::GridBase::Ptr& g) {
    auto m = g->getMetadata<openvdb::Int32Metadata>(fileio::kMetaPartGridIndex);
    if (!m) throw VoxelizeError(p.label + ": grid '" + g->getName() + "' has no " +
                                fileio::kMetaPartGridIndex + " (not written by voxelize --brick)");
    return m->value();
  };
  for (auto& g : p.grids) place(g);
  std::stable_sort(p.grids.begin(), p.grids.end(),
                   [&](const openvdb::GridBase::Ptr& a, const openvdb::GridBase::Ptr& b) {
                     return place(a) < place(b);
                   });
}

void checkParts(std::vector<LoadedPart>& parts) {
  if (parts.empty()) throw VoxelizeError("no parts to merge");
  for (LoadedPart& p : parts) {
    auto idx = p.meta.getMetadata<openvdb::Int32Metadata>(fileio::kMetaPartIndex);
    auto cnt = p.meta.getMetadata<openvdb::Int32Metadata>(fileio::kMetaPartCount);
    if (!idx || !cnt || !p.meta[fileio::kMetaPartKey])
      throw VoxelizeError(p.label + " is not a part written by voxelize --brick (no " +
                          fileio::kMetaPartKey + " metadata)");
    p.index = idx->value();
    p.count = cnt->value();
    fileOrder(p);
    if (p.count < 1 || p.index < 0 || p.index >= p.count)
      throw VoxelizeError(p.label + " has a bad part number " + std::to_string(p.index) + "/" +
                          std::to_string(p.count));
  }
  const LoadedPart& a = parts[0];
  for (const LoadedPart& p : parts) {
    // The differences people make, named; then anything else the key covers.
    for (const char* key : {fileio::kMetaScene, fileio::kMetaParams, fileio::kMetaResolution,
                            fileio::kMetaVoxelSize, fileio::kMetaBoundsMin, fileio::kMetaBoundsMax}) {
      const std::string va = metaText(a.meta, key), vp = metaText(p.meta, key);
      if (va != vp)
        throw VoxelizeError(p.label + " is a part of another voxelisation than " + a.label +
                            ": " + key + " " + vp + " against " + va);
    }
    if (p.count != a.count)
      throw VoxelizeError(p.label + " is part " + std::to_string(p.index) + "/" +
                          std::to_string(p.count) + ", " + a.label + " part " +
                          std::to_string(a.index) + "/" + std::to_string(a.count) +
                          ": parts of different splits (--brick i/N with another N)");
    if (metaText(p.meta, fileio::kMetaPartKey) != metaText(a.meta, fileio::kMetaPartKey))
      throw VoxelizeError(p.label + " is a part of another voxelisation than " + a.label +
                          ": the scene's text, its params or the options (fields, --half, "
                          "--scene-axes, ...) differ (" + fileio::kMetaPartKey + " " +
                          metaText(p.meta, fileio::kMetaPartKey) + " against " +
                          metaText(a.meta, fileio::kMetaPartKey) + ")");
    if (p.grids.size() != a.grids.size())
      throw VoxelizeError(p.label + " holds " + std::to_string(p.grids.size()) + " grids, " +
                          a.label + " " + std::to_string(a.grids.size()));
    for (size_t g = 0; g < p.grids.size(); ++g)
      if (p.grids[g]->getName() != a.grids[g]->getName() ||
          p.grids[g]->type() != a.grids[g]->type())
        throw VoxelizeError(p.label + "'s grid " + std::to_string(g) + " is '" +
                            p.grids[g]->getName() + "' (" + p.grids[g]->type() + "), " +
                            a.label + "'s '" + a.grids[g]->getName() + "' (" +
                            a.grids[g]->type() + ")");
  }
  std::vector<const LoadedPart*> byIndex(size_t(a.count), nullptr);
  for (const LoadedPart& p : parts) {
    if (byIndex[size_t(p.index)])
      throw VoxelizeError(p.label + " and " + byIndex[size_t(p.index)]->label + " are both part " +
                          std::to_string(p.index) + "/" + std::to_string(p.count));
    byIndex[size_t(p.index)] = &p;
  }
  std::string missing, given;
  for (int i = 0; i < a.count; ++i)
    if (!byIndex[size_t(i)]) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    else given += (given.empty() ? "" : ", ") + byIndex[size_t(i)]->label + " (" + std::to_string(i) + ")";
  if (!missing.empty())
    throw VoxelizeError("part(s) " + missing + " of " + std::to_string(a.count) +
                        " missing; given: " + given);
  std::sort(parts.begin(), parts.end(),
            [](const LoadedPart& x, const LoadedPart& y) { return x.index < y.index; });
}

template <class GridT>
typename GridT::Ptr asGrid(const openvdb::GridBase::Ptr& g, const std::string& label) {
  auto t = openvdb::GridBase::grid<GridT>(g);
  if (!t)
    throw VoxelizeError(label + ": grid '" + g->getName() + "' has type " + g->type() +
                        ", not one voxelize writes");
  return t;
}

template <class GridT>
void mergeInto(const openvdb::GridBase::Ptr& base, const std::vector<LoadedPart>& parts, size_t g) {
  auto dst = asGrid<GridT>(base, parts[0].label);
  for (size_t p = 1; p < parts.size(); ++p)
    copyBricks(asGrid<GridT>(parts[p].grids[g], parts[p].label)->constTree(), dst->tree(),
               [](const Coord&) { return true; });
}

MergeStats mergeLoaded(std::vector<LoadedPart>& parts, const std::string& outPath) {
  const double start = steadySeconds();
  checkParts(parts);
  MergeStats ms;
  ms.parts = parts.size();
  if (auto b = parts[0].meta.getMetadata<openvdb::Int64Metadata>(fileio::kMetaPartBricks))
    ms.bricks = size_t(b->value());
  openvdb::GridPtrVec grids = parts[0].grids;
  openvdb::FloatGrid::Ptr density;
  for (size_t g = 0; g < grids.size(); ++g) {
    if (grids[g]->isType<openvdb::FloatGrid>()) mergeInto<openvdb::FloatGrid>(grids[g], parts, g);
    else mergeInto<openvdb::Vec3SGrid>(grids[g], parts, g);
    const std::string& name = grids[g]->getName();
    if (name == fileio::kDensityGrid || name == fileio::kPartDensityGrid)
      density = asGrid<openvdb::FloatGrid>(grids[g], parts[0].label);
  }
  if (!density) throw VoxelizeError(parts[0].label + " holds no density grid");
  // The apron, on the whole grids (voxelizer.cpp step 4b).
  for (auto& g : grids) {
    if (g == density) continue;
    if (metaText(*g, fileio::kMetaAttributeApron) != fileio::kApronExtrapolated) continue;
    if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(g)) extrapolateApron(f->tree(), density->constTree());
    else extrapolateApron(asGrid<openvdb::Vec3SGrid>(g, parts[0].label)->tree(), density->constTree());
  }
  grids.erase(std::remove_if(grids.begin(), grids.end(),
                             [](const openvdb::GridBase::Ptr& g) {
                               return g->getName() == fileio::kPartDensityGrid;
                             }),
              grids.end());
  openvdb::MetaMap meta = parts[0].meta;
  const bool half = meta.metaValue<bool>(fileio::kMetaPartHalf);
  for (const char* key : kPartKeys) meta.removeMeta(key);
  for (auto& g : grids) {
    for (const char* key : kPartKeys) g->removeMeta(key);
    for (const char* key : {openvdb::GridBase::META_FILE_BBOX_MIN, openvdb::GridBase::META_FILE_BBOX_MAX,
                            openvdb::GridBase::META_FILE_MEM_BYTES, openvdb::GridBase::META_FILE_VOXEL_COUNT,
                            openvdb::GridBase::META_FILE_COMPRESSION, openvdb::GridBase::META_FILE_DELAYED_LOAD})
      g->removeMeta(key);
    g->setSaveFloatAsHalf(half);
    GridStats gs;
    gs.name = g->getName();
    gs.type = g->isType<openvdb::FloatGrid>() ? "float" : "vec3s";
    countGrid(*g, gs);
    ms.grids.push_back(gs);
  }
  try {
    fileio::writeGridFileAtomically(grids, meta, outPath);
  } catch (const std::runtime_error& e) {
    throw VoxelizeError(e.what());
  }
  ms.seconds = steadySeconds() - start;
  return ms;
}

}  // namespace

PartSpec parsePartSpec(const std::string& text, const std::string& option) {
  const auto bad = [&](const std::string& why) {
    return VoxelizeError(option + ": '" + text + "' " + why);
  };
  const size_t slash = text.find('/');
  const auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 7 || s.find_first_not_of("0123456789") != std::string::npos)
      throw bad("is not i/N (part i of N, 0 <= i < N, e.g. 0/4)");
    return std::stoi(s);
  };
  if (slash == std::string::npos) throw bad("is not i/N (part i of N, 0 <= i < N, e.g. 0/4)");
  PartSpec p;
  p.index = number(text.substr(0, slash));
  p.count = number(text.substr(slash + 1));
  if (p.count < 1) throw bad("has N = 0: there must be at least one part");
  if (p.count > 1000000) throw bad("has more than 1000000 parts");
  if (p.index >= p.count)
    throw bad("is out of range: parts are numbered 0 to " + std::to_string(p.count - 1));
  return p;
}

std::string voxelizePartToBytes(const field::Scene& scene, const Options& options, Stats* stats) {
  if (options.partCount <= 0) throw VoxelizeError("voxelizePartToBytes needs a part count");
  Options opt = options;
  opt.skipWrite = true;
  BuiltGrids b = buildGrids(scene, opt, std::string());
  openvdb::MetaMap meta;
  Stats st = writeGrids(b, scene, opt, std::string(), openvdb::MetaMap(), &meta);
  if (stats) *stats = st;
  std::ostringstream os(std::ios::binary);
  openvdb::io::Stream(os).write(b.grids, meta);
  return os.str();
}

MergeStats mergePartFiles(const std::vector<std::string>& paths, const std::string& outPath) {
  std::vector<LoadedPart> parts;
  for (const std::string& path : paths) {
    fileio::VdbContents c;
    try {
      c = fileio::readVdbFile(path);
    } catch (const std::runtime_error& e) {
      throw VoxelizeError(e.what());
    }
    LoadedPart p;
    p.label = "'" + path + "'";
    p.grids = *c.grids;
    if (c.metadata) p.meta = *c.metadata;
    parts.push_back(std::move(p));
  }
  return mergeLoaded(parts, outPath);
}

MergeStats mergePartBytes(const std::vector<std::string>& bytes,
                          const std::vector<std::string>& labels, const std::string& outPath) {
  openvdb::initialize();
  std::vector<LoadedPart> parts;
  for (size_t i = 0; i < bytes.size(); ++i) {
    LoadedPart p;
    p.label = i < labels.size() ? labels[i] : "part " + std::to_string(i);
    try {
      std::istringstream is(bytes[i], std::ios::binary);
      openvdb::io::Stream strm(is);
      p.grids = *strm.getGrids();
      if (auto m = strm.getMetadata()) p.meta = *m;
    } catch (const std::exception& e) {
      throw VoxelizeError(p.label + ": cannot read its part: " + e.what());
    }
    parts.push_back(std::move(p));
  }
  return mergeLoaded(parts, outPath);
}

void checkMergeOutput(const field::Scene& scene, const std::string& outPath) {
  checkOutputPath(scene, Options(), outPath);
}

std::string formatMergeSummary(const MergeStats& s) {
  std::ostringstream o;
  o << "merged " << s.parts << " part(s), " << s.bricks << " brick(s), in " << fmtDouble(s.seconds)
    << " s\n";
  for (const GridStats& g : s.grids)
    o << "  " << g.name << " (" << g.type << "): " << g.activeVoxels << " active voxels, "
      << g.activeTiles << " tiles, " << g.leaves << " leaves, " << fmtBytes(double(g.memoryBytes))
      << "\n";
  return o.str();
}

}  // namespace voxel
