// Writing a .vdb file atomically: shared by `voxelize`, `vdbtools convert` and `import`
// (through grid_file_write.h, which also writes .nvdb).
//
// The grids go to a temporary file in the output's directory, which is checked for
// write errors, flushed to disk and renamed over `outPath` (atomic_write.h). On any
// error, and on SIGINT, SIGTERM, SIGHUP or SIGQUIT while writing (temp_file_guard.h),
// the temporary file is removed: `outPath` is either the complete new file or untouched.
//
// OpenVDB types: include only from translation units that already use OpenVDB
// (voxelizer.h stays free of them).
#pragma once
#include <openvdb/openvdb.h>

#include <cstdint>
#include <optional>
#include <string>

namespace fileio {

// Fails early (before any work) when `outPath` cannot be created: empty, a directory,
// a missing or unwritable directory, an existing FIFO, device or other non-regular
// file (output_path.h). Throws std::runtime_error naming the path.
void checkVdbWritable(const std::string& outPath);

// Writes `grids` and the file metadata `meta` to `outPath` atomically (see above), with
// `compression` (openvdb::io::COMPRESS_* flags) when given, else OpenVDB's default.
// Grids are written as their own saveFloatAsHalf() says. Throws std::runtime_error
// ("cannot write 'outPath': ...").
void writeVdbAtomically(const openvdb::GridPtrVec& grids, const openvdb::MetaMap& meta,
                        const std::string& outPath,
                        std::optional<uint32_t> compression = std::nullopt);

}  // namespace fileio
