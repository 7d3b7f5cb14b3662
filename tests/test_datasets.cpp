// Discrete fields: dense volumes (nearest / trilinear / tricubic reconstruction, exact
// gradients, min/max-pyramid interval bounds) through Op::Sample in every evaluator;
// NRRD and raw readers (the real tooth CT, data/volumes/tooth.nrrd, included: orientation,
// spacing, values); the scene language's volume(...) and spatial transfer functions.
#include "field/batch_eval.h"
#include "field/dag.h"
#include "field/dataset_loader.h"
#include "field/dense_volume.h"
#include "field/gradient_eval.h"
#include "field/image_volume.h"
#include "field/interval_eval.h"
#include "field/program.h"
#include "field/scene.h"
#include "field/tape.h"
#include "field/volume_file.h"

#include <gtest/gtest.h>

#include "support/temp_file.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using namespace field;
namespace fs = std::filesystem;

namespace {

fs::path tempDir() { return testsupport::tempDir("datasets"); }

void writeFile(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
}

// A volume of f at sample positions origin + i*spacing.
template <class F>
VolumeData makeVolume(int nx, int ny, int nz, double sp, const F& f, double ox = 0,
                      double oy = 0, double oz = 0) {
  VolumeData v;
  v.geometry.dims = {nx, ny, nz};
  v.geometry.origin = {ox, oy, oz};
  v.geometry.axis = {{{sp, 0, 0}, {0, sp, 0}, {0, 0, sp}}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) v.values.push_back(float(f(ox + i * sp, oy + j * sp, oz + k * sp)));
  return v;
}

const Interpolation kAll[] = {Interpolation::Nearest, Interpolation::Trilinear, Interpolation::Tricubic};

}  // namespace

TEST(DenseVolume, TrilinearIsExactOnLinearFieldsAndTricubicOnQuadratics) {
  auto lin = [](double x, double y, double z) { return 2 * x - 3 * y + 0.5 * z + 1; };
  auto quad = [](double x, double y, double z) { return x * x - 2 * y * z + 0.25 * z * z + y; };
  DenseVolume tl(makeVolume(12, 10, 9, 0.1, lin), Interpolation::Trilinear);
  DenseVolume tc(makeVolume(12, 10, 9, 0.1, quad), Interpolation::Tricubic);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.2, 0.7);  // away from the border
  for (int n = 0; n < 200; ++n) {
    double x = u(rng), y = u(rng), z = u(rng);
    double g[3];
    EXPECT_NEAR(tl.sample(x, y, z, g), lin(x, y, z), 1e-5);
    EXPECT_NEAR(g[0], 2, 1e-4);
    EXPECT_NEAR(g[1], -3, 1e-4);
    EXPECT_NEAR(g[2], 0.5, 1e-4);
    // Catmull-Rom reproduces polynomials up to degree 2 exactly.
    EXPECT_NEAR(tc.sample(x, y, z, g), quad(x, y, z), 1e-5);
    EXPECT_NEAR(g[0], 2 * x, 1e-4);
    EXPECT_NEAR(g[1], -2 * z + 1, 1e-4);
    EXPECT_NEAR(g[2], -2 * y + 0.5 * z, 1e-4);
  }
}

TEST(DenseVolume, NearestPicksTheClosestSampleAndOutsideIsTheOutsideValue) {
  auto f = [](double x, double y, double z) { return 100 * x + 10 * y + z; };
  DenseVolume v(makeVolume(4, 4, 4, 1.0, f), Interpolation::Nearest, -5.0);
  EXPECT_EQ(v.sample(1.4, 2.6, 0.2), 130);
  EXPECT_EQ(v.sample(3.4, 0, 0), 300);
  EXPECT_EQ(v.sample(3.6, 0, 0), -5);   // rounds to sample 4: outside
  EXPECT_EQ(v.sample(-0.6, 0, 0), -5);
  EXPECT_EQ(v.sample(NAN, 0, 0), -5);
  EXPECT_EQ(v.sample(1e30, 0, 0), -5);
  // Trilinear blends to the outside value over one spacing.
  DenseVolume t(makeVolume(4, 4, 4, 1.0, [](double, double, double) { return 1.0; }),
                Interpolation::Trilinear, 0.0);
  EXPECT_NEAR(t.sample(-0.25, 1, 1), 0.75, 1e-12);
  EXPECT_NEAR(t.sample(3.5, 1, 1), 0.5, 1e-12);
  EXPECT_EQ(t.sample(-1.0, 1, 1), 0.0);
}

TEST(DenseVolume, GradientsMatchCentralDifferences) {
  auto f = [](double x, double y, double z) { return std::sin(3 * x) * std::cos(2 * y) + z * z; };
  for (Interpolation in : {Interpolation::Trilinear, Interpolation::Tricubic}) {
    DenseVolume v(makeVolume(20, 20, 20, 0.05, f), in);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(0.1, 0.85);
    for (int n = 0; n < 100; ++n) {
      double p[3] = {u(rng), u(rng), u(rng)}, g[3];
      v.sample(p[0], p[1], p[2], g);
      for (int k = 0; k < 3; ++k) {
        double h = 1e-6, a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]};
        a[k] += h;
        b[k] -= h;
        double fd = (v.sample(a[0], a[1], a[2]) - v.sample(b[0], b[1], b[2])) / (2 * h);
        EXPECT_NEAR(g[k], fd, 1e-3 * (1 + std::fabs(fd))) << interpolationName(in) << " axis " << k;
      }
    }
  }
}

TEST(DenseVolume, IntervalBoundsEncloseSamplesAndProveEmptySpaceEmpty) {
  // A blob in one corner, zero elsewhere: boxes away from it must bound to exactly 0.
  auto f = [](double x, double y, double z) {
    double r2 = (x - 1) * (x - 1) + (y - 1) * (y - 1) + (z - 1) * (z - 1);
    return r2 < 0.25 ? 1 - 4 * r2 : 0.0;
  };
  for (Interpolation in : kAll) {
    DenseVolume v(makeVolume(40, 40, 40, 0.1, f), in);
    Interval far = v.range({2.5, 3.5}, {2.5, 3.5}, {2.5, 3.5});
    EXPECT_LE(std::fabs(far.lo), 1e-20) << interpolationName(in);
    EXPECT_LE(std::fabs(far.hi), 1e-20) << interpolationName(in);
    Interval outside = v.range({10, 11}, {0, 1}, {0, 1});
    EXPECT_EQ(outside.lo, 0);
    EXPECT_EQ(outside.hi, 0);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.5, 4.5), w(0.001, 1.5);
    for (int n = 0; n < 300; ++n) {
      double lo[3], hi[3];
      for (int k = 0; k < 3; ++k) {
        lo[k] = u(rng);
        hi[k] = lo[k] + w(rng);
      }
      Interval r = v.range({lo[0], hi[0]}, {lo[1], hi[1]}, {lo[2], hi[2]});
      std::uniform_real_distribution<double> ux(lo[0], hi[0]), uy(lo[1], hi[1]), uz(lo[2], hi[2]);
      for (int s = 0; s < 40; ++s) {
        double val = v.sample(ux(rng), uy(rng), uz(rng));
        ASSERT_GE(val, r.lo) << interpolationName(in);
        ASSERT_LE(val, r.hi) << interpolationName(in);
      }
    }
  }
}

TEST(DenseVolume, RefusesInconsistentData) {
  VolumeData v = makeVolume(2, 2, 2, 1.0, [](double, double, double) { return 0.0; });
  v.values.pop_back();
  EXPECT_THROW(DenseVolume(v, Interpolation::Trilinear), std::invalid_argument);
  VolumeData w = makeVolume(2, 2, 2, 1.0, [](double, double, double) { return 0.0; });
  w.values[3] = NAN;
  try {
    DenseVolume d(w, Interpolation::Trilinear);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(1, 1, 0)"), std::string::npos) << e.what();
  }
  VolumeData z = makeVolume(2, 2, 2, 1.0, [](double, double, double) { return 0.0; });
  z.geometry.axis[1] = {0, 0, 0};
  EXPECT_THROW(DenseVolume(z, Interpolation::Trilinear), std::invalid_argument);
}

TEST(Sample, EveryEvaluatorAgreesWithTheDataset) {
  auto f = [](double x, double y, double z) { return std::cos(4 * x) + y * z; };
  auto ds = std::make_shared<DenseVolume>(makeVolume(16, 16, 16, 0.1, f), Interpolation::Tricubic);
  Dag d;
  // A sample composed with arithmetic and a warped sample point.
  NodeId s = d.sample(ds, d.add(d.x(), d.constant(0.2)), d.mul(d.y(), d.constant(1.5)), d.z());
  NodeId root = d.add(d.mul(s, s), d.make(Op::Sin, d.x()));
  Program prog = Program::compile(d, root);
  Tape tape = Tape::compile(prog);
  BatchEvaluator be(tape);
  GradientEvaluator ge(tape);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(0.1f, 1.0f);
  std::vector<float> x(300), y(300), z(300), v(300), gv(300), gx(300), gy(300), gz(300);
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = u(rng);
    y[i] = u(rng);
    z[i] = u(rng);
  }
  be.eval(x.data(), y.data(), z.data(), v.data(), x.size());
  ge.eval(x.data(), y.data(), z.data(), gv.data(), gx.data(), gy.data(), gz.data(), x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    double ref = d.evalReference(root, x[i], y[i], z[i]);
    EXPECT_NEAR(v[i], ref, 1e-4);
    EXPECT_NEAR(gv[i], ref, 1e-4);
    double h = 1e-4;
    double fd = (d.evalReference(root, x[i] + h, y[i], z[i]) - d.evalReference(root, x[i] - h, y[i], z[i])) / (2 * h);
    EXPECT_NEAR(gx[i], fd, 2e-2 * (1 + std::fabs(fd)));
    fd = (d.evalReference(root, x[i], y[i] + h, z[i]) - d.evalReference(root, x[i], y[i] - h, z[i])) / (2 * h);
    EXPECT_NEAR(gy[i], fd, 2e-2 * (1 + std::fabs(fd)));
  }
  // Interval evaluation encloses the samples of random boxes.
  IntervalEvaluator ie(prog);
  std::uniform_real_distribution<double> lo(0.0, 1.0), w(0.01, 0.5);
  for (int n = 0; n < 100; ++n) {
    double a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = lo(rng);
      b[k] = a[k] + w(rng);
    }
    Interval r = ie.eval({a[0], b[0]}, {a[1], b[1]}, {a[2], b[2]});
    for (int s2 = 0; s2 < 30; ++s2) {
      double px = a[0] + (b[0] - a[0]) * lo(rng), py = a[1] + (b[1] - a[1]) * lo(rng),
             pz = a[2] + (b[2] - a[2]) * lo(rng);
      double val = d.evalReference(root, px, py, pz);
      ASSERT_GE(val, r.lo - 1e-9);
      ASSERT_LE(val, r.hi + 1e-9);
    }
  }
  // A sample at a constant point folds to a constant.
  NodeId c = d.sample(ds, d.constant(0.5), d.constant(0.5), d.constant(0.5));
  ASSERT_TRUE(d.isConst(c));
  EXPECT_NEAR(d.constValue(c), ds->sample(0.5, 0.5, 0.5), 1e-12);
}

// ------------------------------------------------------------------- files

TEST(Nrrd, TheRealToothLoadsWithItsSizeSpacingAndValues) {
  const fs::path path = fs::path(FIELDVOL_SOURCE_DIR) / "data/volumes/tooth.nrrd";
  ASSERT_TRUE(fs::exists(path)) << path;
  VolumeData v = readNrrd(path.string());
  EXPECT_EQ(v.geometry.dims[0], 103);
  EXPECT_EQ(v.geometry.dims[1], 94);
  EXPECT_EQ(v.geometry.dims[2], 161);
  EXPECT_EQ(v.sampleType, "uint8");
  EXPECT_EQ(v.geometry.axis[0][0], 1);
  EXPECT_EQ(v.geometry.axis[1][1], 1);
  EXPECT_EQ(v.geometry.axis[2][2], 1);
  // Orientation: sample (i, j, k) is byte i + 103 (j + 94 k) of the attached data,
  // which are the last 103*94*161 bytes of the file (encoding raw).
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t n = size_t(103) * 94 * 161, off = bytes.size() - n;
  ASSERT_EQ(v.values.size(), n);
  for (size_t idx : {size_t(0), size_t(5000), size_t(103 * 94 * 80 + 50 * 103 + 51), n - 1})
    EXPECT_EQ(v.values[idx], float(static_cast<unsigned char>(bytes[off + idx]))) << idx;
  // Through a dataset, world point (i, j, k) is that sample.
  DenseVolume ds(v, Interpolation::Trilinear);
  EXPECT_FLOAT_EQ(ds.sample(51, 50, 80), v.values[103 * 94 * 80 + 50 * 103 + 51]);
  double lo[3], hi[3];
  ds.bounds(lo, hi);
  EXPECT_EQ(lo[0], -1);
  EXPECT_EQ(hi[2], 161);
  // The tooth is bright inside and dark around it: not a constant volume.
  EXPECT_LT(ds.minValue(), 10);
  EXPECT_GT(ds.maxValue(), 150);
}

TEST(Nrrd, DetachedHeaderBigEndianSpaceDirectionsAndAscii) {
  fs::path dir = tempDir();
  // 3x2x2 int16 big endian, detached, with oblique space directions and an origin.
  std::string raw;
  for (int i = 0; i < 12; ++i) {
    int16_t v = int16_t(i * 100 - 300);
    raw.push_back(char((uint16_t(v) >> 8) & 0xff));
    raw.push_back(char(uint16_t(v) & 0xff));
  }
  writeFile(dir / "d.raw", raw);
  writeFile(dir / "d.nhdr",
            "NRRD0004\n# detached\ntype: short\ndimension: 3\nsizes: 3 2 2\nendian: big\n"
            "encoding: raw\nspace: left-posterior-superior\n"
            "space directions: (0.5,0,0) (0,0,2) (0,-1,0)\nspace origin: (10,20,30)\n"
            "data file: d.raw\n");
  VolumeData v = readNrrd((dir / "d.nhdr").string());
  ASSERT_EQ(v.values.size(), 12u);
  EXPECT_EQ(v.values[0], -300);
  EXPECT_EQ(v.values[11], 800);
  DenseVolume ds(v, Interpolation::Nearest);
  // Sample (i, j, k) = (2, 1, 1) sits at (10 + 1, 20 - 1, 30 + 2).
  EXPECT_EQ(ds.sample(11, 19, 32), 11 * 100 - 300);
  EXPECT_EQ(ds.sample(10, 20, 30), -300);
  // ascii encoding, spacings
  writeFile(dir / "a.nrrd", "NRRD0001\ntype: float\ndimension: 3\nsizes: 2 1 1\nspacings: 2 3 4\n"
                            "encoding: ascii\n\n1.5 -2.25\n");
  VolumeData a = readNrrd((dir / "a.nrrd").string());
  EXPECT_EQ(a.values[1], -2.25f);
  EXPECT_EQ(a.geometry.axis[0][0], 2);
  EXPECT_EQ(a.geometry.axis[2][2], 4);
}

TEST(Nrrd, BadFilesGiveErrorsNamingTheFileAndWhatWasExpected) {
  fs::path dir = tempDir();
  auto expectError = [&](const std::string& name, const std::string& text, const std::string& needle) {
    writeFile(dir / name, text);
    try {
      readNrrd((dir / name).string());
      ADD_FAILURE() << name << " accepted";
    } catch (const VolumeFileError& e) {
      std::string m = e.what();
      EXPECT_NE(m.find(name), std::string::npos) << m;
      EXPECT_NE(m.find(needle), std::string::npos) << m;
    }
  };
  expectError("short.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\nabc",
              "3 bytes of data, expected 8 (2x2x2 uint8)");
  expectError("enc.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 1 1\nencoding: bzip2\n\nx",
              "unsupported encoding 'bzip2'");
  expectError("type.nrrd", "NRRD0004\ntype: block\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\nx",
              "unsupported sample type 'block'");
  expectError("dim.nrrd", "NRRD0004\ntype: uint8\ndimension: 2\nsizes: 1 1\nencoding: raw\n\nx",
              "only 3D scalar volumes");
  expectError("magic.nrrd", "P6\n2 2\n255\n", "not a NRRD file");
  expectError("endian.nrrd", "NRRD0004\ntype: int16\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\nxx",
              "no 'endian' field");
  expectError("gz.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 1 1\nencoding: gzip\n\nnot gzip",
              "gzip");
  EXPECT_THROW(readNrrd((dir / "missing.nrrd").string()), VolumeFileError);
}

TEST(Raw, LayoutFromTheCallerAndSizeMismatch) {
  fs::path dir = tempDir();
  std::string raw;
  for (int i = 0; i < 24; ++i) {
    uint16_t v = uint16_t(i * 1000);
    raw.push_back(char(v & 0xff));
    raw.push_back(char(v >> 8));
  }
  writeFile(dir / "v.raw", raw);
  RawLayout L;
  L.dims = {4, 3, 2};
  L.type = "uint16";
  L.spacing = {0.5, 0.5, 2.0};
  VolumeData v = readRaw((dir / "v.raw").string(), L);
  DenseVolume ds(v, Interpolation::Nearest);
  EXPECT_EQ(ds.sample(1.5, 1.0, 2.0), (3 + 4 * (2 + 3 * 1)) * 1000);
  L.dims = {4, 3, 3};
  try {
    readRaw((dir / "v.raw").string(), L);
    FAIL();
  } catch (const VolumeFileError& e) {
    EXPECT_NE(std::string(e.what()).find("48 bytes, expected 72 (4x3x3 uint16)"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------- scene language

TEST(SceneVolume, VolumeBuiltinLoadsRelativeToTheSceneAndSamples) {
  fs::path dir = tempDir();
  writeFile(dir / "ramp.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 1 1\nspacings: 1 1 1\n"
                               "encoding: ascii\n\n0 10 20\n");
  std::string text =
      "field v = volume(\"ramp.nrrd\", interp = \"trilinear\")\n"
      "field n = volume(\"ramp.nrrd\", interp = \"nearest\", at = p + vec3(1, 0, 0))\n"
      "object o { opacity = v / 20  red = n / 20 }\n";
  Scene s = parseScene((dir / "s.cvg").string(), text);
  ASSERT_EQ(s.datasets.size(), 2u);
  EXPECT_NEAR(s.dag->evalReference(s.fields.at("v"), 1.5, 0, 0), 15, 1e-9);
  EXPECT_NEAR(s.dag->evalReference(s.fields.at("n"), 0.9, 0, 0), 20, 1e-9);
  // The same file with the same options is loaded once.
  Scene s2 = parseScene((dir / "s.cvg").string(), "field a = volume(\"ramp.nrrd\")\nfield b = volume(\"ramp.nrrd\") * 2\n"
                                  "object o { opacity = a + b }\n");
  EXPECT_EQ(s2.datasets.size(), 1u);
}

TEST(SceneVolume, RawOptionsAndErrorsWithLineAndColumn) {
  fs::path dir = tempDir();
  writeFile(dir / "b.raw", std::string(8, '\x02'));
  Scene s = parseScene((dir / "s.cvg").string(),
                       "field v = volume(\"b.raw\", dims = (2, 2, 2), type = \"uint8\", spacing = 0.5)\n"
                       "object o { opacity = v }\n");
  EXPECT_NEAR(s.dag->evalReference(s.fields.at("v"), 0.25, 0.25, 0.25), 2, 1e-9);
  auto expectError = [&](const std::string& text, const std::string& where, const std::string& needle) {
    try {
      parseScene((dir / "e.cvg").string(), text);
      ADD_FAILURE() << text;
    } catch (const SceneError& e) {
      std::string m = e.what();
      EXPECT_NE(m.find(where), std::string::npos) << m;
      EXPECT_NE(m.find(needle), std::string::npos) << m;
    }
  };
  expectError("field v = volume(\"nope.nrrd\")\n", "e.cvg:1:18", "no such file");
  expectError("field v = volume(\"b.raw\", dims = (2, 2, 3))\n", "e.cvg:1:18", "8 bytes, expected 12");
  expectError("field v = volume(\"b.raw\", interp = \"spline\")\n", "e.cvg:1:36", "unknown interpolation");
  expectError("field v = volume(\"b.raw\", intrep = \"nearest\")\n", "e.cvg:1:36", "did you mean 'interp'");
  expectError("field v = volume(\"b.raw\", type = \"int8\")\n", "e.cvg:1:11", "needs dims");
  expectError("field v = volume(b)\n", "e.cvg:1:18", "double quotes");
  expectError("field v = sin(x, k = 2)\n", "e.cvg:1:22", "takes no named arguments");
  expectError("field v = 1 + \"a\"\n", "e.cvg:1:15", "a string is only allowed");
  expectError("field v = volume(\"b.xyz\")\n", "e.cvg:1:18", "unsupported volume format '.xyz'");
}

// ------------------------------------------------------------------- spatial maps

TEST(SpatialMaps, TwistBendTaperOpenUpAndWarp) {
  Scene s = parseScene("maps.cvg",
                       "field f = x + 2*y + 3*z\n"
                       "field t = twist(f, 90)\n"            // about y, 90 degrees per unit
                       "field b = bend(y, 0.5)\n"            // curvature 0.5: radius 2
                       "field tp = taper(x, 1, axis = \"y\")\n"
                       "field w = warp(f, vec3(z, x, y))\n"
                       "field o = open_up(x)\n"
                       "object obj { opacity = f  red = x }\n"
                       "object tw = twist(obj, 45, axis = \"z\")\n");
  const Dag& d = *s.dag;
  auto at = [&](const char* name, double x, double y, double z) {
    return d.evalReference(s.fields.at(name), x, y, z);
  };
  // Twist: identity at height 0, a quarter turn at height 1 (about y).
  EXPECT_NEAR(at("t", 0.3, 0, 0.7), 0.3 + 3 * 0.7, 1e-9);
  {
    double th = -M_PI / 2, x = 0.3, z = 0.7;  // q_z = z cos - x sin, q_x = z sin + x cos
    double qz = z * std::cos(th) - x * std::sin(th), qx = z * std::sin(th) + x * std::cos(th);
    EXPECT_NEAR(at("t", x, 1, z), qx + 2 + 3 * qz, 1e-9);
    // distance from the axis is preserved
    EXPECT_NEAR(qx * qx + qz * qz, x * x + z * z, 1e-12);
  }
  // Bend: the line y = 0 becomes the circle of radius 2 about (0, 2): on it b = 0.
  for (double ang : {0.0, 0.3, 1.0, 2.0}) {
    double px = 2 * std::sin(ang), py = 2 - 2 * std::cos(ang);
    EXPECT_NEAR(at("b", px, py, 0.4), 0, 1e-9) << ang;
    // and a point 0.1 inside the circle is at height 0.1
    double qx = 1.9 * std::sin(ang), qy = 2 - 1.9 * std::cos(ang);
    EXPECT_NEAR(at("b", qx, qy, 0), 0.1, 1e-9) << ang;
  }
  // Taper: the cross-section at height y is scaled by 1 + y.
  EXPECT_NEAR(at("tp", 0.6, 0.5, 0), 0.6 / 1.5, 1e-12);
  EXPECT_NEAR(at("tp", 0.6, 0, 0), 0.6, 1e-12);
  // Warp: f evaluated at (z, x, y).
  EXPECT_NEAR(at("w", 1, 2, 3), 3 + 2 * 1 + 3 * 2, 1e-12);
  // Open up (section 3.5 on [0,1]^3): each half shows content 0.5 z further in, so it
  // moves outwards; inside the opening wedge the point is sent far outside the box.
  EXPECT_NEAR(at("o", 0.1, 0.5, 0.6), 0.1 + 0.5 * 0.6, 1e-12);
  EXPECT_NEAR(at("o", 0.9, 0.5, 0.6), 0.9 - 0.5 * 0.6, 1e-12);
  EXPECT_LT(at("o", 0.4, 0.5, 0.6), -100);           // 0.4 + 0.3 > 0.5: in the wedge
  EXPECT_LT(at("o", 0.6, 0.5, 0.6), -100);
  EXPECT_NEAR(at("o", 0.4, 0.5, 0.0), 0.4, 1e-12);   // no opening at u.z = 0
  EXPECT_NEAR(at("o", 0.7, 0.5, 1.5), 0.7, 1e-12);   // outside the box: identity
  // A whole object: every field is mapped.
  const SpatialObject& tw = s.objects.at("tw");
  double th = -M_PI / 4 * 2, x = 0.5, y = 0.25;  // height z = 2 along z
  double qx = x * std::cos(th) - y * std::sin(th), qy = x * std::sin(th) + y * std::cos(th);
  EXPECT_NEAR(d.evalReference(tw.opacity, x, y, 2), qx + 2 * qy + 6, 1e-9);
  EXPECT_NEAR(d.evalReference(*tw.get("red"), x, y, 2), qx, 1e-9);
}

TEST(SceneLut, TablesFromFilesWithColumnsCommentsAndErrors) {
  fs::path dir = tempDir();
  writeFile(dir / "ct.lut", "# x red green\n-1000, 0, 0\n\n0\t0.5 0.25   # soft tissue\n1000 1 1\n");
  Scene s = parseScene((dir / "l.cvg").string(),
                       "field r = lut(x, \"ct.lut\")\nfield g = lut(x, \"ct.lut\", 2)\n"
                       "object o { opacity = r + g }\n");
  const Dag& d = *s.dag;
  EXPECT_NEAR(d.evalReference(s.fields.at("r"), -500, 0, 0), 0.25, 1e-12);
  EXPECT_NEAR(d.evalReference(s.fields.at("g"), 500, 0, 0), 0.625, 1e-12);
  EXPECT_NEAR(d.evalReference(s.fields.at("r"), 5000, 0, 0), 1, 1e-12);   // clamped
  auto expectError = [&](const std::string& table, const std::string& needle) {
    writeFile(dir / "bad.lut", table);
    try {
      parseScene((dir / "l.cvg").string(), "field r = lut(x, \"bad.lut\")\nobject o { opacity = r }\n");
      ADD_FAILURE() << table;
    } catch (const SceneError& e) {
      std::string m = e.what();
      EXPECT_NE(m.find("l.cvg:1:18"), std::string::npos) << m;
      EXPECT_NE(m.find(needle), std::string::npos) << m;
    }
  };
  expectError("0 1\n0 2\n", "bad.lut:2: the x values must be strictly increasing");
  expectError("0 1\n1 abc\n", "bad.lut:2: 'abc' is not a number");
  expectError("0\n", "bad.lut:1: 1 column, expected x and at least 1 y column");
  expectError("# nothing\n", "has no rows");
}

// ------------------------------------------------------------------- images

namespace {
// A fake reader: "WxH_k.img" gives a W x H image whose pixel (c, r) has red = c,
// green = r, blue = k, alpha = 0.5; other names fail like a missing file.
RgbaImage fakeImage(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  int w, h, k;
  if (std::sscanf(name.c_str(), "%dx%d_%d.img", &w, &h, &k) != 3) throw std::runtime_error("cannot open");
  RgbaImage im;
  im.width = w;
  im.height = h;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) im.rgba.insert(im.rgba.end(), {float(c), float(r), float(k), 0.5f});
  return im;
}
}  // namespace

TEST(SceneImage, ImagesArePlacedOnASlabAndSequencesAlongZ) {
  setImageReader(fakeImage);
  Scene s = parseScene("/tmp/i.cvg",
                       "fn rgb() = image(\"4x2_7.img\", size = (2, 1, 0.1), interp = \"nearest\")\n"
                       "field a = image(\"4x2_7.img\", channel = \"a\", size = (2, 1, 0.1))\n"
                       "field t = images(\"4x2_%d.img\", first = 3, count = 3, channel = \"b\", size = (2, 1, 1))\n"
                       "object o { opacity = a  red = rgb().x  green = rgb().y  blue = t }\n");
  const Dag& d = *s.dag;
  const SpatialObject& o = s.objects.at("o");
  // 4 x 2 pixels over x in [-1, 1], y in [-0.5, 0.5]: pixel (c, r) centre at
  // x = -1 + 0.25 + 0.5 c, y = 0.5 - 0.25 - 0.5 r; row 0 is the top.
  EXPECT_EQ(d.evalReference(*o.get("red"), -0.75, 0.25, 0), 0);
  EXPECT_EQ(d.evalReference(*o.get("red"), 0.75, 0.25, 0.04), 3);
  EXPECT_EQ(d.evalReference(*o.get("green"), 0.75, -0.25, 0), 1);
  // alpha is constant through the slab |z| <= 0.05 and fades to 0 over 0.1 beyond it
  EXPECT_NEAR(d.evalReference(o.opacity, 0, 0, 0.05), 0.5, 1e-9);
  EXPECT_NEAR(d.evalReference(o.opacity, 0, 0, 0.1), 0.25, 1e-9);
  EXPECT_EQ(d.evalReference(o.opacity, 0, 0, 0.2), 0);
  // the sequence: frames 3, 4, 5 at z = -0.5, 0, 0.5 (blue = frame number)
  EXPECT_NEAR(d.evalReference(*o.get("blue"), 0, 0, -0.5), 3, 1e-9);
  EXPECT_NEAR(d.evalReference(*o.get("blue"), 0, 0, 0.25), 4.5, 1e-9);
  auto expectError = [&](const std::string& text, const std::string& needle) {
    try {
      parseScene("/tmp/i.cvg", text + "object o2 { opacity = 1 }\n");
      ADD_FAILURE() << text;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("field b = image(\"nope.png\")\n", "/tmp/nope.png: cannot open");
  expectError("field b = images(\"4x2_%s.img\", count = 2)\n", "exactly one %d");
  expectError("field b = images(\"4x2_1.img\", count = 2)\n", "exactly one %d");
  expectError("field b = images(\"%dx2_1.img\", first = 3, count = 2, channel = \"r\")\n",
              "4x2 pixels, expected 3x2 like /tmp/3x2_1.img");
  expectError("field b = image(\"4x2_1.img\", channel = \"q\")\n", "unknown channel 'q'");
  expectError("field b = images(\"4x2_%d.img\")\n", "needs count = N");
  setImageReader(nullptr);
  expectError("field b = image(\"4x2_1.img\", channel = \"r\")\n", "no image reader registered");
}
