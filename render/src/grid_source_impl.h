// GridSource's state (private to librender's grid_*.cpp files; OpenVDB types): the
// grids the file provides under the grid contract's names (fileio/grid_contract.h),
// what their metadata says (ours or third-party, Delta, level set), the block tables
// and the empty-space skipping built over them, and the opacity mapping of a sample.
#pragma once
#include "fileio/grid_contract.h"
#include "fileio/vdb_checks.h"
#include "grid_block_ranges.h"
#include "grid_block_table.h"
#include "render/grid_source.h"
#include "tree_dda.h"

#include <openvdb/openvdb.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace render {

// Float attribute grids the shading reads (the block arrays in the same order).
constexpr int kNumAttr = fileio::kNumShadingGrids;
static_assert(fileio::kNumViewGrids == field::kNumRayClasses,
              "one view grid per class of rays");

struct GridSource::Impl {
  std::string path;
  openvdb::FloatGrid::Ptr density;  // or the level set
  openvdb::Vec3SGrid::Ptr color;
  openvdb::FloatGrid::Ptr attr[kNumAttr];  // fileio::kShadingGrids, in order
  openvdb::FloatGrid::Ptr views[field::kNumRayClasses];  // per ray class, when present
  openvdb::FloatGrid::Ptr geometry;
  bool levelSet = false;
  bool ours = false;
  bool fallbackGeometry = false;
  double delta = 1;          // the sampling distance opacity is defined for
  double extinction = 1;     // third-party: absorb + scatter
  float albedo = 1;          // third-party: scatter / (absorb + scatter)
  double voxel = 1;
  Aabb box;
  dvec3 origin{0, 0, 0};  // of the samplers' local frame
  std::vector<GridInfo> infos;
  GridProvenance provenance;          // our files: the scene and params voxelised
  bool axesRecorded = false;          // our files: the axes are in the metadata
  dvec3 sceneUp{0, 1, 0};             // then the scene's up axis (after the undo)
  std::string creator;                // the file's (else the density grid's) creator
  bool strict = false;                // non-finite values refused, not read as 0
  std::vector<std::string> warnings;  // for the CLI: non-finite values read as 0
  const FieldSource* fallback = nullptr;
  std::unique_ptr<TreeDda> dda;  // empty-space skipping (linear transforms)
  // Dense block tables (nullptr or empty: the accessors serve).
  std::unique_ptr<FloatTable> densityTable, geometryTable, attrTable[kNumAttr];
  std::unique_ptr<FloatTable> viewTable[field::kNumRayClasses];
  std::unique_ptr<BlockTable<openvdb::Vec3STree>> colorTable;
  // Value ranges per 8^3 block of the density and view grids (fog with a cell lattice).
  std::unique_ptr<BlockRanges> densityRanges, viewRanges[field::kNumRayClasses];

  // What one Delta step of a sampled density does: sigma * Delta in our files (the grid
  // contract's mapping), (absorb + scatter) * density per voxel in third-party fog.
  float tauScale() const { return float(ours ? delta : extinction); }
  // Optical depth per Delta from a sampled density (or distance, for level sets).
  float tauOf(float v) const {
    if (levelSet) return v < 0.f ? INFINITY : 0.f;
    return fileio::densityToTau(v, tauScale());
  }
  // Whether a voxel can make a sample visible: any non-zero opacity (the same as
  // opacityOf(v) > 0, without its exp), and for level sets the whole band.
  bool visible(float v) const { return levelSet || tauOf(v) > 0.f; }
  // Opacity from a sampled density (or distance, for level sets).
  float opacityOf(float v) const {
    if (levelSet) return v < 0.f ? 1.f : 0.f;
    return fileio::densityToOpacityF(v, tauScale());
  }
};

// grid_metadata.cpp: what a file's grids and metadata mean under the grid contract.
// Name, type, class and voxel size of every grid (active voxels counted later).
std::vector<GridInfo> describeGrids(const openvdb::GridPtrVec& grids);
// The grid to render: `gridName`, else `density`, else the first float grid. Throws
// std::runtime_error naming the file and listing its grids.
openvdb::FloatGrid::Ptr chooseDensityGrid(const openvdb::GridPtrVec& grids,
                                          const std::string& gridName, const std::string& path);
// With m.density, m.levelSet and m.voxel set: our files (Delta in the metadata) get
// their attribute, geometry and view grids (finite-checked), third-party files the
// extinction and albedo of vdb_render's model.
void interpretGrids(GridSource::Impl& m, const openvdb::GridPtrVec& grids,
                    const openvdb::MetaMap::Ptr& fileMeta, const GridSourceOptions& opt);
// The refusal ending checkFinite's message for the grids a render reads.
inline constexpr const char* kRefuseToRender = "refusing to render it (--strict)";

// A grid the render reads, made finite: with m.strict refused at its first NaN or inf
// (checkFinite), otherwise every NaN or inf read as 0 (empty, for a density) with one
// warning in m.warnings giving the count and the first voxel.
template <class GridT>
void admitFinite(GridSource::Impl& m, GridT& grid) {
  if (m.strict) {
    fileio::checkFinite(grid, m.path, kRefuseToRender);
    return;
  }
  fileio::NonFinite nf = fileio::zeroNonFinite(grid);
  if (nf.count || nf.background) m.warnings.push_back(nf.describe(m.path, grid.getName()) + "; --strict refuses such a file");
}

// grid_sampler.cpp: a sampler of the grids for one class of rays.
std::unique_ptr<FieldSampler> makeGridSampler(const GridSource::Impl& m, RayClass cls);

}  // namespace render
