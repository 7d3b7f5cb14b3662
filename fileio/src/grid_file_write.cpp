// The choice of grid file format by the output's name (grid_file_write.h).
#include "fileio/grid_file_write.h"

#include "fileio/atomic_write.h"
#include "fileio/nanovdb_write.h"
#include "fileio/vdb_write.h"

#include <stdexcept>

namespace fileio {

void checkGridFileWritable(const std::string& outPath) {
  if (isNanoVdbPath(outPath)) checkNanoVdbSupported(outPath);
  checkWritable(outPath);
}

void writeGridFileAtomically(const openvdb::GridPtrVec& grids, const openvdb::MetaMap& meta,
                             const std::string& outPath, std::optional<uint32_t> compression) {
  if (!isNanoVdbPath(outPath)) return writeVdbAtomically(grids, meta, outPath, compression);
  if (compression)
    throw std::runtime_error("cannot write '" + outPath +
                             "': OpenVDB compression options do not apply to NanoVDB (.nvdb)");
  writeNanoVdbAtomically(grids, outPath);
}

}  // namespace fileio
