// bindErrors (bindings.h): fieldvol.SceneError and the translation of the libraries'
// exceptions (errors.h).
#include "bindings.h"
#include "errors.h"

#include "field/diagnostics.h"

namespace py = pybind11;

namespace fieldvol_py {

void bindErrors(py::module_& m) {
  static py::handle sceneError = PyErr_NewExceptionWithDoc(
      "fieldvol.SceneError",
      "An error in a scene (lexical, syntax, name, type, a bad param override, an "
      "unreadable file). str() is the full diagnostic (file:line:column, the line and a "
      "caret); `file`, `line`, `column` (1-based; None without a location) and `message` "
      "(the bare message) are attributes.",
      PyExc_ValueError, nullptr);
  m.attr("SceneError") = sceneError;
  py::register_exception_translator([](std::exception_ptr p) {
    if (!p) return;
    try {
      std::rethrow_exception(p);
    } catch (py::error_already_set& e) {  // pybind11's own, as pybind11 translates them
      e.restore();
    } catch (const py::builtin_exception& e) {
      e.set_error();
    } catch (const Interrupted&) {
      if (!PyErr_Occurred()) PyErr_SetString(PyExc_KeyboardInterrupt, "interrupted");
    } catch (const field::SceneError& e) {
      const field::SourceLoc& loc = e.location();
      py::object exc = py::reinterpret_borrow<py::object>(sceneError)(e.what());
      exc.attr("message") = e.message();
      if (loc.file) {
        exc.attr("file") = loc.file->path;
        exc.attr("line") = loc.line;
        exc.attr("column") = loc.column;
      } else {
        exc.attr("file") = py::none();
        exc.attr("line") = py::none();
        exc.attr("column") = py::none();
      }
      PyErr_SetObject(sceneError.ptr(), exc.ptr());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::runtime_error& e) {
      // VoxelizeError, the render options' checks, unreadable or corrupt files.
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

}  // namespace fieldvol_py
