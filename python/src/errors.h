// How the libraries' exceptions become Python's: field::SceneError -> fieldvol.SceneError
// (a ValueError with `file`, `line`, `column` and `message`), voxel::VoxelizeError and
// the std::runtime_error of bad options and unreadable files -> ValueError (their
// messages name the option or file), std::invalid_argument -> ValueError, an
// interrupted run -> the KeyboardInterrupt (or other exception) a signal handler raised.
#pragma once
#include <pybind11/pybind11.h>

#include <string>

namespace fieldvol_py {

// Thrown by the bindings' own checks of their arguments (translated to ValueError).
struct ArgumentError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Thrown through the libraries when a signal handler raised a Python exception during
// a long run (interrupt.h); the exception is pending in the calling thread. Not a
// std::exception, so the libraries' catch clauses do not turn it into their own errors.
struct Interrupted {};

}  // namespace fieldvol_py
