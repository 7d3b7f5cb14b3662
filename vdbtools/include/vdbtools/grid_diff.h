// `vdbtools diff`: per-grid error statistics between two .vdb files.
//
// Grids are matched by name. Float and Vec3s grids are compared (|a - b|, for vectors
// the length of the difference) over the union of their active regions (active tiles
// count voxel by voxel; an inactive voxel reads the grid's background). Files voxelize
// wrote are compared in their scenes' axes (fileio/scene_axes.h undone). When the two
// transforms differ, B is resampled trilinearly (world space) into A's transform first
// and the statistics are over A's voxels. Grids present in only one file, grids whose
// value types differ and grids of other types are listed with a note, without numbers.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace vdbtools {

struct GridDiff {
  std::string name;
  std::string typeA, typeB;  // empty when the grid is absent from that file
  bool compared = false;     // statistics below are valid
  bool resampled = false;    // B was resampled into A's transform
  uint64_t voxels = 0;       // voxels in the union of the active regions
  uint64_t nonFinite = 0;    // voxels where |a - b| is NaN or infinite (not in the stats)
  double maxAbs = 0, mean = 0, rms = 0;
  std::string note;          // why not compared, or what was done
};

struct GridDiffReport {
  std::string fileA, fileB;
  std::vector<GridDiff> grids;  // A's order, then the grids only in B
};

// Throws std::runtime_error naming the file on unreadable input, and when `gridName`
// (non-empty: compare only that grid) is in neither file.
GridDiffReport diffVdbFiles(const std::string& fileA, const std::string& fileB,
                            const std::string& gridName = "");

// A human-readable table of the report.
std::string formatGridDiff(const GridDiffReport& report);

// Grids failing a tolerance on the RMS: compared grids with rms > tolerance or with
// non-finite differences, and grids that could not be compared (missing in one file,
// different or unsupported types). Returns their names.
std::vector<std::string> gridsOverTolerance(const GridDiffReport& report, double tolerance);

}  // namespace vdbtools
