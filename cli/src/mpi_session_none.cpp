// The MPI job (mpi_session.h) in a build without MPI: every constructor throws.
#include "cli/mpi_session.h"

#include <stdexcept>

namespace cli {

namespace {

[[noreturn]] void noMpi() {
  throw std::runtime_error("built without MPI support (install libopenmpi-dev and rebuild: "
                           "cmake finds it with find_package(MPI)); run it without mpirun");
}

}  // namespace

bool builtWithMpi() { return false; }

MpiSession::MpiSession(int*, char***) { noMpi(); }
MpiSession::~MpiSession() = default;
std::string MpiSession::firstError(const std::string&) { noMpi(); }
std::vector<std::string> MpiSession::gather(const std::string&) { noMpi(); }
void MpiSession::broadcast(std::string&) { noMpi(); }
void MpiSession::abort(const std::string&, const std::string&) { noMpi(); }
void MpiSession::step(const std::function<void()>&) { noMpi(); }
std::vector<std::string> MpiSession::allGather(const std::string&) { noMpi(); }
std::vector<double> MpiSession::sum(const std::vector<double>&) { noMpi(); }
MpiSession::WorkDeal::WorkDeal(MpiSession& s, long count) : session_(s), count_(count) { noMpi(); }
MpiSession::WorkDeal::~WorkDeal() = default;
long MpiSession::WorkDeal::next() { noMpi(); }
void MpiSession::WorkDeal::serve() {}

}  // namespace cli
