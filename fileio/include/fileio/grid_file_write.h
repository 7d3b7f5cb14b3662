// Writing grids to a file in the format its name asks for: ".nvdb" (any case) is
// NanoVDB (nanovdb_write.h), anything else OpenVDB's .vdb (vdb_write.h). Both are
// written atomically. Used by `voxelize` and `vdbtools convert`.
//
// OpenVDB types: include only from translation units that already use OpenVDB.
#pragma once
#include <openvdb/openvdb.h>

#include <cstdint>
#include <optional>
#include <string>

namespace fileio {

// Fails early (before any work) when `outPath` cannot be written: a .nvdb in a build
// without NanoVDB support, or any reason of checkWritable (atomic_write.h). Throws
// std::runtime_error naming the path.
void checkGridFileWritable(const std::string& outPath);

// Writes `grids` to `outPath` atomically: a .nvdb gets the grids as NanoVDB (the file
// metadata `meta` is lost, nanovdb_write.h says what else; `compression` must be
// unset), any other name a .vdb with `meta` and `compression` (writeVdbAtomically).
// Throws std::runtime_error ("cannot write 'outPath': ...").
void writeGridFileAtomically(const openvdb::GridPtrVec& grids, const openvdb::MetaMap& meta,
                             const std::string& outPath,
                             std::optional<uint32_t> compression = std::nullopt);

}  // namespace fileio
