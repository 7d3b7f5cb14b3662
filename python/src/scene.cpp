// bindScene (bindings.h): fieldvol.Scene (load, parse; what the scene holds) and
// fieldvol.Object (a spatial object: its fields by name). Scenes load through libfield
// (field::loadScene / parseScene) exactly as the CLIs load them; a scene error raises
// fieldvol.SceneError with its file, line and column (errors.cpp).
#include "scene.h"

#include "args.h"
#include "bindings.h"
#include "errors.h"
#include "fileio/output_path.h"

#include <pybind11/stl.h>

namespace py = pybind11;

namespace fieldvol_py {

std::unique_lock<std::mutex> SceneHandle::lock() {
  py::gil_scoped_release nogil;
  return std::unique_lock<std::mutex>(mutex);
}

const field::SpatialObject& SceneObject::object() const {
  if (name.empty()) return ref->scene.root;
  return ref->scene.objects.at(name);
}

std::string SceneObject::label() const {
  return name.empty() ? "the scene's root object" : "object '" + name + "'";
}

namespace {

// params={"r": 0.5, "name": "text"} as the CLI's --set name=value overrides: numbers
// by their shortest round-trip repr (the same double back), strings as they are.
field::ParamOverrides overridesFrom(const py::object& params) {
  field::ParamOverrides ov;
  if (params.is_none()) return ov;
  if (!py::isinstance<py::dict>(params))
    throw py::type_error("params must be a dict of name: value");
  for (auto item : py::reinterpret_borrow<py::dict>(params)) {
    if (!py::isinstance<py::str>(item.first)) throw py::type_error("params: names must be strings");
    const std::string name = item.first.cast<std::string>();
    const py::handle v = item.second;
    std::string text;
    if (py::isinstance<py::bool_>(v))
      throw py::type_error("params['" + name + "']: expected a number or a string, got a bool");
    else if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v))
      text = py::repr(py::float_(py::reinterpret_borrow<py::object>(v))).cast<std::string>();
    else if (py::isinstance<py::str>(v))
      text = v.cast<std::string>();
    else
      throw py::type_error("params['" + name + "']: expected a number or a string");
    field::parseOverride(name + "=" + text, ov);
  }
  return ov;
}

// fields={"F": "F.vdb"} as the CLI's --field F=F.vdb overrides, added to `ov`.
void addFieldOverrides(const py::object& fields, field::ParamOverrides& ov) {
  if (fields.is_none()) return;
  if (!py::isinstance<py::dict>(fields))
    throw py::type_error("fields must be a dict of field name: .vdb path");
  for (auto item : py::reinterpret_borrow<py::dict>(fields)) {
    if (!py::isinstance<py::str>(item.first)) throw py::type_error("fields: names must be strings");
    const std::string name = item.first.cast<std::string>();
    const std::string what = "fields['" + name + "']";
    const std::string file = pathArg(item.second, what.c_str());
    field::parseFieldOverride(name + "=" + file, ov);
  }
}

PyScene makeScene(field::Scene&& scene, bool overridesGiven) {
  auto h = std::make_shared<SceneHandle>();
  h->scene = std::move(scene);
  h->overridesGiven = overridesGiven;
  return PyScene{h};
}

PyScene load(const py::object& pathObj, const py::object& params, const py::object& fields) {
  const std::string path = pathArg(pathObj, "path");
  field::ParamOverrides ov = overridesFrom(params);
  addFieldOverrides(fields, ov);
  field::Scene s;
  {
    py::gil_scoped_release nogil;
    fileio::checkInputFile(path);  // a FIFO or a device would block or never end
    s = field::loadScene(path, ov);
  }
  return makeScene(std::move(s), !ov.empty());
}

PyScene parse(const std::string& text, const py::object& params, const std::string& path,
              const py::object& fields) {
  field::ParamOverrides ov = overridesFrom(params);
  addFieldOverrides(fields, ov);
  field::Scene s;
  {
    py::gil_scoped_release nogil;
    s = field::parseScene(path, text, ov);
  }
  return makeScene(std::move(s), !ov.empty());
}

py::object vec(const field::Vec3& v) { return py::make_tuple(v.x, v.y, v.z); }

template <class Map>
std::vector<std::string> keys(const Map& m) {
  std::vector<std::string> names;
  for (const auto& kv : m) names.push_back(kv.first);
  return names;
}

}  // namespace

void bindScene(py::module_& m) {
  py::class_<PyScene>(m, "Scene",
                      "A parsed and elaborated .cvg scene (Scene.load, Scene.parse): its "
                      "objects and named fields, params, camera and render settings.")
      .def_static("load", &load, py::arg("path"), py::arg("params") = py::none(),
                  py::arg("fields") = py::none(),
                  "Load a .cvg file. params: {name: value} overrides of the scene's "
                  "`param`s (the CLI's --set); fields: {name: 'F.vdb'}, each `field name` "
                  "read from the float grid `name` of the file (the CLI's --field; "
                  "voxelize(..., store_fields=[name]) writes it). Raises SceneError (file, "
                  "line, column).")
      .def_static("parse", &parse, py::arg("text"), py::arg("params") = py::none(),
                  py::arg("path") = "<string>", py::arg("fields") = py::none(),
                  "Parse scene text; `path` names it in errors and is where relative "
                  "includes and data files are looked for; params and fields as for load.")
      .def_property_readonly("path", [](const PyScene& s) { return s.ref->scene.path; })
      .def_property_readonly("files", [](const PyScene& s) { return s.ref->scene.files; })
      .def_property_readonly("warnings", [](const PyScene& s) { return s.ref->scene.warnings; })
      .def_property_readonly("params", [](const PyScene& s) { return s.ref->scene.params; })
      .def_property_readonly("objects", [](const PyScene& s) { return keys(s.ref->scene.objects); },
                             "Names of the scene's objects.")
      .def_property_readonly("fields", [](const PyScene& s) { return keys(s.ref->scene.fields); },
                             "Names of the scene's named fields (`field F = ...`).")
      .def_property_readonly("root", [](const PyScene& s) { return SceneObject{s.ref, ""}; },
                             "The scene's root object (`scene = ...`, else the union of all).")
      .def("object",
           [](const PyScene& s, const std::string& name) {
             if (!s.ref->scene.objects.count(name)) {
               std::string list;
               for (const auto& kv : s.ref->scene.objects) list += (list.empty() ? "" : ", ") + kv.first;
               throw ArgumentError("the scene has no object '" + name + "' (objects: " +
                                   (list.empty() ? "none" : list) + ")");
             }
             return SceneObject{s.ref, name};
           },
           py::arg("name"))
      .def_property_readonly("camera",
                             [](const PyScene& s) {
                               const field::Camera& c = s.ref->scene.camera;
                               py::dict d;
                               d["eye"] = vec(c.eye);
                               d["look_at"] = vec(c.lookAt);
                               d["up"] = vec(c.up);
                               d["fov"] = c.fov;
                               return d;
                             })
      .def_property_readonly("bounds",
                             [](const PyScene& s) -> py::object {
                               const field::RenderSettings& r = s.ref->scene.render;
                               if (!r.hasBounds) return py::none();
                               return py::make_tuple(vec(r.boundsMin), vec(r.boundsMax));
                             },
                             "The render block's bounds ((x0, y0, z0), (x1, y1, z1)), or None.")
      .def_property_readonly("sampling_distance",
                             [](const PyScene& s) { return s.ref->scene.render.samplingDistance; })
      .def("__repr__", [](const PyScene& s) {
        return "<fieldvol.Scene '" + s.ref->scene.path + "' (" +
               std::to_string(s.ref->scene.objects.size()) + " objects)>";
      });

  py::class_<SceneObject>(m, "Object",
                        "A spatial object: its opacity and attribute fields "
                        "(Object.field(name)).")
      .def_property_readonly("name", [](const SceneObject& o) -> py::object {
        if (o.name.empty()) return py::none();
        return py::str(o.name);
      })
      .def_property_readonly("attributes",
                             [](const SceneObject& o) {
                               std::vector<std::string> names{"opacity"};
                               for (const auto& kv : o.object().attributes) names.push_back(kv.first);
                               return names;
                             },
                             "The fields the scene sets: opacity first, then each set attribute "
                             "(standard attributes it does not set are constants, and can be "
                             "evaluated too).")
      .def("__repr__", [](const SceneObject& o) { return "<fieldvol.Object: " + o.label() + ">"; });
}

}  // namespace fieldvol_py
