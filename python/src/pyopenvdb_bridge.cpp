// toPyopenvdb (pyopenvdb_bridge.h): Boost.Python's to-Python converters, which importing
// pyopenvdb registers for FloatGrid::Ptr and Vec3SGrid::Ptr, applied to our grids.
#include "pyopenvdb_bridge.h"

#include <boost/python.hpp>
#include <openvdb/openvdb.h>

namespace fieldvol_py {

bool canMakePyopenvdbGrids() { return true; }

PyObject* toPyopenvdb(const openvdb::GridBase::Ptr& grid) {
  namespace bp = boost::python;
  PyObject* mod = PyImport_ImportModule("pyopenvdb");  // registers the converters
  if (!mod) return nullptr;
  Py_DECREF(mod);
  try {
    bp::object o;
    if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(grid)) o = bp::object(f);
    else if (auto v = openvdb::gridPtrCast<openvdb::Vec3SGrid>(grid)) o = bp::object(v);
    else {
      PyErr_Format(PyExc_TypeError, "grid '%s' of type %s has no pyopenvdb type here",
                   grid->getName().c_str(), grid->type().c_str());
      return nullptr;
    }
    return bp::incref(o.ptr());
  } catch (const bp::error_already_set&) {
    return nullptr;  // the Python error is set
  }
}

}  // namespace fieldvol_py
