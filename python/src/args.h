// Small conversions of Python arguments the bindings share: paths (str or os.PathLike)
// and 3-vectors, with errors naming the argument.
#pragma once
#include "render/geometry.h"

#include <pybind11/pybind11.h>

#include <string>

namespace fieldvol_py {

// os.fspath(obj) as a str; TypeError naming `what` otherwise.
std::string pathArg(const pybind11::handle& obj, const char* what);

// Three finite numbers; TypeError / ValueError naming `what` otherwise.
render::dvec3 vec3Arg(const pybind11::handle& obj, const char* what);

}  // namespace fieldvol_py
