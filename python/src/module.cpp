// The extension module fieldvol._fieldvol (python/fieldvol/__init__.py re-exports it):
// registers the file formats scenes read (volume("x.vdb"), image("x.png")) and every
// part of the bindings (bindings.h).
#include "bindings.h"

#include "field/file_formats.h"

PYBIND11_MODULE(_fieldvol, m) {
  m.doc() = "fieldvol: scenes of scalar fields, evaluated on NumPy arrays, voxelised to "
            "OpenVDB grids and rendered (the C++ libraries behind the CLIs)";
  field::registerFileFormats();
  m.attr("__version__") = FIELDVOL_VERSION;
  fieldvol_py::bindErrors(m);
  fieldvol_py::bindScene(m);
  fieldvol_py::bindEvaluation(m);
  fieldvol_py::bindVoxelize(m);
  fieldvol_py::bindRender(m);
  fieldvol_py::bindImages(m);
}
