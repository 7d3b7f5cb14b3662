// The tiles of a distributed render as bytes (render/pixel_deal.h; private to
// render/src): a tile (kDealTile^2 pixels, row-major numbering, clipped at the image's
// edge) is its number, then its pixels' premultiplied RGBA floats and, when the image
// has them, their depths; the statistics of one process (its counters and the squared
// errors of each row) likewise. Bytes are the process's own: the processes of one job
// share the representation.
#pragma once
#include "fileio/image.h"
#include "render/integrator.h"
#include "render/pixel_deal.h"

#include <string>
#include <vector>

namespace render::detail {

std::string packTiles(const fileio::Image& img, const std::vector<long>& tiles);
// Writes the tiles in `bytes` into img; returns the position after them.
size_t unpackTiles(fileio::Image& img, const std::string& bytes, size_t at = 0);

// The counters of `s` and the rows' squared errors, appended to `bytes`.
void packStats(const RenderStats& s, const std::vector<double>& sqErr, std::string& bytes);
// Adds the statistics at `at` in `bytes` to s (maxLevel: the larger) and to sqErr.
void addStats(const std::string& bytes, size_t at, RenderStats& s, std::vector<double>& sqErr);

}  // namespace render::detail
