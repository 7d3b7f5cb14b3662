// Checks every tool makes on an output path before any work, so that writing a result
// can never destroy something that is not a previous result: an existing path that is
// not a regular file (a FIFO, a device node such as /dev/null, a socket, a directory)
// is refused rather than replaced by the atomic rename, and so is an output that is
// the same file as one of the run's inputs (`voxelize s.cvg -o s.cvg`). And the one
// check on an input path: it must not be a FIFO, a device or a directory (reading a FIFO
// blocks, /dev/zero never ends). Plain C++.
#pragma once
#include <string>
#include <vector>

namespace fileio {

// Throws std::runtime_error "output 'PATH': it exists and is a FIFO / a device / ...;
// refusing to replace it" when PATH exists and is not a regular file (symbolic links
// are followed: the rename would replace the link, not its target, but a link to a
// device is refused all the same).
void checkReplaceable(const std::string& path);

// Throws std::runtime_error "output 'PATH' is the input 'IN': refusing to overwrite it"
// when PATH names the same existing file as one of `inputs` (empty entries ignored).
void checkNotAnInput(const std::string& path, const std::vector<std::string>& inputs);

// Throws std::runtime_error "input 'PATH': it is a FIFO / a character device / ...;
// expected a regular file" when PATH exists and is not a regular file (a missing file is
// left to the reader, whose message names it).
void checkInputFile(const std::string& path);

}  // namespace fileio
