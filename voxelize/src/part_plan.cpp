// The bricks and their deal to the parts (part_plan.h).
#include "part_plan.h"

#include "fileio/atomic_write.h"
#include "voxel/voxelizer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace voxel {

namespace {

constexpr int kCostBox = 32;  // the sub-boxes of the cost estimate

// Spreads the low 21 bits of v to every third bit.
uint64_t spread3(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

uint64_t brickCost(const ProgPtr& prog, const Coord& lo, const Geometry& geo, double tol) {
  uint64_t live = 0;
  field::IntervalEvaluator ie(prog->prog);
  for (int x = 0; x < kBrickSize; x += kCostBox)
    for (int y = 0; y < kBrickSize; y += kCostBox)
      for (int z = 0; z < kBrickSize; z += kCostBox) {
        int a[3], b[3];
        if (!geo.clip(lo.offsetBy(x, y, z), kCostBox, a, b)) continue;
        field::Interval r = ie.eval(geo.box(a, b));
        if (r.hi <= 0 || r.hi - r.lo <= tol) continue;
        ++live;
      }
  return 1 + live * uint64_t(std::max<size_t>(prog->prog.size(), 1));
}

}  // namespace

bool PartPlan::ownsBrick(const Coord& b) const {
  return std::binary_search(own.begin(), own.end(), b);
}

bool PartPlan::nearOwn(const Coord& b) const {
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
        if (ownsBrick(b.offsetBy(dx * kBrickSize, dy * kBrickSize, dz * kBrickSize))) return true;
  return false;
}

bool PartPlan::inHalo(const Coord& lo, int size) const {
  const Coord b = brickOf(lo);
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const Coord o = b.offsetBy(dx * kBrickSize, dy * kBrickSize, dz * kBrickSize);
        if (!ownsBrick(o)) continue;
        bool meets = true;
        for (int d = 0; d < 3 && meets; ++d)
          meets = lo[d] + size - 1 >= o[d] - 1 && lo[d] <= o[d] + kBrickSize;
        if (meets) return true;
      }
  return false;
}

PartPlan planParts(const DensityCollect& top, const Geometry& geo, int index, int count) {
  PartPlan plan;
  plan.index = index;
  plan.count = count;
  // The bricks: the tasks (with their programs, for the cost) and the tiles' bricks.
  struct Item {
    Coord brick;
    const ProgPtr* prog;
  };
  std::vector<Item> items;
  for (const auto& t : top.tasks) items.push_back({t.first, &t.second});
  for (const auto& t : top.tiles) items.push_back({brickOf(t.tile.origin), nullptr});
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return a.brick != b.brick ? a.brick < b.brick : (a.prog != nullptr) > (b.prog != nullptr);
  });
  items.erase(std::unique(items.begin(), items.end(),
                          [](const Item& a, const Item& b) { return a.brick == b.brick; }),
              items.end());
  // The bricks next to them (outside the index box, or pruned by the top pass): the
  // dilation of the attribute support reaches one voxel into them, so they are dealt
  // too (cost 1: no density, a few support voxels).
  {
    std::vector<Coord> listed;
    for (const Item& it : items) listed.push_back(it.brick);
    std::vector<Coord> around;
    for (const Coord& b : listed)
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const Coord n = b.offsetBy(dx * kBrickSize, dy * kBrickSize, dz * kBrickSize);
            if (!std::binary_search(listed.begin(), listed.end(), n)) around.push_back(n);
          }
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    for (const Coord& n : around) items.push_back({n, nullptr});
  }
  // Morton order of the brick indices, relative to the smallest.
  Coord mn(INT32_MAX, INT32_MAX, INT32_MAX);
  for (const Item& it : items)
    for (int d = 0; d < 3; ++d) mn[d] = std::min(mn[d], it.brick[d]);
  auto key = [&](const Coord& b) {
    uint64_t k = 0;
    for (int d = 0; d < 3; ++d)
      k |= spread3(uint64_t(int64_t(b[d]) - int64_t(mn[d])) / kBrickSize) << (2 - d);
    return k;
  };
  std::stable_sort(items.begin(), items.end(), [&](const Item& a, const Item& b) {
    const uint64_t ka = key(a.brick), kb = key(b.brick);
    return ka != kb ? ka < kb : a.brick < b.brick;
  });
  const size_t n = items.size();
  plan.bricks.resize(n);
  plan.costs.assign(n, 1);
  const double tol = 1e-6;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1), [&](const tbb::blocked_range<size_t>& rg) {
    for (size_t i = rg.begin(); i != rg.end(); ++i) {
      plan.bricks[i] = items[i].brick;
      if (items[i].prog) plan.costs[i] = brickCost(*items[i].prog, items[i].brick, geo, tol);
    }
  });
  unsigned __int128 total = 0;
  for (uint64_t c : plan.costs) total += c;
  plan.owner.resize(n);
  unsigned __int128 before = 0;
  for (size_t i = 0; i < n; ++i) {
    const unsigned __int128 mid = 2 * before + plan.costs[i];
    int part = int(mid * unsigned(count) / (2 * total));
    plan.owner[i] = std::min(part, count - 1);
    before += plan.costs[i];
    if (plan.owner[i] == index) plan.own.push_back(plan.bricks[i]);
  }
  std::sort(plan.own.begin(), plan.own.end());
  return plan;
}

void writePartPlan(const PartPlan& plan, const std::string& path) {
  try {
    fileio::writeAtomically(path, [&](std::ostream& os) {
      os << "brick_x,brick_y,brick_z,cost,part\n";
      for (size_t i = 0; i < plan.bricks.size(); ++i)
        os << plan.bricks[i][0] << "," << plan.bricks[i][1] << "," << plan.bricks[i][2] << ","
           << plan.costs[i] << "," << plan.owner[i] << "\n";
    });
  } catch (const std::runtime_error& e) {
    throw VoxelizeError(e.what());
  }
}

}  // namespace voxel
