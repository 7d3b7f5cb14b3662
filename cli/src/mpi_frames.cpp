// A sequence's frames dealt to MPI ranks (mpi_frames.h).
#include "cli/mpi_frames.h"

#include <stdexcept>
#include <string>

namespace cli {

void runFramesOnRanks(MpiSession& session, const std::vector<long>& frames,
                      const std::function<void(long)>& one) {
  std::string error;
  {
    MpiSession::WorkDeal deal(session, long(frames.size()));
    for (long i; (i = deal.next()) >= 0;) {
      if (!error.empty()) continue;  // this rank stopped; the others learn it below
      const long f = frames[size_t(i)];
      try {
        one(f);
      } catch (const std::exception& e) {
        error = "frame " + std::to_string(f) + ": " + e.what();
      }
    }
  }
  session.step([&] { if (!error.empty()) throw std::runtime_error(error); });
}

}  // namespace cli
