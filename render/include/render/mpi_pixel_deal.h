// PixelDeal (render/pixel_deal.h) over the ranks of an MPI job (cli/mpi_session.h):
// tiles dealt by its WorkDeal, bytes by its gathers. No MPI headers.
#pragma once
#include "cli/mpi_session.h"
#include "render/pixel_deal.h"

namespace render {

class MpiPixelDeal : public PixelDeal {
 public:
  explicit MpiPixelDeal(cli::MpiSession& session) : session_(session) {}
  bool root() const override { return session_.root(); }
  void deal(long count, const std::function<void(long)>& work) override {
    cli::MpiSession::WorkDeal d(session_, count);
    for (long i; (i = d.next()) >= 0;) work(i);
  }
  std::vector<std::string> allGather(const std::string& mine) override {
    return session_.allGather(mine);
  }
  std::vector<std::string> gather(const std::string& mine) override {
    return session_.gather(mine);
  }

 private:
  cli::MpiSession& session_;
};

}  // namespace render
