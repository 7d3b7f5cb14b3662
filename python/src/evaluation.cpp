// bindEvaluation (bindings.h): fieldvol.Field, one field of a scene compiled once (a
// libfield Program and its Tape, as the renderer and the voxeliser compile them) and
// evaluated on NumPy arrays with no per-point Python call: values at points (the batch
// evaluator), enclosures over boxes (the interval evaluator) and gradients (the
// forward-mode gradient evaluator). Large arrays are split over TBB's threads with the
// GIL released; Ctrl-C is polled between blocks. Also Object.field and Object.evaluate.
#include "bindings.h"
#include "errors.h"
#include "interrupt.h"
#include "numpy_points.h"
#include "scene.h"

#include "field/batch_eval.h"
#include "field/gradient_eval.h"
#include "field/interval_eval.h"
#include "field/program.h"
#include "field/tape.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <memory>

namespace py = pybind11;

namespace fieldvol_py {

namespace {

struct Field {
  SceneRef ref;  // keeps the scene's datasets alive
  std::string name;
  std::shared_ptr<const field::Program> program;
  std::shared_ptr<const field::Tape> tape;
};

Field compileField(const SceneRef& ref, field::NodeId node, const std::string& name) {
  auto lock = ref->lock();
  Field f{ref, name, nullptr, nullptr};
  auto prog = std::make_shared<field::Program>(field::Program::compile(*ref->scene.dag, node));
  f.tape = std::make_shared<field::Tape>(field::Tape::compile(*prog));
  f.program = std::move(prog);
  return f;
}

Field objectField(const SceneObject& o, const std::string& attr) {
  const field::SpatialObject& obj = o.object();
  const std::string name = o.name.empty() ? attr : o.name + "." + attr;
  if (attr == "opacity") return compileField(o.ref, obj.opacity, name);
  if (!obj.has(attr) && !field::isStandardAttribute(attr)) {
    std::string list = "opacity";
    for (const auto& kv : obj.attributes) list += ", " + kv.first;
    throw ArgumentError(o.label() + " has no field '" + attr + "' (it sets: " + list +
                        "; unset standard attributes are their constant defaults)");
  }
  field::NodeId node;
  {
    auto lock = o.ref->lock();
    node = obj.getOrDefault(*o.ref->scene.dag, attr);  // a constant when unset
  }
  return compileField(o.ref, node, name);
}

// Runs body(first, count) over [0, n) in blocks of `block` points, in parallel above a
// few blocks, with the GIL released and Ctrl-C polled between blocks.
template <class Body>
void forBlocks(size_t n, size_t block, Body&& body) {
  Interruptible stop;
  py::gil_scoped_release nogil;
  const size_t blocks = (n + block - 1) / block;
  auto run = [&](size_t b) {
    stop.poll();
    const size_t first = b * block;
    body(first, std::min(block, n - first));
  };
  if (blocks <= 4) {
    for (size_t b = 0; b < blocks; ++b) run(b);
  } else {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t b = r.begin(); b != r.end(); ++b) run(b);
    });
  }
}

constexpr size_t kBlock = 4096;  // points per task

py::array_t<float> values(const Field& f, const py::handle& points) {
  PointArray p(points, "points");
  const size_t n = p.size();
  py::array_t<float> out{py::ssize_t(n)};
  float* o = out.mutable_data();
  forBlocks(n, kBlock, [&](size_t first, size_t count) {
    field::BatchEvaluator ev(*f.tape);
    constexpr size_t L = field::BatchEvaluator::kLanes;
    float x[L], y[L], z[L];
    for (size_t i = 0; i < count; i += L) {
      const size_t m = std::min(L, count - i);
      p.read(first + i, m, x, y, z);
      ev.eval(x, y, z, o + first + i, m);
    }
  });
  return out;
}

py::tuple gradient(const Field& f, const py::handle& points) {
  PointArray p(points, "points");
  const size_t n = p.size();
  py::array_t<float> value{py::ssize_t(n)};
  py::array_t<float> grad({py::ssize_t(n), py::ssize_t(3)});
  float* v = value.mutable_data();
  float* g = grad.mutable_data();
  forBlocks(n, kBlock, [&](size_t first, size_t count) {
    field::GradientEvaluator ev(*f.tape);
    constexpr size_t L = field::GradientEvaluator::kLanes;
    float x[L], y[L], z[L], dx[L], dy[L], dz[L];
    for (size_t i = 0; i < count; i += L) {
      const size_t m = std::min(L, count - i);
      p.read(first + i, m, x, y, z);
      ev.eval(x, y, z, v + first + i, dx, dy, dz, m);
      float* gi = g + 3 * (first + i);
      for (size_t k = 0; k < m; ++k) {
        gi[3 * k] = dx[k];
        gi[3 * k + 1] = dy[k];
        gi[3 * k + 2] = dz[k];
      }
    }
  });
  return py::make_tuple(value, grad);
}

py::tuple bounds(const Field& f, const py::handle& loObj, const py::handle& hiObj) {
  PointArray lo(loObj, "lo"), hi(hiObj, "hi");
  const size_t n = lo.size();
  if (hi.size() != n)
    throw ArgumentError("lo and hi must hold as many boxes: " + std::to_string(n) + " and " +
                        std::to_string(hi.size()));
  for (size_t i = 0; i < n; ++i) {
    double a[3], b[3];
    lo.point(i, a);
    hi.point(i, b);
    for (int d = 0; d < 3; ++d)
      if (!(a[d] <= b[d]))
        throw ArgumentError("box " + std::to_string(i) + ": lo must be <= hi on every axis (axis " +
                            "xyz"[d] + ": " + std::to_string(a[d]) + " > " + std::to_string(b[d]) + ")");
  }
  py::array_t<double> outLo{py::ssize_t(n)}, outHi{py::ssize_t(n)};
  double* ol = outLo.mutable_data();
  double* oh = outHi.mutable_data();
  forBlocks(n, 256, [&](size_t first, size_t count) {
    field::IntervalEvaluator ev(*f.program);
    for (size_t i = first; i < first + count; ++i) {
      field::Box box;
      lo.point(i, box.lo);
      hi.point(i, box.hi);
      const field::Interval r = ev.eval(box);
      ol[i] = r.lo;
      oh[i] = r.hi;
    }
  });
  return py::make_tuple(outLo, outHi);
}

// Object.evaluate(points, fields): an (N, k) float32 array, column j the j-th field.
py::array_t<float> evaluateMany(const SceneObject& o, const py::handle& points,
                                const std::vector<std::string>& names) {
  if (names.empty()) throw ArgumentError("fields: give at least one field name");
  std::vector<Field> fields;
  for (const std::string& a : names) fields.push_back(objectField(o, a));
  PointArray p(points, "points");
  const size_t n = p.size(), k = fields.size();
  py::array_t<float> out({py::ssize_t(n), py::ssize_t(k)});
  float* o2 = out.mutable_data();
  forBlocks(n, kBlock, [&](size_t first, size_t count) {
    std::vector<std::unique_ptr<field::BatchEvaluator>> evs;
    for (const Field& f : fields) evs.push_back(std::make_unique<field::BatchEvaluator>(*f.tape));
    constexpr size_t L = field::BatchEvaluator::kLanes;
    float x[L], y[L], z[L], v[L];
    for (size_t i = 0; i < count; i += L) {
      const size_t m = std::min(L, count - i);
      p.read(first + i, m, x, y, z);
      for (size_t j = 0; j < k; ++j) {
        evs[j]->eval(x, y, z, v, m);
        float* col = o2 + (first + i) * k + j;
        for (size_t q = 0; q < m; ++q) col[q * k] = v[q];
      }
    }
  });
  return out;
}

}  // namespace

void bindEvaluation(py::module_& m) {
  py::class_<Field>(m, "Field",
                    "One field of a scene, compiled once: values at points, enclosures "
                    "over boxes, gradients. Points are (N, 3) arrays (float32 and float64 "
                    "are read in place; the evaluators compute in float32).")
      .def_readonly("name", &Field::name)
      .def("values", &values, py::arg("points"),
           "The field at each point: an (N,) float32 array (NaN read as 0, +-inf as "
           "+-FLT_MAX, as the renderer and voxeliser read them).")
      .def("__call__", &values, py::arg("points"))
      .def("bounds", &bounds, py::arg("lo"), py::arg("hi"),
           "Interval bounds over the boxes [lo[i], hi[i]] ((N, 3) arrays): (min, max) as "
           "two (N,) float64 arrays that enclose every value in each box.")
      .def("gradient", &gradient, py::arg("points"),
           "Values and exact gradients (forward-mode AD): ((N,) float32, (N, 3) float32).")
      .def_property_readonly("instructions", [](const Field& f) { return f.program->size(); },
                             "Instructions of the field's program.")
      .def("__repr__", [](const Field& f) {
        return "<fieldvol.Field '" + f.name + "' (" + std::to_string(f.program->size()) + " instructions)>";
      });

  auto scene = py::reinterpret_borrow<py::class_<PyScene>>(m.attr("Scene"));
  scene.def(
      "field",
      [](const PyScene& s, const std::string& name) {
        auto it = s.ref->scene.fields.find(name);
        if (it == s.ref->scene.fields.end()) {
          std::string list;
          for (const auto& kv : s.ref->scene.fields) list += (list.empty() ? "" : ", ") + kv.first;
          throw ArgumentError("the scene has no named field '" + name + "' (fields: " +
                              (list.empty() ? "none" : list) + ")");
        }
        return compileField(s.ref, it->second, name);
      },
      py::arg("name"), "A named field of the scene (`field NAME = ...`).");

  auto object = py::reinterpret_borrow<py::class_<SceneObject>>(m.attr("Object"));
  object.def("field", &objectField, py::arg("name") = "opacity",
             "The object's field NAME: 'opacity', an attribute it sets, or an unset "
             "standard attribute (its constant default).");
  object.def("evaluate", &evaluateMany, py::arg("points"), py::arg("fields"),
             "Several fields at once: an (N, len(fields)) float32 array.");
}

}  // namespace fieldvol_py
