#include "vdbtools/info.h"

#include "fileio/grid_select.h"
#include "fileio/vdb_read.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Statistics.h>

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace vdbtools {

namespace {

std::string jsonEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
      continue;
    }
    o += c;
  }
  return o;
}

struct GridFacts {
  std::string name, label, type, cls, note;
  std::string mapType;        // OpenVDB's map type name (UniformScaleTranslateMap, ...)
  bool linear = true;
  openvdb::Mat4d indexToWorld;  // linear maps: world = (i, j, k, 1) * M (row vectors)
  openvdb::BBoxd worldBox;      // the active voxels' extents in world space
  openvdb::Vec3d voxel;
  bool cubic = true;
  openvdb::Index64 activeVoxels = 0, tiles = 0, leaves = 0, memory = 0;
  bool hasRange = false;
  double lo = 0, hi = 0;
  openvdb::Index64 nonFinite = 0;
  openvdb::CoordBBox bbox;
  std::vector<std::pair<std::string, std::string>> meta;
};

// Value range (of `measure(value)`) and non-finite count over the active values.
template <class GridT, class Measure>
void rangeStats(const GridT& g, GridFacts& f, Measure measure) {
  bool first = true;
  for (auto it = g.cbeginValueOn(); it; ++it) {
    double v = measure(*it);
    if (!std::isfinite(v)) {
      ++f.nonFinite;
      continue;
    }
    if (first || v < f.lo) f.lo = v;
    if (first || v > f.hi) f.hi = v;
    first = false;
  }
  f.hasRange = !first;
}
template <class GridT>
void scalarStats(const GridT& g, GridFacts& f) {
  rangeStats(g, f, [](const typename GridT::ValueType& v) { return static_cast<double>(v); });
}
void vecStats(const openvdb::Vec3SGrid& g, GridFacts& f) {
  rangeStats(g, f, [](const openvdb::Vec3s& v) { return static_cast<double>(v.length()); });
}

}  // namespace

std::string describeVdb(const std::string& path, bool json) {
  fileio::VdbContents contents = fileio::readVdbFile(path);
  openvdb::GridPtrVecPtr grids = contents.grids;
  openvdb::MetaMap::Ptr fileMeta = contents.metadata;
  std::vector<GridFacts> facts;
  for (size_t gi = 0; gi < grids->size(); ++gi) {
    const openvdb::GridBase::Ptr& g = (*grids)[gi];
    GridFacts f;
    f.name = g->getName();
    f.label = fileio::gridLabel(*grids, gi);
    f.type = g->valueType();
    f.cls = openvdb::GridBase::gridClassToString(g->getGridClass());
    f.voxel = g->transform().voxelSize();
    f.cubic = g->transform().hasUniformScale();
    f.mapType = g->transform().mapType();
    f.linear = g->transform().isLinear();
    if (f.linear) f.indexToWorld = g->transform().baseMap()->getAffineMap()->getMat4();
    f.activeVoxels = g->activeVoxelCount();
    // The memory of the loaded tree: the file is delay-loaded, and memUsage counts only
    // the leaf buffers in core (2-9x too low on half-float and old-format files).
    g->baseTree().readNonresidentBuffers();
    f.memory = g->memUsage();
    f.bbox = g->evalActiveVoxelBoundingBox();
    if (!f.bbox.empty()) {
      openvdb::BBoxd ib(f.bbox.min().asVec3d() - 0.5, f.bbox.max().asVec3d() + 0.5);
      f.worldBox = g->transform().indexToWorld(ib);
    }
    for (auto it = g->beginMeta(); it != g->endMeta(); ++it)
      f.meta.push_back({it->first, it->second->str()});
    if (f.type.find("ptdata") != std::string::npos) f.note = "points grid (no voxel data)";
    if (auto fg = openvdb::GridBase::grid<openvdb::FloatGrid>(g)) {
      f.leaves = fg->tree().leafCount();
      f.tiles = fg->tree().activeTileCount();
      scalarStats(*fg, f);
    } else if (auto dg = openvdb::GridBase::grid<openvdb::DoubleGrid>(g)) {
      f.leaves = dg->tree().leafCount();
      f.tiles = dg->tree().activeTileCount();
      scalarStats(*dg, f);
    } else if (auto ig = openvdb::GridBase::grid<openvdb::Int32Grid>(g)) {
      f.leaves = ig->tree().leafCount();
      f.tiles = ig->tree().activeTileCount();
      scalarStats(*ig, f);
    } else if (auto vg = openvdb::GridBase::grid<openvdb::Vec3SGrid>(g)) {
      f.leaves = vg->tree().leafCount();
      f.tiles = vg->tree().activeTileCount();
      vecStats(*vg, f);
    } else if (f.note.empty()) {
      f.note = "unsupported value type (not inspected)";
    }
    if (f.activeVoxels == 0 && f.note.empty()) f.note = "empty grid";
    if (f.nonFinite) f.note += (f.note.empty() ? "" : "; ") + std::to_string(f.nonFinite) + " non-finite values";
    facts.push_back(f);
  }
  std::ostringstream o;
  o << std::setprecision(6);
  if (json) {
    o << "{\n  \"file\": \"" << jsonEscape(path) << "\",\n  \"file_version\": "
      << contents.fileVersion << ",\n  \"library_version\": \"" << contents.libraryVersion
      << "\",\n  \"metadata\": {";
    bool firstMeta = true;
    if (fileMeta)
      for (auto it = fileMeta->beginMeta(); it != fileMeta->endMeta(); ++it) {
        o << (firstMeta ? "\n" : ",\n") << "    \"" << jsonEscape(it->first) << "\": \""
          << jsonEscape(it->second->str()) << "\"";
        firstMeta = false;
      }
    o << (firstMeta ? "" : "\n  ") << "},\n  \"grids\": [";
    for (size_t i = 0; i < facts.size(); ++i) {
      const GridFacts& f = facts[i];
      o << (i ? ",\n" : "\n") << "    {\"name\": \"" << jsonEscape(f.name)
        << "\", \"selector\": \"" << jsonEscape(f.label) << "\", \"type\": \""
        << f.type << "\", \"class\": \"" << f.cls << "\", \"voxel_size\": [" << f.voxel[0]
        << ", " << f.voxel[1] << ", " << f.voxel[2] << "], \"cubic\": "
        << (f.cubic ? "true" : "false") << ", \"active_voxels\": " << f.activeVoxels
        << ", \"active_tiles\": " << f.tiles << ", \"leaves\": " << f.leaves
        << ", \"memory_bytes\": " << f.memory << ", \"non_finite\": " << f.nonFinite;
      if (f.hasRange) o << ", \"min\": " << f.lo << ", \"max\": " << f.hi;
      if (!f.bbox.empty())
        o << ", \"index_bbox\": [[" << f.bbox.min().x() << ", " << f.bbox.min().y() << ", "
          << f.bbox.min().z() << "], [" << f.bbox.max().x() << ", " << f.bbox.max().y() << ", "
          << f.bbox.max().z() << "]]";
      if (!f.bbox.empty())
        o << ", \"world_bbox\": [[" << f.worldBox.min().x() << ", " << f.worldBox.min().y() << ", "
          << f.worldBox.min().z() << "], [" << f.worldBox.max().x() << ", "
          << f.worldBox.max().y() << ", " << f.worldBox.max().z() << "]]";
      o << ", \"transform\": {\"map\": \"" << f.mapType << "\"";
      if (f.linear) {
        o << ", \"index_to_world\": [";
        for (int r = 0; r < 4; ++r)
          o << (r ? ", " : "") << "[" << f.indexToWorld(r, 0) << ", " << f.indexToWorld(r, 1)
            << ", " << f.indexToWorld(r, 2) << ", " << f.indexToWorld(r, 3) << "]";
        o << "]";
      }
      o << "}";
      if (!f.note.empty()) o << ", \"note\": \"" << jsonEscape(f.note) << "\"";
      o << ", \"metadata\": {";
      for (size_t k = 0; k < f.meta.size(); ++k)
        o << (k ? ", " : "") << "\"" << jsonEscape(f.meta[k].first) << "\": \""
          << jsonEscape(f.meta[k].second) << "\"";
      o << "}}";
    }
    o << "\n  ]\n}\n";
    return o.str();
  }
  o << path << ": " << facts.size() << " grid(s), file format " << contents.fileVersion
    << ", written by OpenVDB " << contents.libraryVersion << "\n";
  for (const GridFacts& f : facts) {
    o << "  " << f.label << "  " << f.type << "  " << f.cls << "\n";
    o << "    voxel size " << f.voxel[0] << " x " << f.voxel[1] << " x " << f.voxel[2]
      << (f.cubic ? "" : "  (non-cubic)") << "\n";
    o << "    active voxels " << f.activeVoxels << ", tiles " << f.tiles << ", leaves "
      << f.leaves << ", memory " << f.memory / 1024.0 / 1024.0 << " MiB\n";
    if (!f.bbox.empty()) {
      o << "    index bbox " << f.bbox.min() << " - " << f.bbox.max() << "\n";
      o << "    world bounds " << f.worldBox.min() << " - " << f.worldBox.max()
        << " (active voxels' extents)\n";
    }
    o << "    transform " << f.mapType;
    if (f.linear) {
      // Shown as the column-vector matrix world = A * (i, j, k) + t (OpenVDB stores
      // its transpose, for row vectors).
      const openvdb::Mat4d& m = f.indexToWorld;
      o << ": world = A index + t, A = [";
      for (int r = 0; r < 3; ++r)
        o << (r ? "; " : "") << m(0, r) << " " << m(1, r) << " " << m(2, r);
      o << "], t = (" << m(3, 0) << ", " << m(3, 1) << ", " << m(3, 2) << ")";
    }
    o << "\n";
    if (f.hasRange) o << "    value range [" << f.lo << ", " << f.hi << "]\n";
    if (!f.note.empty()) o << "    note: " << f.note << "\n";
    for (const auto& m : f.meta) {
      if (m.first.rfind("file_", 0) == 0) continue;  // OpenVDB's own bookkeeping
      o << "    " << m.first << " = " << m.second << "\n";
    }
  }
  if (fileMeta && fileMeta->metaCount()) {
    o << "  file metadata:\n";
    for (auto it = fileMeta->beginMeta(); it != fileMeta->endMeta(); ++it)
      o << "    " << it->first << " = " << it->second->str() << "\n";
  }
  return o.str();
}

}  // namespace vdbtools
