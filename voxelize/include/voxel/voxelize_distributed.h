// `mpirun -np N voxelize SCENE -o OUT.vdb`: rank r voxelises part r of N (the bricks dealt
// to it: voxel/voxelize_parts.h), the parts travel to rank 0 as the bytes of .vdb
// streams, and rank 0 merges them and writes OUT once, atomically: the file a
// one-process run writes. Every step that can fail (loading the scene, checking the
// output, building, merging and writing) ends in an agreement of all ranks
// (cli::MpiSession::firstError), so a failing rank (bad scene, unwritable output, out of
// memory) stops them all at the same point with one message and no output file. Over
// cli::MpiSession's bytes: no MPI or OpenVDB headers here or in its source.
#pragma once
#include "cli/mpi_session.h"
#include "voxel/voxelize_parts.h"
#include "voxel/voxelize_request.h"

#include <functional>
#include <string>

namespace voxel {

struct DistributedStats {
  MergeStats merge;               // rank 0's merge (empty elsewhere)
  std::vector<std::string> ranks; // rank 0: one line per rank (bricks, time, peak memory)
};

// Collective. Throws std::runtime_error on every rank with the same message (the lowest
// failing rank's, "rank R: " before it unless R is 0) when any rank fails; nothing is
// written then. settings must not be byTolerance.
DistributedStats runVoxelizeDistributed(cli::MpiSession& session,
                                        const std::function<field::Scene()>& loadScene,
                                        const VoxelizeSettings& settings,
                                        const std::string& outPath);

}  // namespace voxel
