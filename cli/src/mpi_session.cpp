// The MPI job (mpi_session.h): the one translation unit that includes <mpi.h>.
#include "cli/mpi_session.h"

#include <mpi.h>

#include <chrono>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <stdexcept>

namespace cli {

namespace {

constexpr int kTagAsk = 101, kTagGive = 102, kTagSize = 103, kTagBytes = 104;
constexpr size_t kPiece = size_t(1) << 30;

}  // namespace

bool builtWithMpi() { return true; }

MpiSession::MpiSession(int* argc, char*** argv) {
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("the MPI library does not support MPI_THREAD_SERIALIZED");
  }
}

MpiSession::~MpiSession() { MPI_Finalize(); }

std::string MpiSession::firstError(const std::string& error) {
  int mine = error.empty() ? size_ : rank_, first = size_;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == size_) return std::string();
  uint64_t n = rank_ == first ? error.size() : 0;
  MPI_Bcast(&n, 1, MPI_UINT64_T, first, MPI_COMM_WORLD);
  std::string msg = rank_ == first ? error : std::string(n, '\0');
  MPI_Bcast(msg.data(), int(n), MPI_CHAR, first, MPI_COMM_WORLD);
  return msg;
}

void MpiSession::step(const std::function<void()>& f) {
  std::string error;
  try {
    f();
  } catch (const std::bad_alloc&) {
    error = "out of memory";
  } catch (const std::exception& e) {
    error = e.what();
    if (error.empty()) error = "failed";
  }
  // The failing rank's number travels with its message.
  std::string first = firstError(error.empty() ? error : std::to_string(rank_) + ":" + error);
  if (first.empty()) return;
  const size_t colon = first.find(':');
  const std::string rank = first.substr(0, colon), msg = first.substr(colon + 1);
  throw std::runtime_error(rank == "0" ? msg : "rank " + rank + ": " + msg);
}

void MpiSession::abort(const std::string& tool, const std::string& message) {
  std::fprintf(stderr, "%s: error: rank %d: %s\n", tool.c_str(), rank_, message.c_str());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, 1);
  std::abort();
}

std::vector<std::string> MpiSession::allGather(const std::string& mine) {
  std::vector<std::string> all = gather(mine);
  std::string packed;
  if (rank_ == 0)
    for (const std::string& s : all) {
      const uint64_t n = s.size();
      packed.append(reinterpret_cast<const char*>(&n), sizeof n);
      packed += s;
    }
  broadcast(packed);
  all.assign(size_t(size_), std::string());
  size_t at = 0;
  for (int r = 0; r < size_; ++r) {
    uint64_t n = 0;
    std::copy(packed.data() + at, packed.data() + at + sizeof n, reinterpret_cast<char*>(&n));
    at += sizeof n;
    all[size_t(r)] = packed.substr(at, n);
    at += n;
  }
  return all;
}

std::vector<std::string> MpiSession::gather(const std::string& mine) {
  std::vector<std::string> all;
  if (rank_ != 0) {
    uint64_t n = mine.size();
    MPI_Send(&n, 1, MPI_UINT64_T, 0, kTagSize, MPI_COMM_WORLD);
    for (size_t at = 0; at < mine.size(); at += kPiece)
      MPI_Send(mine.data() + at, int(std::min(kPiece, mine.size() - at)), MPI_CHAR, 0, kTagBytes,
               MPI_COMM_WORLD);
    return all;
  }
  all.resize(size_t(size_));
  all[0] = mine;
  for (int r = 1; r < size_; ++r) {
    uint64_t n = 0;
    MPI_Recv(&n, 1, MPI_UINT64_T, r, kTagSize, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    all[size_t(r)].resize(n);
    for (size_t at = 0; at < n; at += kPiece)
      MPI_Recv(all[size_t(r)].data() + at, int(std::min<size_t>(kPiece, n - at)), MPI_CHAR, r,
               kTagBytes, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  return all;
}

void MpiSession::broadcast(std::string& bytes) {
  uint64_t n = bytes.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  bytes.resize(n);
  for (size_t at = 0; at < n; at += kPiece)
    MPI_Bcast(bytes.data() + at, int(std::min<size_t>(kPiece, n - at)), MPI_CHAR, 0, MPI_COMM_WORLD);
}

std::vector<double> MpiSession::sum(const std::vector<double>& mine) {
  std::vector<double> out(mine.size(), 0.0);
  MPI_Allreduce(mine.data(), out.data(), int(mine.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return out;
}

MpiSession::WorkDeal::WorkDeal(MpiSession& session, long count) : session_(session), count_(count) {
  MPI_Barrier(MPI_COMM_WORLD);
  const char* mode = std::getenv("FIELDVOL_MPI_DEAL");
  turns_ = mode && std::string(mode) == "turns";
  nextTurn_ = (session_.rank() + session_.deals_++) % session_.size();
  if (!turns_ && session_.rank() == 0 && session_.size() > 1) server_ = std::thread([this] { serve(); });
}

void MpiSession::WorkDeal::serve() {
  int finished = 0;
  while (finished < session_.size() - 1) {
    long ask = 0;
    MPI_Request req;
    MPI_Status st;
    int flag = 0;
    MPI_Irecv(&ask, 1, MPI_LONG, MPI_ANY_SOURCE, kTagAsk, MPI_COMM_WORLD, &req);
    while (!flag) {
      MPI_Test(&req, &flag, &st);
      if (!flag) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    long item = counter_.fetch_add(1);
    if (item >= count_) {
      item = -1;
      ++finished;
    }
    MPI_Send(&item, 1, MPI_LONG, st.MPI_SOURCE, kTagGive, MPI_COMM_WORLD);
  }
}

long MpiSession::WorkDeal::next() {
  if (done_) return -1;
  long item = -1;
  if (turns_) {
    item = nextTurn_ < count_ ? nextTurn_ : -1;
    nextTurn_ += session_.size();
  } else if (session_.rank() == 0) {
    item = counter_.fetch_add(1);
    if (item >= count_) item = -1;
  } else {
    long ask = 0;
    MPI_Send(&ask, 1, MPI_LONG, 0, kTagAsk, MPI_COMM_WORLD);
    MPI_Recv(&item, 1, MPI_LONG, 0, kTagGive, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  if (item < 0) done_ = true;
  return item;
}

MpiSession::WorkDeal::~WorkDeal() {
  while (next() >= 0) {
  }
  if (server_.joinable()) server_.join();
  MPI_Barrier(MPI_COMM_WORLD);
}

}  // namespace cli
