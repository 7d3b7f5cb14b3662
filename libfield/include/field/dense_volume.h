// A dense scalar volume (a CT/MRI scan, an image, an image sequence) as a Dataset:
// nearest, trilinear or tricubic (Catmull-Rom) reconstruction, exact gradients of the
// reconstruction, and interval bounds from a min/max pyramid over the voxels.
//
// Geometry: sample (i, j, k) sits at world point origin + i*axis[0] + j*axis[1] +
// k*axis[2] (the axes carry the spacing; they need not be orthogonal). Samples are
// point samples at those positions (NRRD's "space origin" is the first sample's
// position). Outside the samples, the reconstruction blends towards the outside value
// over one sample spacing (two for tricubic), so a volume does not end in a hard wall.
#pragma once
#include "field/dataset.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace field {

struct VolumeGeometry {
  std::array<int, 3> dims{0, 0, 0};
  std::array<double, 3> origin{0, 0, 0};
  std::array<std::array<double, 3>, 3> axis{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};  // axis[k]: step of index k
};

// A volume as read from a file, before it becomes a Dataset.
struct VolumeData {
  VolumeGeometry geometry;
  std::vector<float> values;  // x fastest: values[i + nx*(j + ny*k)]
  std::string path;           // for messages
  std::string sampleType;     // as stored in the file ("uint8", "int16", ...)
  // What the file says about its anatomical frame, as written (NRRD's `space`,
  // MetaImage's AnatomicalOrientation, "LPS" for DICOM); recorded only: `geometry` is
  // already in the world frame (LPS, see volume_file.h).
  std::string orientation;
};

class DenseVolume final : public Dataset {
 public:
  // Throws std::invalid_argument on inconsistent sizes, a singular geometry or a
  // non-finite value (naming the first bad sample).
  DenseVolume(VolumeData data, Interpolation interp, double outside = 0.0);

  std::string describe() const override;
  void sample(const float* x, const float* y, const float* z, float* out,
              size_t n) const override;
  double sample(double x, double y, double z, double* grad = nullptr) const override;
  Interval range(const Interval& x, const Interval& y, const Interval& z) const override;
  void bounds(double lo[3], double hi[3]) const override;
  double outside() const override { return outside_; }
  double voxelSize() const override;

  const VolumeGeometry& geometry() const { return data_.geometry; }
  Interpolation interpolation() const { return interp_; }
  // Range of the stored samples.
  float minValue() const { return min_; }
  float maxValue() const { return max_; }
  // World position <-> continuous index.
  void toIndex(double x, double y, double z, double idx[3]) const;

 private:
  float at(long i, long j, long k) const;
  // min/max over the voxel index box [lo, hi] (inclusive, clipped to the volume).
  void minMax(const long lo[3], const long hi[3], float& mn, float& mx) const;

  VolumeData data_;
  Interpolation interp_;
  double outside_;
  double inv_[3][3];  // world -> index linear part
  float min_ = 0, max_ = 0;
  // pyramid_[l] holds (min, max) pairs for cells of 2^(l+1) voxels per axis.
  struct Level {
    std::array<long, 3> dims;
    std::vector<float> mn, mx;
  };
  std::vector<Level> pyramid_;
};

}  // namespace field
