// The indirect path and third-party files: a FieldSource over OpenVDB grids. OpenVDB
// stays inside the grid_*.cpp files (and their private headers in render/src); this
// header is plain C++. The names and metadata it reads are the grid contract's
// (fileio/grid_contract.h).
//
// Files written by voxelize carry the sampling distance Delta in their metadata: the
// `density` grid holds sigma = -ln(1 - O) / Delta, so O = 1 - exp(-sigma Delta) is the
// scene's opacity again; `color` and the other float grids give the attributes. Any
// attribute the file lacks comes from a fallback (the live scene when rendering with
// --volume, else the defaults).
//
// Files written by voxelize are turned so Blender shows them upright (the scene's up
// axis onto +Z, fileio/scene_axes.h); the source undoes that, so its coordinates are
// the scene's, whichever way the file was written.
//
// Third-party fog volumes: the grid's values are densities per voxel as vdb_render
// reads them: the extinction over one voxel step is (absorb + scatter) * density, so
// O = 1 - exp(-(absorb + scatter) * density) for Delta = one voxel (the smallest voxel
// dimension for non-cubic voxels, whose transform is honoured). Level sets render as
// opaque shaded surfaces (inside = negative distance).
#pragma once
#include "render/field_source.h"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace render {

struct GridInfo {
  std::string name, type, gridClass;
  unsigned long long activeVoxels = 0;
  bool cubic = true;
  double voxelSize[3] = {0, 0, 0};
};

struct GridSourceOptions {
  std::string gridName;        // empty: `density`, else the first float grid
  double absorb = 0.1, scatter = 1.5;  // third-party fog (vdb_render's defaults)
  const FieldSource* fallback = nullptr;  // attributes the file lacks
  // The fallback sets its own geometry field: when the file has no `geometry` grid,
  // normals come from the fallback instead of the density grid's gradient.
  bool fallbackSetsGeometry = false;
  // NaN / inf values: refused (true), or read as 0 with a warning (warnings()).
  bool strict = false;
};

// What a file written by voxelize records of its origin (fileio/grid_contract.h).
struct GridProvenance {
  bool known = false;
  std::string scene;                     // the scene path as voxelize was given it
  std::map<std::string, double> params;  // every param's value
};

// What a file says about its up axis (render_policy.h's fileUpAxis decides).
struct FileAxesFacts {
  bool recorded = false;    // our files: the scene's up axis is in the metadata
  dvec3 sceneUp{0, 1, 0};   // then that axis
  std::string creator;      // the file's "creator" metadata (else the density grid's)
};

class GridSource : public FieldSource {
 public:
  // Throws std::runtime_error with the file and grid named on every problem: missing
  // or corrupt file, no such grid (the message lists the grids), a points grid, a
  // non-float density grid, NaN/inf values in the grid with options.strict (without it
  // they are read as 0 and reported by warnings()).
  GridSource(const std::string& path, const GridSourceOptions& options);
  ~GridSource() override;

  std::unique_ptr<FieldSampler> makeSampler() const override;
  // Files of scenes with effect flags hold density_primary / _secondary / _shadow
  // (what each class of rays sees; `density` is what any class sees).
  std::unique_ptr<FieldSampler> makeSampler(RayClass c) const override;
  bool hasViews() const override;
  Aabb bounds() const override;
  dvec3 origin() const override;
  double samplingDistance() const override;
  double defaultStep() const override;
  double minCellSize() const override;
  std::string describe() const override;
  RayTreeLimits rayTree() const override;  // the fallback's (the live scene's)
  std::unique_ptr<SpanWalker> makeSpanWalker() const override;
  double occupiedFraction() const override;
  // Fog grids with an affine transform (not level sets): the density's index lattice.
  bool cellLattice(CellLattice& out) const override;
  bool fillOccupancy(const dvec3& origin, const dvec3& cell, const int* n,
                     unsigned char* occ) const override;

  bool isLevelSet() const;
  bool writtenByFieldvol() const;  // has our metadata (Delta, opacity mapping)
  double voxelSize() const;        // smallest voxel dimension
  const std::vector<GridInfo>& grids() const;
  const GridProvenance& provenance() const;
  FileAxesFacts axesFacts() const;
  // One line per grid in which NaN or inf values were read as 0.
  const std::vector<std::string>& warnings() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace render
