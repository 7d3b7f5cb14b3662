// One MPI job as the tools use it (`mpirun -np N voxelize|render ...`): initialised once
// (MPI_THREAD_SERIALIZED), finalised at the end, with the few collective steps the
// tools need, over plain bytes (no MPI types here: only mpi_session.cpp includes
// <mpi.h>; without MPI at build time mpi_session_none.cpp makes every constructor throw
// "built without MPI support", and builtWithMpi() says which).
//  - firstError: every rank says whether it failed; all learn the message of the lowest
//    failing rank ("" when none did), so one rank prints it and all stop together.
//    step(f): runs f and agrees so; when f threw on any rank, it throws on every rank.
//  - gather: every rank's bytes to rank 0 (point to point, in pieces of 1 GiB: no 2 GiB
//    limit). broadcast: rank 0's bytes to every rank. allGather: both.
//  - WorkDeal: items 0..n-1 dealt dynamically: a rank asks for the next when it is done
//    with one. Rank 0 serves the others from a thread of its own (polling every 0.2 ms)
//    while its caller takes items from the same counter, so rank 0 works too. With
//    FIELDVOL_MPI_DEAL=turns in the environment the items are dealt in turn instead
//    (in the session's k-th deal rank r gets the items i with i mod N = (r + k) mod N;
//    no messages): the tests use it so that every rank surely works, and on other
//    items in successive deals, whatever the timing.
#pragma once
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace cli {

bool builtWithMpi();

class MpiSession {
 public:
  // Initialises MPI. Throws std::runtime_error when built without MPI.
  MpiSession(int* argc, char*** argv);
  ~MpiSession();  // MPI_Finalize
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }

  // Collective. `error` is this rank's ("" none); returns the lowest failing rank's on
  // every rank, "" when none failed.
  std::string firstError(const std::string& error);
  // Collective: runs `f` (on every rank; it may do nothing on some); when it threw on any
  // rank (std::bad_alloc as "out of memory"), every rank throws std::runtime_error with
  // the lowest failing rank's message, "rank R: " before it unless R is 0.
  void step(const std::function<void()>& f);
  // Collective: every rank's bytes, in rank order, on rank 0; elsewhere empty.
  std::vector<std::string> gather(const std::string& mine);
  // Collective: rank 0's `bytes` on every rank.
  void broadcast(std::string& bytes);
  // Not collective: prints "TOOL: error: rank R: MESSAGE" and ends every rank
  // (MPI_Abort), for a failure where the others may wait in a collective.
  [[noreturn]] void abort(const std::string& tool, const std::string& message);
  // Collective: every rank's bytes, in rank order, on every rank.
  std::vector<std::string> allGather(const std::string& mine);
  // Collective: the sum over the ranks of each value, on every rank.
  std::vector<double> sum(const std::vector<double>& mine);

  class WorkDeal {
   public:
    // Collective: a deal of items 0..count-1.
    WorkDeal(MpiSession& session, long count);
    // Collective: waits until every rank has been told there is no more.
    ~WorkDeal();
    WorkDeal(const WorkDeal&) = delete;
    WorkDeal& operator=(const WorkDeal&) = delete;
    // The next item for this rank, -1 when none is left. No other MPI call of this
    // session may be made between the constructor and the destructor.
    long next();

   private:
    void serve();
    MpiSession& session_;
    long count_;
    std::atomic<long> counter_{0};
    std::thread server_;
    bool done_ = false;
    bool turns_ = false;  // FIELDVOL_MPI_DEAL=turns
    long nextTurn_ = 0;
  };

 private:
  int rank_ = 0, size_ = 1;
  long deals_ = 0;  // WorkDeals made
};

}  // namespace cli
