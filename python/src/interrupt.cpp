// Interruptible (interrupt.h): Python's signal handlers run from progress callbacks.
#include "interrupt.h"

#include "errors.h"

#include <pybind11/pybind11.h>

#include <exception>

namespace fieldvol_py {

Interruptible::Interruptible()
    : owner_(std::this_thread::get_id()), last_(std::chrono::steady_clock::now()) {}

void Interruptible::poll() {
  if (std::uncaught_exceptions() > 0) return;  // already unwinding (a destructor's call)
  if (!stop_.load() && std::this_thread::get_id() == owner_) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ >= std::chrono::milliseconds(50)) {
      last_ = now;
      pybind11::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) stop_.store(true);  // the exception stays pending
    }
  }
  if (stop_.load()) throw Interrupted();
}

}  // namespace fieldvol_py
