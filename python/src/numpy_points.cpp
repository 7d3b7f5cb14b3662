// PointArray (numpy_points.h).
#include "numpy_points.h"

#include "errors.h"

#include <sstream>

namespace py = pybind11;

namespace fieldvol_py {

PointArray::PointArray(const py::handle& obj, const char* what) {
  py::array a;
  if (py::isinstance<py::array>(obj)) {
    a = py::reinterpret_borrow<py::array>(obj);
  } else {
    try {
      a = py::array::ensure(obj);
    } catch (const py::error_already_set&) {
    }
    if (!a) throw py::type_error(std::string(what) + " must be an (N, 3) array of points");
  }
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw py::type_error(std::string(what) + " must hold real numbers, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  if (a.ndim() != 2 || a.shape(1) != 3) {
    std::ostringstream m;
    m << what << " must be an (N, 3) array of points, got shape (";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) m << (d ? ", " : "") << a.shape(d);
    m << (a.ndim() == 1 ? ",)" : ")");
    throw ArgumentError(m.str());
  }
  if (a.dtype().is(py::dtype::of<float>())) {
    isFloat_ = true;
  } else if (!a.dtype().is(py::dtype::of<double>())) {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!a) throw py::error_already_set();
  }
  array_ = a;
  data_ = static_cast<const char*>(a.data());
  n_ = size_t(a.shape(0));
  rowStride_ = a.strides(0);
  colStride_ = a.strides(1);
}

void PointArray::read(size_t first, size_t n, float* x, float* y, float* z) const {
  float* out[3] = {x, y, z};
  for (int d = 0; d < 3; ++d) {
    const char* p = data_ + ptrdiff_t(first) * rowStride_ + d * colStride_;
    float* o = out[d];
    if (isFloat_)
      for (size_t i = 0; i < n; ++i, p += rowStride_) o[i] = *reinterpret_cast<const float*>(p);
    else
      for (size_t i = 0; i < n; ++i, p += rowStride_)
        o[i] = float(*reinterpret_cast<const double*>(p));
  }
}

void PointArray::point(size_t i, double out[3]) const {
  for (int d = 0; d < 3; ++d) {
    const char* p = data_ + ptrdiff_t(i) * rowStride_ + d * colStride_;
    out[d] = isFloat_ ? double(*reinterpret_cast<const float*>(p)) : *reinterpret_cast<const double*>(p);
  }
}

}  // namespace fieldvol_py
