// A discrete field: a dataset (a CT volume, an OpenVDB grid, an image) reconstructed
// at any point of space. It enters expressions through the fat op Op::Sample
// (`Dag::sample`), with its own value, interval and gradient rules, so the batch,
// interval and gradient evaluators treat a dataset like any other field: voxelising and
// rendering stay sparse on datasets too (the interval rule reports the value range of
// the region, from a min/max hierarchy, so empty space in a dataset is skipped).
//
// Coordinates are the dataset's world coordinates (its own transform is inside it).
// Outside the data the value is `outside()` (0 by default); non-finite coordinates give
// `outside()` too.
#pragma once
#include "field/interval.h"

#include <cstddef>
#include <memory>
#include <string>

namespace field {

enum class Interpolation { Nearest, Trilinear, Tricubic };
const char* interpolationName(Interpolation i);
// "nearest", "trilinear" ("linear"), "tricubic" ("cubic"); false when unknown.
bool parseInterpolation(const std::string& s, Interpolation& out);

class Dataset {
 public:
  virtual ~Dataset() = default;

  // For messages and `--help`-style listings: "tooth.nrrd (103x94x161 uint8, trilinear)".
  virtual std::string describe() const = 0;

  // Values at n points (the batch rule). Thread-safe.
  virtual void sample(const float* x, const float* y, const float* z, float* out,
                      size_t n) const = 0;
  // One value and, when grad is non-null, its gradient (the gradient rule and the scalar
  // reference of the tests). Thread-safe.
  virtual double sample(double x, double y, double z, double* grad = nullptr) const = 0;
  // An enclosure of every value the reconstruction takes over the box (the interval
  // rule). Must be conservative; should be tight enough to prove empty space empty.
  virtual Interval range(const Interval& x, const Interval& y, const Interval& z) const = 0;

  // World-space box outside which the value is outside() (the support, for bounds).
  virtual void bounds(double lo[3], double hi[3]) const = 0;
  virtual double outside() const { return 0.0; }
  // The smallest voxel edge in world units (a sampling hint: the renderer's step and the
  // voxeliser's resolution need not be finer than the data).
  virtual double voxelSize() const = 0;
};

using DatasetPtr = std::shared_ptr<const Dataset>;

}  // namespace field
