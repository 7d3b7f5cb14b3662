// pathArg and vec3Arg (args.h).
#include "args.h"

#include "errors.h"

#include <cmath>

namespace py = pybind11;

namespace fieldvol_py {

std::string pathArg(const py::handle& obj, const char* what) {
  py::object p;
  try {
    p = py::module_::import("os").attr("fspath")(obj);
  } catch (const py::error_already_set&) {
    throw py::type_error(std::string(what) + " must be a path (str or os.PathLike)");
  }
  if (!py::isinstance<py::str>(p))
    throw py::type_error(std::string(what) + " must be a str path, not bytes");
  return p.cast<std::string>();
}

render::dvec3 vec3Arg(const py::handle& obj, const char* what) {
  double v[3];
  try {
    py::sequence s = py::reinterpret_borrow<py::sequence>(obj);
    if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj) || s.size() != 3)
      throw py::type_error("");
    for (int d = 0; d < 3; ++d) v[d] = s[d].cast<double>();
  } catch (const std::exception&) {
    throw py::type_error(std::string(what) + " must be three numbers (x, y, z)");
  }
  for (double c : v)
    if (!std::isfinite(c)) throw ArgumentError(std::string(what) + " must be three finite numbers");
  return {v[0], v[1], v[2]};
}

}  // namespace fieldvol_py
