// A sequence's frames under mpirun (voxelize and render --frames): the frames dealt to
// the ranks dynamically (cli::MpiSession::WorkDeal), each done whole by the rank that
// gets it (which writes its file). A failing frame stops its rank's share; after the
// deal every rank learns the first failure (the lowest failing rank's) and throws it,
// "frame N: ..." (frames done by then keep their files). No MPI headers.
#pragma once
#include "cli/mpi_session.h"

#include <functional>
#include <vector>

namespace cli {

// Collective. `one(frame)` does one frame (throws on failure).
void runFramesOnRanks(MpiSession& session, const std::vector<long>& frames,
                      const std::function<void(long)>& one);

}  // namespace cli
