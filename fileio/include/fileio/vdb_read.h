// Reading a whole .vdb file with the structural check (vdb_file_check.h) and the trial
// read in a child process (vdb_trial_read.h) first, and OpenVDB's errors turned into
// messages that name the file. OpenVDB types: include
// only from translation units that already use OpenVDB.
#pragma once
#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>

namespace fileio {

struct VdbContents {
  openvdb::GridPtrVecPtr grids;
  openvdb::MetaMap::Ptr metadata;  // file-level
  uint32_t fileVersion = 0;        // the file format version (OpenVDB 10 writes 224)
  std::string libraryVersion;      // "10.0": the OpenVDB library that wrote the file
};

// Initialises OpenVDB once. Throws std::runtime_error naming the file.
VdbContents readVdbFile(const std::string& path);

}  // namespace fileio
