// readVdbFile (vdb_read.h): the structural check, the trial read in a child process
// (vdb_trial_read.h), then OpenVDB's reader, its errors turned into messages that name
// the file. The file is mapped, not copied: OpenVDB would otherwise copy every file under
// 500 MB to $TMPDIR first (setCopyMaxBytes), dying when $TMPDIR is full or `ulimit -f`
// is low, and leaving openvdb_temp_* files behind when killed.
#include "fileio/vdb_read.h"

#include "fileio/output_path.h"
#include "fileio/vdb_file_check.h"
#include "fileio/vdb_trial_read.h"

#include <mutex>
#include <stdexcept>

namespace fileio {

VdbContents readVdbFile(const std::string& path) {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
  checkInputFile(path);  // a FIFO would block, a device never end
  checkVdbFile(path);
  trialReadVdbFile(path);
  VdbContents c;
  try {
    openvdb::io::File file(path);
    file.setCopyMaxBytes(0);
    file.open();  // delay-loaded: the readers' finite checks load the leaves in parallel
    c.grids = file.getGrids();
    c.metadata = file.getMetadata();
    c.fileVersion = file.fileVersion();
    c.libraryVersion = std::to_string(file.libraryVersion().first) + "." +
                       std::to_string(file.libraryVersion().second);
    file.close();
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (what.size() > 300) what = what.substr(0, 300) + "...";
    throw std::runtime_error("'" + path + "': cannot read OpenVDB file (" + what + ")");
  }
  if (!c.grids) c.grids = std::make_shared<openvdb::GridPtrVec>();
  return c;
}

}  // namespace fileio
