// Bounds by interval analysis (deriveBounds, voxelizer.h): an octree over
// [-1e4, 1e4]^3 whose cells the opacity program provably leaves at 0 are dropped; the
// union of the others, refined in up to four passes, is the box to voxelise. Each cell's
// program is its parent's, shortened by the branches the parent's box decided.
#include "voxel/voxelizer.h"

#include "field/interval_eval.h"
#include "field/program.h"

#include <algorithm>
#include <cstdint>

namespace voxel {

namespace {

struct BoundsPass {
  int maxDepth;
  uint64_t budget;
  uint64_t cells = 0;
  bool found = false;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  BoundsPass(int depth, uint64_t b) : maxDepth(depth), budget(b) {}

  void add(const double a[3], const double b[3]) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = found ? std::min(lo[d], a[d]) : a[d];
      hi[d] = found ? std::max(hi[d], b[d]) : b[d];
    }
    found = true;
  }

  // `prog` is the opacity program shortened for this cell's parent: the branches the
  // parent's box decided are gone, so a union of many small objects costs, in each cell,
  // only the objects that may reach it.
  void run(const field::Program& prog, const double a[3], const double b[3], int depth) {
    field::IntervalEvaluator ie(prog);
    field::Interval r = ie.eval(field::Box{{a[0], a[1], a[2]}, {b[0], b[1], b[2]}});
    ++cells;
    if (r.hi <= 0) return;
    if (depth == maxDepth || cells > budget || (prog.isConstant() && prog.constantValue() > 0)) {
      add(a, b);  // a constant non-zero cell: all its sub-cells would be added
      return;
    }
    field::Program shortened;
    const field::Program* inner = &prog;
    if (ie.decided() > 0) {
      shortened = ie.shortened();
      inner = &shortened;
    }
    double m[3] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
    for (int i = 0; i < 8; ++i) {
      double ca[3], cb[3];
      for (int d = 0; d < 3; ++d) {
        bool upper = (i >> d) & 1;
        ca[d] = upper ? m[d] : a[d];
        cb[d] = upper ? b[d] : m[d];
      }
      run(*inner, ca, cb, depth + 1);
    }
  }
};

}  // namespace

bool deriveBounds(const field::Scene& scene, double lo[3], double hi[3]) {
  if (!scene.dag || scene.root.opacity == field::kNoNode)
    throw VoxelizeError("the scene has no object to voxelise");
  field::Program prog = field::Program::compile(*scene.dag, scene.root.anyView(*scene.dag));
  const double L = 1e4;
  double a[3] = {-L, -L, -L}, b[3] = {L, L, L};
  for (int pass = 0; pass < 4; ++pass) {
    BoundsPass bp{pass == 0 ? 10 : 7, 300000};
    bp.run(prog, a, b, 0);
    if (!bp.found) {
      if (pass == 0) return false;
      break;  // cannot happen (the previous box had non-zero cells); keep it
    }
    if (pass == 0) {
      double cell = 2 * L / 1024;
      for (int d = 0; d < 3; ++d)
        if (bp.lo[d] <= -L + 0.5 * cell || bp.hi[d] >= L - 0.5 * cell)
          throw VoxelizeError(
              "the scene's opacity is not provably zero outside a finite box (it may be "
              "non-zero beyond |coordinate| = 1e4); give --bounds x0,y0,z0,x1,y1,z1 or "
              "`render { bounds = (...) }` in the scene");
    }
    double shrink = 0;
    for (int d = 0; d < 3; ++d) {
      shrink = std::max(shrink, (b[d] - a[d]) - (bp.hi[d] - bp.lo[d]));
      a[d] = bp.lo[d];
      b[d] = bp.hi[d];
    }
    double size = std::max({b[0] - a[0], b[1] - a[1], b[2] - a[2]});
    if (pass > 0 && shrink < 0.01 * size) break;
  }
  for (int d = 0; d < 3; ++d) lo[d] = a[d], hi[d] = b[d];
  return true;
}

}  // namespace voxel
