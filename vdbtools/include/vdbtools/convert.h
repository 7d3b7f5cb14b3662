// `vdbtools convert`: rewrite a .vdb file with another storage precision or
// compression, optionally keeping only some of its grids, or write its grids as NanoVDB
// (an output named .nvdb: fileio/nanovdb_write.h says what a .nvdb keeps).
//
// The input is read with fileio::readVdbFile (the structural check of
// vdb_file_check.h first, then OpenVDB; every leaf buffer is loaded before writing, so
// a corrupt input is reported as such). Grids keep their transforms, classes and
// metadata; the file metadata is kept (not in a .nvdb). The output is written by
// fileio::writeGridFileAtomically (temporary file, checks, rename): on any error it is
// left untouched. Input and output may be the same file.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace vdbtools {

struct ConvertOptions {
  // Storage of floating-point grids (float, double, vec2/3/4 s/d): Keep each grid's
  // own setting, store as half (16-bit), or as full precision.
  enum class Precision { Keep, Half, Float } precision = Precision::Keep;
  // Default: OpenVDB's default (blosc + active mask when the library has blosc, else
  // zip + active mask).
  enum class Codec { Default, None, Zip, Blosc } codec = Codec::Default;
  bool activeMask = true;          // false: without COMPRESS_ACTIVE_MASK (lossless either way)
  std::vector<std::string> grids;  // keep only these (by name); empty: all
};

struct ConvertResult {
  struct Grid {
    std::string name, type;
    bool half = false;             // written as half
  };
  std::vector<Grid> grids;         // written, in file order
  std::string compression;         // e.g. "zip + active mask"
  uint64_t bytesIn = 0, bytesOut = 0;
};

// The codec named on the command line ("none", "zip", "blosc"); throws
// std::runtime_error for other names.
ConvertOptions::Codec parseCodec(const std::string& name);

// Throws std::runtime_error naming the file: unreadable or corrupt input, a requested
// grid that is not in the file (the message lists the grids that are), a codec this
// OpenVDB build lacks, an unwritable output; for a .nvdb output also half precision, a
// codec or no active mask (options of .vdb files), a build without NanoVDB support.
ConvertResult convertVdb(const std::string& in, const std::string& out,
                         const ConvertOptions& options);

// One line per grid and a size line, for the CLI.
std::string formatConvert(const std::string& out, const ConvertResult& result);

}  // namespace vdbtools
