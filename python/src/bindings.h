// The module's parts, one per concept, each adding its classes and functions to the
// module (module.cpp calls them in order): errors first, since the others raise them.
#pragma once
#include <pybind11/pybind11.h>

namespace fieldvol_py {

void bindErrors(pybind11::module_& m);      // errors.cpp: SceneError, the translators
void bindScene(pybind11::module_& m);       // scene.cpp: Scene, Object
void bindEvaluation(pybind11::module_& m);  // evaluation.cpp: Field (batch, bounds, gradient)
void bindVoxelize(pybind11::module_& m);    // voxelize.cpp: voxelize()
void bindRender(pybind11::module_& m);      // render.cpp: render()
void bindImages(pybind11::module_& m);      // images.cpp: read_image(), write_image()

}  // namespace fieldvol_py
