// Atomic .vdb output (vdb_write.h), shared by `voxelize`, `vdbtools convert` and
// `vdbtools import`: OpenVDB's archive writer on the stream of the atomic writer
// (atomic_write.h).
#include "fileio/vdb_write.h"

#include "fileio/atomic_write.h"

namespace fileio {

namespace {

// OpenVDB's io::File::write opens its own stream and never checks it after writing
// (a full disk gives a truncated file). The archive writer on a stream of ours, with
// grid offsets (seekable) exactly as io::File writes them, lets us check.
class CheckedArchive : public openvdb::io::Archive {
 public:
  void writeTo(std::ostream& os, const openvdb::GridPtrVec& grids,
               const openvdb::MetaMap& meta) const {
    write(os, grids, /*seekable=*/true, meta);
  }
};

}  // namespace

void checkVdbWritable(const std::string& outPath) { checkWritable(outPath); }

void writeVdbAtomically(const openvdb::GridPtrVec& grids, const openvdb::MetaMap& meta,
                        const std::string& outPath, std::optional<uint32_t> compression) {
  writeAtomically(outPath, [&](std::ostream& os) {
    CheckedArchive archive;
    if (compression) archive.setCompression(*compression);
    archive.writeTo(os, grids, meta);
  });
}

}  // namespace fileio
