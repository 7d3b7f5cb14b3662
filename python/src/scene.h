// The Python side's handle on a loaded scene, shared by the Scene, Object and Field
// objects made from it and held by every run on it (scene.cpp binds the classes).
#pragma once
#include "field/scene.h"

#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <string>

namespace fieldvol_py {

struct SceneHandle {
  field::Scene scene;
  bool overridesGiven = false;  // loaded with params (render warns as for `--set`)
  // Compiling a field, voxelising and rendering add nodes to scene.dag: one at a time.
  // Taken with the GIL released (lock()), so a run holding it can still poll for Ctrl-C.
  std::mutex mutex;
  std::unique_lock<std::mutex> lock();
};
using SceneRef = std::shared_ptr<SceneHandle>;

// A Python `fieldvol.Scene` (the class bound in scene.cpp).
struct PyScene {
  SceneRef ref;
};

// A spatial object of a scene: a named object, or the scene's root (`name` empty).
struct SceneObject {
  SceneRef ref;
  std::string name;
  const field::SpatialObject& object() const;
  std::string label() const;  // "object 'ball'" or "the scene's root object"
};

}  // namespace fieldvol_py
