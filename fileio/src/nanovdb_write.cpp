// .nvdb output (nanovdb_write.h): each grid converted by nanovdb::openToNanoVDB (in
// parallel inside, before the output is touched), then all of them written in one
// segment by nanovdb::io::writeGrids into the atomic writer's stream. The only
// translation unit that includes NanoVDB; without it (FIELDVOL_HAVE_NANOVDB unset) the
// writer refuses.
#include "fileio/nanovdb_write.h"

#include "fileio/atomic_write.h"

#include <cctype>
#include <stdexcept>

#if FIELDVOL_HAVE_NANOVDB
#include <nanovdb/util/IO.h>
#include <nanovdb/util/OpenToNanoVDB.h>

#include <vector>
#endif

namespace fileio {

bool isNanoVdbPath(const std::string& path) {
  static const char kExt[] = ".nvdb";
  const size_t n = sizeof kExt - 1;
  if (path.size() < n) return false;
  for (size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(path[path.size() - n + i])) != kExt[i]) return false;
  return true;
}

bool nanoVdbSupported() { return FIELDVOL_HAVE_NANOVDB != 0; }

void checkNanoVdbSupported(const std::string& path) {
  if (!nanoVdbSupported())
    throw std::runtime_error("'" + path + "': cannot write NanoVDB (.nvdb): built without "
                             "NanoVDB support (install libnanovdb-dev and rebuild, or write "
                             ".vdb)");
}

void writeNanoVdbAtomically(const openvdb::GridPtrVec& grids, const std::string& outPath) {
  try {
    checkNanoVdbSupported(outPath);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("cannot write " + std::string(e.what()));
  }
#if FIELDVOL_HAVE_NANOVDB
  std::vector<nanovdb::GridHandle<nanovdb::HostBuffer>> handles;
  handles.reserve(grids.size());
  for (const openvdb::GridBase::Ptr& g : grids) {
    try {
      handles.push_back(nanovdb::openToNanoVDB(g));
    } catch (const std::exception& e) {
      throw std::runtime_error("cannot write '" + outPath + "': grid '" + g->getName() +
                               "' (" + g->type() + ") cannot be converted to NanoVDB: " +
                               e.what());
    }
  }
  writeAtomically(outPath, [&](std::ostream& os) {
    nanovdb::io::writeGrids<nanovdb::HostBuffer, std::vector>(os, handles, nanovdb::io::Codec::NONE);
  });
#else
  (void)grids;
#endif
}

}  // namespace fileio
