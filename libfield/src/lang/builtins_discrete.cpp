// The discrete fields' entries in the builtin table: volume("file", ...) (a dataset:
// NRRD, MetaImage, VTK ImageData, DICOM, raw, or a registered format such as .vdb, reconstructed at p or at the point
// `at`, as a scalar, or a vec3 for vector grids), image("photo.png", ...) and
// images("fire_%03d.png", first = 1, count = 24, ...) (see docs/scene-language.md,
// "Images and image sequences"). Each dataset is read once per file and options.
#include "elaborate.h"

#include "field/dataset_loader.h"
#include "field/image_volume.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace field::lang {

namespace {

// The `interp = "nearest"|"trilinear"|"tricubic"` option, when given.
void interpOption(const Call& call, Interpolation& out) {
  const Expr* x = call.option("interp");
  if (!x) return;
  std::string v = stringArg(*x, "'interp'");
  if (!parseInterpolation(v, out))
    throw SceneError(x->loc, "unknown interpolation '" + v + "' (expected nearest, trilinear or tricubic)");
}

// image("photo.png", ...) and images("fire_%03d.png", first = 1, count = 24, ...): a
// dataset per colour channel (a vec3), or the one `channel` asked for (a scalar).
Value imageCall(Call& call) {
  const Expr& e = call.e;
  const Scope* sc = call.sc;
  const CallArgs& a = call.a;
  Dag& dag = call.dag();
  const bool seq = e.name == "images";
  std::string file = stringArg(*a.pos[0], "the file name of '" + e.name + "'");
  Interpolation interp = Interpolation::Trilinear;
  interpOption(call, interp);
  bool rgb = true;
  ImageChannel channel = ImageChannel::Red;
  if (auto it = a.named.find("channel"); it != a.named.end()) {
    std::string v = stringArg(*it->second, "'channel'");
    if (!parseImageChannel(v, channel))
      throw SceneError(it->second->loc, "unknown channel '" + v + "' (expected r, g, b, a or luminance)");
    rgb = false;
  }
  int first = 0, count = 1;
  if (seq) {
    if (auto it = a.named.find("first"); it != a.named.end()) {
      double f = call.el.constScalar(*it->second, sc, "'first'");
      if (!(f >= 0 && f < 1e9 && std::floor(f) == f)) throw SceneError(it->second->loc, "'first' must be a whole number >= 0");
      first = int(f);
    }
    auto it = a.named.find("count");
    if (it == a.named.end()) throw SceneError(e.loc, "'images' needs count = N (the number of frames)");
    double c = call.el.constScalar(*it->second, sc, "'count'");
    if (!(c >= 2 && c <= 100000 && std::floor(c) == c)) throw SceneError(it->second->loc, "'count' must be a whole number from 2 to 100000");
    count = int(c);
    size_t pc = file.find('%');
    bool ok = pc != std::string::npos && file.find('%', pc + 1) == std::string::npos;
    if (ok) {
      size_t q = pc + 1;
      while (q < file.size() && std::isdigit(static_cast<unsigned char>(file[q]))) ++q;
      ok = q < file.size() && file[q] == 'd';
    }
    if (!ok) throw SceneError(a.pos[0]->loc, "the frame pattern needs exactly one %d (or %03d ...) for the frame number");
  }
  fs::path base = a.pos[0]->loc.file ? fs::path(a.pos[0]->loc.file->path).parent_path() : fs::path();
  std::vector<std::string> paths;
  for (int f = 0; f < count; ++f) {
    std::string name = file;
    if (seq) {
      char buf[4096];
      std::snprintf(buf, sizeof buf, file.c_str(), first + f);
      name = buf;
    }
    fs::path t(name);
    if (t.is_relative()) t = base / t;
    paths.push_back(t.lexically_normal().string());
  }
  std::vector<RgbaImage> frames;
  try {
    for (const std::string& p : paths) frames.push_back(readImageFile(p));
    for (const std::string& p : paths) call.el.scene().dataFiles.push_back(p);
  } catch (const std::exception& ex) {
    throw SceneError(a.pos[0]->loc, ex.what());
  }
  double w = 1, h = double(frames[0].height) / frames[0].width, depth = seq ? 1.0 : 0.02;
  if (auto it = a.named.find("size"); it != a.named.end()) {
    Vec3 sz = call.el.constVec(*it->second, sc, "'size'");
    if (!(sz.x > 0 && sz.y > 0 && sz.z > 0)) throw SceneError(it->second->loc, "the size (width, height, depth) must be positive");
    w = sz.x;
    h = sz.y;
    depth = sz.z;
  }
  std::vector<ImageChannel> chans = rgb ? std::vector<ImageChannel>{ImageChannel::Red, ImageChannel::Green, ImageChannel::Blue}
                                        : std::vector<ImageChannel>{channel};
  std::vector<NodeId> comps;
  for (ImageChannel c : chans) {
    std::ostringstream k;
    k << "image|" << Elaborator::canonicalKey(paths[0]) << '|' << count << '|' << int(c) << '|' << int(interp) << '|' << w
      << ',' << h << ',' << depth;
    auto cached = call.el.datasets().find(k.str());
    if (cached == call.el.datasets().end()) {
      DatasetPtr ds;
      try {
        ds = std::make_shared<DenseVolume>(imageVolume(frames, paths, c, w, h, depth), interp, 0.0);
      } catch (const std::exception& ex) {
        throw SceneError(a.pos[0]->loc, ex.what());
      }
      cached = call.el.datasets().emplace(k.str(), std::vector<DatasetPtr>{ds}).first;
      call.el.scene().datasets.push_back(ds);
    }
    comps.push_back(dag.sample(cached->second[0], dag.x(), dag.y(), dag.z()));
  }
  return rgb ? Value::vec(comps[0], comps[1], comps[2]) : Value::scalar(comps[0]);
}

// volume("file", ...): a dataset (a volume file, raw, or a registered format such as .vdb)
// reconstructed at p (or at the point `at`), as a scalar, or a vec3 for vector grids.
Value volume(Call& call) {
  const Expr& e = call.e;
  const Scope* sc = call.sc;
  const CallArgs& a = call.a;
  Dag& dag = call.dag();
  std::string file = stringArg(*a.pos[0], "the file name of 'volume'");
  DatasetOptions o;
  interpOption(call, o.interp);
  if (auto it = a.named.find("outside"); it != a.named.end())
    o.outside = call.el.constScalar(*it->second, sc, "'outside'");
  if (auto it = a.named.find("grid"); it != a.named.end())
    o.grid = stringArg(*it->second, "'grid'");
  for (const char* k : {"dims", "type", "endian", "spacing", "origin", "header"})
    if (a.named.count(k)) o.raw = true;
  if (o.raw) {
    auto it = a.named.find("dims");
    if (it == a.named.end())
      throw SceneError(e.loc, "a raw volume needs dims = (nx, ny, nz) (and type = \"int16\", "
                              "endian = \"little\", spacing = (sx, sy, sz) as needed)");
    Vec3 d = call.el.constVec(*it->second, sc, "'dims'");
    double dv[3] = {d.x, d.y, d.z};
    for (int k = 0; k < 3; ++k) {
      if (!(dv[k] >= 1 && dv[k] <= (1 << 20) && std::floor(dv[k]) == dv[k]))
        throw SceneError(it->second->loc, "dims must be positive integers (at most 1048576)");
      o.layout.dims[k] = int(dv[k]);
    }
    if (auto t = a.named.find("type"); t != a.named.end()) {
      o.layout.type = stringArg(*t->second, "'type'");
      if (canonicalSampleType(o.layout.type).empty())
        throw SceneError(t->second->loc, "unknown sample type '" + o.layout.type +
                                             "' (expected int8, uint8, int16, uint16, int32, "
                                             "uint32, float or double)");
    }
    if (auto t = a.named.find("endian"); t != a.named.end()) {
      std::string en = stringArg(*t->second, "'endian'");
      if (en != "little" && en != "big")
        throw SceneError(t->second->loc, "endian must be \"little\" or \"big\"");
      o.layout.bigEndian = en == "big";
    }
    if (auto t = a.named.find("spacing"); t != a.named.end()) {
      Value v = call.el.eval(*t->second, sc);
      Vec3 s = v.type == Type::Scalar
                   ? Vec3(1, 1, 1) * call.el.constScalar(*t->second, sc, "'spacing'")
                   : call.el.constVec(*t->second, sc, "'spacing'");
      // A negative spacing flips its axis (as vdbtools import --spacing does).
      if (!(std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.z) && s.x != 0 && s.y != 0 && s.z != 0))
        throw SceneError(t->second->loc, "spacing must be finite and non-zero (a negative one flips its axis)");
      o.layout.spacing = {s.x, s.y, s.z};
    }
    if (auto t = a.named.find("origin"); t != a.named.end()) {
      Vec3 v = call.el.constVec(*t->second, sc, "'origin'");
      o.layout.origin = {v.x, v.y, v.z};
    }
    if (auto t = a.named.find("header"); t != a.named.end()) {
      double h = call.el.constScalar(*t->second, sc, "'header'");
      if (!(h >= 0 && std::floor(h) == h && h < 1e12))
        throw SceneError(t->second->loc, "header must be a non-negative whole number of bytes");
      o.layout.headerBytes = size_t(h);
    }
  }
  fs::path target(file);
  if (target.is_relative() && a.pos[0]->loc.file)
    target = fs::path(a.pos[0]->loc.file->path).parent_path() / target;
  std::string shown = target.lexically_normal().string();
  std::ostringstream k;
  k << Elaborator::canonicalKey(shown) << '|' << int(o.interp) << '|' << o.outside << '|' << o.grid << '|'
    << o.raw << '|' << o.layout.dims[0] << 'x' << o.layout.dims[1] << 'x' << o.layout.dims[2]
    << '|' << o.layout.type << o.layout.bigEndian << '|' << o.layout.spacing[0] << ','
    << o.layout.spacing[1] << ',' << o.layout.spacing[2] << '|' << o.layout.origin[0] << ','
    << o.layout.origin[1] << ',' << o.layout.origin[2] << '|' << o.layout.headerBytes;
  auto cached = call.el.datasets().find(k.str());
  if (cached == call.el.datasets().end()) {
    std::vector<DatasetPtr> comps;
    try {
      o.warnings = &call.el.scene().warnings;
      comps = loadDataset(shown, o);
      call.el.scene().dataFiles.push_back(shown);
    } catch (const std::exception& ex) {
      throw SceneError(a.pos[0]->loc, ex.what());
    }
    if (comps.size() != 1 && comps.size() != 3)
      throw SceneError(a.pos[0]->loc, shown + ": a dataset must have 1 or 3 components");
    cached = call.el.datasets().emplace(k.str(), std::move(comps)).first;
    for (const DatasetPtr& ds : cached->second) call.el.scene().datasets.push_back(ds);
  }
  Value at = Value::vec(dag.x(), dag.y(), dag.z());
  if (auto it = a.named.find("at"); it != a.named.end()) {
    at = call.el.eval(*it->second, sc);
    if (at.type != Type::Vec3)
      throw SceneError(it->second->loc, std::string("'at' must be a vec3 point, found ") + typeName(at.type));
  }
  const auto& comps = cached->second;
  if (comps.size() == 1) return Value::scalar(dag.sample(comps[0], at.v[0], at.v[1], at.v[2]));
  return Value::vec(dag.sample(comps[0], at.v[0], at.v[1], at.v[2]),
                    dag.sample(comps[1], at.v[0], at.v[1], at.v[2]),
                    dag.sample(comps[2], at.v[0], at.v[1], at.v[2]));
}

}  // namespace

std::vector<Builtin> discreteBuiltins() {
  std::vector<Builtin> t;
  t.push_back(entryWithOptions("volume",
                               {"interp", "outside", "grid", "at", "dims", "type", "endian",
                                "spacing", "origin", "header"},
                               Arity::exactly(1),
                               "one file name and named options, e.g. "
                               "volume(\"ct.nrrd\", interp = \"tricubic\")",
                               volume));
  t.push_back(entryWithOptions("image", {"channel", "size", "interp"}, Arity::exactly(1),
                               "one file name and named options", imageCall));
  t.push_back(entryWithOptions("images", {"channel", "size", "interp", "first", "count"},
                               Arity::exactly(1), "one file name pattern and named options",
                               imageCall));
  return t;
}

}  // namespace field::lang
