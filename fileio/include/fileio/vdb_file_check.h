// A structural check of a .vdb file before OpenVDB reads it. OpenVDB's reader trusts
// the lengths stored in the file: a truncated or corrupt file can make it allocate
// gigabytes and run for minutes. This walks the header, the file metadata, the grid
// descriptors and each grid's head (compression flags, metadata, transform type) with no
// OpenVDB code, checking every length and offset against the file's size, and throws a
// clear std::runtime_error naming the file otherwise. What it does not walk (topology,
// leaf buffers) the trial read in a child process covers (vdb_trial_read.h).
#pragma once
#include <string>

namespace fileio {

void checkVdbFile(const std::string& path);

}  // namespace fileio
