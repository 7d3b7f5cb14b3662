// Voxelising in parts (`voxelize --brick i/N`, `vdbtools merge`, `mpirun voxelize`).
//
// The index space is cut into bricks of 128^3 voxels, aligned to the lower internal
// nodes of the default 5-4-3 tree (the voxeliser's parallel tasks). The serial top of
// the density recursion (the boxes of 4096 .. 256 voxels, cheap) is run by every part;
// it gives the bricks that may hold matter (and their neighbours, into which the
// attribute support reaches), and each brick's cost is estimated by the interval pass
// over its 32^3 sub-boxes (live sub-boxes x program length). The bricks,
// in Morton order, are dealt to the N parts as contiguous runs of equal cost: every
// part computes the same deal on its own (voxelize/src/part_plan.*).
//
// A part holds its bricks' nodes only: the density, and every attribute grid on its
// bricks' share of the attribute support, before the apron extrapolation (which reads
// matter across brick boundaries). The part computes the density one leaf beyond its
// bricks for the support's dilation, so its bricks' share of the support is exactly the
// whole run's. Merging copies the parts' nodes into one tree per grid (the trees are
// the one-process trees, node for node), then runs the apron extrapolation on the
// whole grids, as the one-process run does: the result is the same file (same trees,
// values, metadata). Parts record the voxelisation they belong to (a hash of the scene
// text, params and options: part_key.h), their index and count and the number of
// bricks; merge refuses parts of different voxelisations, duplicated or missing parts,
// naming the files. Parts are stored in full float (a --half run records it; the merge
// applies it).
//
// No OpenVDB types here; parts travel as the bytes of a .vdb stream between MPI ranks.
#pragma once
#include "voxel/voxelizer.h"

#include <cstddef>
#include <string>
#include <vector>

namespace voxel {

struct PartSpec {
  int index = 0;
  int count = 0;  // 0: not given
};

// "i/N" with 0 <= i < N, N >= 1 (e.g. --brick 3/8), else a VoxelizeError naming `option`
// and the text.
PartSpec parsePartSpec(const std::string& text, const std::string& option = "--brick");

// Part options.partIndex of options.partCount (> 0) as the bytes of a .vdb file (what
// voxelizeScene writes for a part). Throws as voxelizeScene does.
std::string voxelizePartToBytes(const field::Scene& scene, const Options& options,
                                Stats* stats = nullptr);

struct MergeStats {
  size_t parts = 0;
  size_t bricks = 0;                 // bricks of the voxelisation
  std::vector<GridStats> grids;      // name, type, active voxels and tiles, leaves, memory
  double seconds = 0;
};

// Merges the part files (any order) into `outPath`, atomically (.vdb, or NanoVDB for a
// .nvdb name). Throws VoxelizeError naming the file for a file that is not a part,
// parts of different voxelisations or splits, a duplicated or a missing part.
MergeStats mergePartFiles(const std::vector<std::string>& partPaths, const std::string& outPath);

// The same from parts in memory (the bytes of voxelizePartToBytes); labels[i] names
// part i in messages ("rank 3").
MergeStats mergePartBytes(const std::vector<std::string>& parts,
                          const std::vector<std::string>& labels, const std::string& outPath);

// Fails early (before any work), with a VoxelizeError naming it, when `outPath` cannot
// be written or is one of the scene's input files (as voxelizeScene checks it).
void checkMergeOutput(const field::Scene& scene, const std::string& outPath);

// The summary lines of a merge (for the CLIs).
std::string formatMergeSummary(const MergeStats& stats);

}  // namespace voxel
