// A trial read of a .vdb file in a child process, so that no file can crash, hang or
// exhaust the reading process. OpenVDB's reader trusts what a file declares: a flipped
// bit in a node mask, a compressed size or a type name can make it crash (SIGSEGV, or
// SIGABRT from an assertion), loop or allocate without bound, and no exception handler
// can catch that. The child reads every grid exactly as readVdbFile does (delay-loaded,
// then every leaf buffer), under a memory limit and a time limit; the parent reads the
// file only when the child succeeded, so it runs the same code on the same bytes.
//
// Costs one more read of the file, its leaves read serially in the child: `vdbtools info`
// on a 300 KB file takes 0.05 s with it as without (not measured on large files).
// OpenVDB types: none here.
#pragma once
#include <string>

namespace fileio {

// Throws std::runtime_error naming the file, and the grid being read when it failed:
// "'F': corrupt OpenVDB file: reading grid 'density' crashed OpenVDB's reader
// (SIGSEGV)", "... took longer than 10 s", "... needs more than 1.0 GiB of memory", or
// OpenVDB's own exception text after "reading grid 'density': ".
void trialReadVdbFile(const std::string& path);

}  // namespace fileio
