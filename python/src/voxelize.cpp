// bindVoxelize (bindings.h): fieldvol.voxelize (to a .vdb file, as the voxelize CLI
// writes it) and fieldvol.voxelize_grids (the same grids in memory, as pyopenvdb grids
// sharing them), with the CLI's options as keywords. Options are checked by libvoxel
// (voxel/voxelize_request.h), exactly as for the CLI; the run releases the GIL and polls
// Ctrl-C at the voxeliser's progress points (interrupt.h), except while the file is
// written: there SIGINT removes the temporary file and ends the process, as in the CLI
// (fileio/temp_file_guard.h).
#include "args.h"
#include "bindings.h"
#include "errors.h"
#include "interrupt.h"
#include "scene.h"

#include "cli/cli_args.h"
#include "voxel/voxelize_grids.h"
#include "voxel/voxelize_request.h"

#ifdef FIELDVOL_HAVE_PYOPENVDB
#include "pyopenvdb_bridge.h"
#endif

#include <pybind11/stl.h>

#include <array>
#include <optional>

namespace py = pybind11;

namespace fieldvol_py {

namespace {

std::string keyword(const std::string& cliName) {
  std::string k = cliName;
  for (char& c : k)
    if (c == '-') c = '_';
  return k + "=";
}

struct Keywords {
  std::optional<int> res;
  std::optional<double> voxelSize, tolerance;
  std::optional<int> maxRes;
  py::object bounds, fields, maxMemory;
  bool half = false, allowNonFinite = false, sceneAxes = false;
  int threads = 0;
  py::object storeFields = py::none();
};

// A list of names, or one string of comma-separated names ('a,b,c').
std::vector<std::string> nameList(const py::object& v, const std::string& what) {
  if (py::isinstance<py::str>(v)) return cli::splitList(v.cast<std::string>());
  try {
    return v.cast<std::vector<std::string>>();
  } catch (const py::cast_error&) {
    throw py::type_error(what + " (or 'a,b,c')");
  }
}

voxel::VoxelizeSettings settingsFrom(const Keywords& k, std::vector<std::string>& warnings) {
  voxel::VoxelizeRequest rq;
  rq.resolution = k.res;
  rq.voxelSize = k.voxelSize;
  rq.tolerance = k.tolerance;
  rq.maxResolution = k.maxRes;
  rq.half = k.half;
  rq.threads = k.threads;
  rq.allowNonFinite = k.allowNonFinite;
  rq.sceneAxes = k.sceneAxes;
  rq.quiet = true;
  rq.optionName = keyword;
  rq.warn = [&](const std::string& w) { warnings.push_back(w); };
  if (!k.bounds.is_none()) {
    std::vector<double> b;
    try {
      b = k.bounds.cast<std::vector<double>>();
    } catch (const py::cast_error&) {
      throw py::type_error("bounds= must be six numbers (x0, y0, z0, x1, y1, z1)");
    }
    if (b.size() != 6) throw ArgumentError("bounds= must be six numbers (x0, y0, z0, x1, y1, z1)");
    std::array<double, 6> a;
    std::copy(b.begin(), b.end(), a.begin());
    rq.bounds = a;
  }
  if (!k.fields.is_none()) rq.fields = nameList(k.fields, "fields= must be a list of grid names");
  if (!k.storeFields.is_none())
    rq.storedFields = nameList(k.storeFields, "store_fields= must be a list of field names");
  if (!k.maxMemory.is_none()) {
    if (py::isinstance<py::str>(k.maxMemory)) {
      rq.maxMemoryBytes = cli::parseBytes("max_memory=", k.maxMemory.cast<std::string>());
    } else {
      const long long b = k.maxMemory.cast<long long>();
      if (b <= 0) throw ArgumentError("max_memory= must be a positive number of bytes");
      rq.maxMemoryBytes = uint64_t(b);
    }
  }
  return voxel::settingsFor(rq);
}

py::dict statsDict(const voxel::Stats& st) {
  py::dict d;
  d["voxel_size"] = st.voxelSize;
  d["resolution"] = st.resolution;
  d["bounds"] = py::make_tuple(py::make_tuple(st.boundsMin[0], st.boundsMin[1], st.boundsMin[2]),
                               py::make_tuple(st.boundsMax[0], st.boundsMax[1], st.boundsMax[2]));
  d["active_voxels"] = st.activeVoxels;
  d["memory_bytes"] = st.memoryBytes;
  d["seconds"] = st.seconds;
  py::list grids;
  for (const voxel::GridStats& g : st.grids) {
    py::dict gd;
    gd["name"] = g.name;
    gd["type"] = g.type;
    gd["active_voxels"] = g.activeVoxels;
    gd["active_tiles"] = g.activeTiles;
    grids.append(gd);
  }
  d["grids"] = grids;
  return d;
}

void warnAll(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings)
    if (PyErr_WarnEx(PyExc_RuntimeWarning, ("voxelize: " + w).c_str(), 2) != 0)
      throw py::error_already_set();
}

// The run with the GIL released and Ctrl-C polled; the scene locked.
template <class Run>
auto runLocked(const PyScene& s, voxel::VoxelizeSettings& settings, Run&& run) {
  auto lock = s.ref->lock();
  Interruptible stop;
  settings.options.progress = [&stop](const char*, double) { stop.poll(); };
  py::gil_scoped_release nogil;
  return run();
}

}  // namespace

void bindVoxelize(py::module_& m) {
  m.def(
      "voxelize",
      [](const PyScene& s, const py::object& pathObj, std::optional<int> res,
         std::optional<double> voxelSize, std::optional<double> tolerance,
         std::optional<int> maxRes, py::object bounds, py::object fields, bool half,
         int threads, py::object maxMemory, bool allowNonFinite, bool sceneAxes,
         py::object storeFields) {
        const std::string path = pathArg(pathObj, "path");
        std::vector<std::string> warnings;
        voxel::VoxelizeSettings settings =
            settingsFrom({res, voxelSize, tolerance, maxRes, bounds, fields, maxMemory, half,
                          allowNonFinite, sceneAxes, threads, storeFields},
                         warnings);
        const voxel::ToleranceStats ts = runLocked(s, settings, [&] {
          return voxel::runVoxelize(s.ref->scene, settings, path);
        });
        if (settings.byTolerance && !ts.met)
          warnings.push_back("tolerance= not met: " + ts.capReason +
                             "; wrote the finest grid built (resolution " +
                             std::to_string(ts.stats.resolution) + ")");
        for (const voxel::NonFiniteReport& r : ts.stats.nonFinite)
          warnings.push_back("field '" + r.field + "' produced " + std::to_string(r.count) +
                             " non-finite values; " + r.replacement);
        warnings.insert(warnings.end(), ts.stats.warnings.begin(), ts.stats.warnings.end());
        warnAll(warnings);
        py::dict d = statsDict(ts.stats);
        if (settings.byTolerance) {
          d["tolerance_met"] = ts.met;
          py::dict errs;
          for (const voxel::ErrorStats& e : ts.errors) errs[py::str(e.quantity)] = e.rms;
          d["rms_errors"] = errs;
        }
        return d;
      },
      py::arg("scene"), py::arg("path"), py::kw_only(), py::arg("res") = py::none(),
      py::arg("voxel_size") = py::none(), py::arg("tolerance") = py::none(),
      py::arg("max_res") = py::none(), py::arg("bounds") = py::none(),
      py::arg("fields") = py::none(), py::arg("half") = false, py::arg("threads") = 0,
      py::arg("max_memory") = py::none(), py::arg("allow_nonfinite") = false,
      py::arg("scene_axes") = false, py::arg("store_fields") = py::none(),
      "Voxelise the scene to the .vdb file `path` as `voxelize SCENE -o PATH` does (the "
      "same file; written atomically), with the CLI's options as keywords: res, "
      "voxel_size, tolerance (with max_res), bounds (x0, y0, z0, x1, y1, z1), fields "
      "(grid names), half, threads, max_memory (bytes or '4G'), allow_nonfinite, "
      "scene_axes, store_fields (scene fields written as grids of their own values, for "
      "Scene.load(..., fields={name: path})). "
      "Returns the statistics as a dict; warnings go to Python's warnings.");

  m.def(
      "voxelize_grids",
      [](const PyScene& s, std::optional<int> res, std::optional<double> voxelSize,
         py::object bounds, py::object fields, int threads, py::object maxMemory,
         bool allowNonFinite, bool sceneAxes) -> py::tuple {
#ifndef FIELDVOL_HAVE_PYOPENVDB
        throw py::import_error(
            "voxelize_grids: this fieldvol was built without Boost.Python / pyopenvdb.h "
            "(apt-get install libboost-python-dev, then rebuild); use voxelize(scene, path)");
#else
        py::module_::import("pyopenvdb");  // ImportError now, before any work
        std::vector<std::string> warnings;
        voxel::VoxelizeSettings settings =
            settingsFrom({res, voxelSize, std::nullopt, std::nullopt, bounds, fields, maxMemory,
                          false, allowNonFinite, sceneAxes, threads},
                         warnings);
        voxel::VoxelizedGrids out = runLocked(s, settings, [&] {
          return voxel::voxelizeToGrids(s.ref->scene, settings.options);
        });
        for (const voxel::NonFiniteReport& r : out.stats.nonFinite)
          warnings.push_back("field '" + r.field + "' produced " + std::to_string(r.count) +
                             " non-finite values; " + r.replacement);
        warnAll(warnings);
        py::list grids;
        for (const openvdb::GridBase::Ptr& g : out.grids) {
          PyObject* o = toPyopenvdb(g);
          if (!o) throw py::error_already_set();
          grids.append(py::reinterpret_steal<py::object>(o));
        }
        return py::make_tuple(grids, statsDict(out.stats));
#endif
      },
      py::arg("scene"), py::kw_only(), py::arg("res") = py::none(),
      py::arg("voxel_size") = py::none(), py::arg("bounds") = py::none(),
      py::arg("fields") = py::none(), py::arg("threads") = 0,
      py::arg("max_memory") = py::none(), py::arg("allow_nonfinite") = false,
      py::arg("scene_axes") = false,
      "Voxelise the scene to grids in memory: (list of pyopenvdb grids, statistics). The "
      "grids are those voxelize() writes (names, values, transform, metadata), shared "
      "with pyopenvdb, not copied; pyopenvdb.write(path, grids) writes them. Needs "
      "pyopenvdb (apt-get install python3-openvdb). No tolerance= (write a file for that).");
}

}  // namespace fieldvol_py
