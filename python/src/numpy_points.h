// NumPy arrays of points, read without a per-point Python call: (N, 3) arrays of
// float32 or float64 in any memory layout are read in place through their strides
// (no copy; float64 is rounded to float32 block by block, as the evaluators run in
// float); arrays of other real dtypes are converted once. Other shapes and dtypes are
// a ValueError / TypeError naming the argument.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <string>

namespace fieldvol_py {

class PointArray {
 public:
  // `what` names the argument in errors ("points", "lo").
  PointArray(const pybind11::handle& obj, const char* what);
  size_t size() const { return n_; }
  // Coordinates of points [first, first + n) into x, y, z (float: the evaluators').
  void read(size_t first, size_t n, float* x, float* y, float* z) const;
  // Point i in double (the interval evaluator's boxes).
  void point(size_t i, double out[3]) const;

 private:
  pybind11::array array_;  // float32 or float64, (N, 3)
  const char* data_ = nullptr;
  ptrdiff_t rowStride_ = 0, colStride_ = 0;
  size_t n_ = 0;
  bool isFloat_ = false;
};

}  // namespace fieldvol_py
