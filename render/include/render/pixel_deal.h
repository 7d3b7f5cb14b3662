// A render spread over several processes (`mpirun -np N render ...`): the interface the
// pixel loop (render_image.cpp) sees, with no MPI in it (render/mpi_pixel_deal.h
// implements it over cli::MpiSession, in the render CLI only). With
// IntegratorSettings::deal set, each pass's tiles of kDealTile^2 pixels are dealt
// dynamically to the processes (each renders its tiles with all its threads); after
// pass 1 the tiles are gathered (on every process when the adaptive anti-aliasing
// needs the whole first image for its edge test, else on the root), after pass 2 the
// refined tiles and every process's statistics on the root, whose image is then the
// one a single process renders, bit for bit (a pixel's samples depend only on the pixel,
// the sample and the seed). Other processes' images are incomplete.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace render {

constexpr int kDealTile = 32;

class PixelDeal {
 public:
  virtual ~PixelDeal() = default;
  virtual bool root() const = 0;
  // Collective: items 0..count-1 dealt dynamically; work(item) for each this process gets.
  virtual void deal(long count, const std::function<void(long)>& work) = 0;
  // Collective: every process's bytes, in process order, on every process / on the root.
  virtual std::vector<std::string> allGather(const std::string& mine) = 0;
  virtual std::vector<std::string> gather(const std::string& mine) = 0;
};

}  // namespace render
