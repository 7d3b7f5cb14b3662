#include "vdbtools/convert.h"

#include "fileio/grid_file_write.h"
#include "fileio/grid_select.h"
#include "fileio/nanovdb_write.h"
#include "fileio/vdb_read.h"

#include <openvdb/io/Compression.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace vdbtools {

namespace {

// Value types whose storage setSaveFloatAsHalf changes (OpenVDB's RealToHalf).
bool isFloatingPoint(const openvdb::GridBase& g) {
  static const char* kTypes[] = {"float", "double", "vec2s", "vec2d", "vec3s", "vec3d",
                                 "vec4s", "vec4d"};
  const std::string t = g.valueType();
  return std::any_of(std::begin(kTypes), std::end(kTypes), [&](const char* k) { return t == k; });
}

std::string quotedList(const std::vector<std::string>& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "'" : ", '") + n + "'";
  return list.empty() ? "none" : list;
}

std::string describeCompression(uint32_t flags) {
  std::string s;
  if (flags & openvdb::io::COMPRESS_BLOSC) s = "blosc";
  else if (flags & openvdb::io::COMPRESS_ZIP) s = "zip";
  else s = "no codec";
  if (flags & openvdb::io::COMPRESS_ACTIVE_MASK) s += " + active mask";
  return s;
}

std::string fmtBytes(uint64_t b) {
  std::ostringstream o;
  o.precision(3);
  if (b < 1024) o << b << " B";
  else if (b < 1024 * 1024) o << b / 1024.0 << " KiB";
  else o << b / 1024.0 / 1024.0 << " MiB";
  return o.str();
}

}  // namespace

ConvertOptions::Codec parseCodec(const std::string& name) {
  if (name == "none") return ConvertOptions::Codec::None;
  if (name == "zip") return ConvertOptions::Codec::Zip;
  if (name == "blosc") return ConvertOptions::Codec::Blosc;
  throw std::runtime_error("--compression '" + name + "': expected none, zip or blosc");
}

ConvertResult convertVdb(const std::string& in, const std::string& out,
                         const ConvertOptions& opt) {
  // A NanoVDB output: the grids only, as 32-bit floats, uncompressed (nanovdb_write.h).
  const bool nano = fileio::isNanoVdbPath(out);
  if (nano && opt.precision == ConvertOptions::Precision::Half)
    throw std::runtime_error("--half: NanoVDB (.nvdb) output stores 32-bit floats; write a "
                             ".vdb for half floats");
  if (nano && (opt.codec != ConvertOptions::Codec::Default || !opt.activeMask))
    throw std::runtime_error("--compression and --no-active-mask apply to .vdb output, not "
                             "NanoVDB (.nvdb), which is written uncompressed");
  // The compression first: a codec this build lacks is an error before any work.
  uint32_t flags = openvdb::io::Archive::DEFAULT_COMPRESSION_FLAGS;
  if (opt.codec != ConvertOptions::Codec::Default) {
    flags &= ~uint32_t(openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_BLOSC);
    if (opt.codec == ConvertOptions::Codec::Zip) {
      if (!openvdb::io::Archive::hasZLibCompression())
        throw std::runtime_error("--compression zip: this OpenVDB library was built without "
                                 "zlib; use --compression none" +
                                 std::string(openvdb::io::Archive::hasBloscCompression() ? " or blosc" : ""));
      flags |= openvdb::io::COMPRESS_ZIP;
    } else if (opt.codec == ConvertOptions::Codec::Blosc) {
      if (!openvdb::io::Archive::hasBloscCompression())
        throw std::runtime_error(std::string("--compression blosc: this OpenVDB library (") +
                                 openvdb::getLibraryVersionString() +
                                 ") was built without blosc; use --compression zip or none");
      flags |= openvdb::io::COMPRESS_BLOSC;
    }
  }
  if (!opt.activeMask) flags &= ~uint32_t(openvdb::io::COMPRESS_ACTIVE_MASK);
  fileio::checkGridFileWritable(out);  // (IN may be OUT: an in-place conversion, written atomically)

  fileio::VdbContents contents = fileio::readVdbFile(in);
  ConvertResult res;
  std::error_code ec;
  res.bytesIn = std::filesystem::file_size(in, ec);

  // The grids to keep.
  openvdb::GridPtrVec grids;
  if (opt.grids.empty()) {
    grids = *contents.grids;
  } else {
    // A plain name keeps every grid of that name; NAME#K and #K one grid each
    // (fileio/grid_select.h). The kept grids stay in file order.
    const openvdb::GridPtrVec& all = *contents.grids;
    std::vector<bool> keep(all.size(), false);
    std::vector<std::string> missing;
    for (const auto& sel : opt.grids) {
      bool found = false;
      if (fileio::isIndexedSelector(sel)) {
        std::size_t i = fileio::findGrid(all, sel);
        if (i < all.size()) keep[i] = found = true;
      } else {
        for (std::size_t i = 0; i < all.size(); ++i)
          if (all[i]->getName() == sel) keep[i] = found = true;
      }
      if (!found && std::find(missing.begin(), missing.end(), sel) == missing.end())
        missing.push_back(sel);
    }
    if (!missing.empty())
      throw std::runtime_error(std::string(missing.size() == 1 ? "no grid named " : "no grids named ") +
                               quotedList(missing) + " in '" + in + "' (its grids: " +
                               fileio::gridList(all) + ")");
    for (std::size_t i = 0; i < all.size(); ++i)
      if (keep[i]) grids.push_back(all[i]);
  }

  for (const auto& g : grids) {
    // Delay-loaded leaf buffers are read now, so a corrupt input is reported as the
    // input's fault (and before the output is touched).
    try {
      g->baseTree().readNonresidentBuffers();
    } catch (const std::exception& e) {
      std::string what = e.what();
      if (what.size() > 300) what = what.substr(0, 300) + "...";
      throw std::runtime_error("'" + in + "': cannot read grid '" + g->getName() + "' (" + what + ")");
    }
    if (isFloatingPoint(*g)) {
      if (opt.precision == ConvertOptions::Precision::Half) g->setSaveFloatAsHalf(true);
      else if (opt.precision == ConvertOptions::Precision::Float) g->setSaveFloatAsHalf(false);
    }
    res.grids.push_back({g->getName(), g->valueType(), !nano && isFloatingPoint(*g) && g->saveFloatAsHalf()});
  }

  openvdb::MetaMap meta;
  if (contents.metadata) meta = *contents.metadata;
  if (nano) fileio::writeGridFileAtomically(grids, meta, out);
  else fileio::writeGridFileAtomically(grids, meta, out, flags);
  res.compression = nano ? "NanoVDB, uncompressed" : describeCompression(flags);
  res.bytesOut = std::filesystem::file_size(out, ec);
  return res;
}

std::string formatConvert(const std::string& out, const ConvertResult& r) {
  std::ostringstream o;
  o << "wrote " << out << ": " << r.grids.size() << " grid(s), " << r.compression << ", "
    << fmtBytes(r.bytesOut) << " (input " << fmtBytes(r.bytesIn) << ")\n";
  for (const auto& g : r.grids)
    o << "  " << g.name << "  " << g.type << (g.half ? "  (half)" : "") << "\n";
  return o.str();
}

}  // namespace vdbtools
