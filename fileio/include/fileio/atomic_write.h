// Writing a file atomically: the temporary file beside the output, written, checked,
// flushed to disk and renamed over it. Shared by the grid writers (vdb_write.h,
// nanovdb_write.h); plain C++ and POSIX.
//
// The temporary file is ".NAME.tmp.XXXXXX" in the output's directory (mkstemp), given
// mode 0666 & ~umask like any file the user writes. It is checked for write errors
// (disk full, file size limit: SIGXFSZ is ignored while writing so they surface as
// errors), fsync'ed and renamed over `outPath`. On any error, and on SIGINT, SIGTERM,
// SIGHUP or SIGQUIT while writing (temp_file_guard.h), it is removed: `outPath` is
// either the complete new file or untouched.
#pragma once
#include <functional>
#include <ostream>
#include <string>

namespace fileio {

// Fails early (before any work) when `outPath` cannot be created: empty, a directory,
// a missing or unwritable directory, an existing FIFO, device or other non-regular
// file (output_path.h). Creates and removes a temporary file to find out. Throws
// std::runtime_error naming the path.
void checkWritable(const std::string& outPath);

// Writes `outPath` atomically (above): `write` fills a seekable binary stream on the
// temporary file; an exception from it, or a stream error after it, leaves `outPath`
// untouched. Throws std::runtime_error ("cannot write 'outPath': ...").
void writeAtomically(const std::string& outPath, const std::function<void(std::ostream&)>& write);

}  // namespace fileio
