// Tests of voxelize --tolerance: the reconstruction error measure against cases with a
// known answer (a field trilinear reconstructs exactly; a quadratic one, whose error is
// h^2 f''/8 at most and h^2 f'' / (2 sqrt(30)) in RMS), its determinism, and files written
// to a tolerance meeting it when re-measured with other sample points.
#include "fileio/grid_contract.h"
#include "voxel/voxelizer.h"

#include "field/dag.h"
#include "field/scene.h"

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include "support/temp_file.h"

#include <cmath>
#include <fstream>
#include <string>

using field::Dag;
using field::NodeId;
using field::Op;

namespace {

field::Scene boxScene(double delta = 0.01) {
  field::Scene s;
  s.dag = std::make_shared<Dag>();
  s.render.samplingDistance = delta;
  s.path = "<test>";
  return s;
}

voxel::Options boxOpt(int res) {
  voxel::Options o;
  o.resolution = res;
  o.hasBounds = true;
  for (int d = 0; d < 3; ++d) o.boundsMin[d] = -1, o.boundsMax[d] = 1;
  o.quiet = true;
  return o;
}

// O = 1 - exp(-sigma * Delta) for a density sigma given as an expression.
NodeId opacityOfDensity(Dag& d, NodeId sigma, double delta) {
  return d.sub(d.constant(1), d.make(Op::Exp, d.neg(d.mul(sigma, d.constant(delta)))));
}

const voxel::ErrorStats& stat(const std::vector<voxel::ErrorStats>& v, const std::string& q) {
  for (auto& e : v)
    if (e.quantity == q) return e;
  static voxel::ErrorStats none;
  ADD_FAILURE() << "no quantity " << q;
  return none;
}

std::vector<voxel::ErrorStats> measureAt(const field::Scene& s, const voxel::Options& o,
                                         const std::string& name, uint64_t seed = 1) {
  testsupport::TempFile f(name);
  voxel::voxelizeScene(s, o, f.path);
  return voxel::measureFileError(s, o, f.path, 1 << 16, seed);
}

}  // namespace

// A density linear in x (sigma = 20 + 10 x) and a red linear in y and z: the renderer's
// reconstruction (trilinear density -> opacity; density-weighted trilinear colour, whose
// weights factor when the density varies along x only) is exact up to float rounding.
TEST(ReconstructionError, LinearFieldsAreExact) {
  field::Scene s = boxScene();
  Dag& d = *s.dag;
  s.root.opacity = opacityOfDensity(d, d.add(d.constant(20), d.mul(d.constant(10), d.x())), 0.01);
  s.root.attributes["red"] = d.add(d.constant(0.5), d.add(d.mul(d.constant(0.25), d.y()),
                                                         d.mul(d.constant(0.1), d.z())));
  auto e = measureAt(s, boxOpt(24), "linear.vdb");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_GT(stat(e, "opacity").samples, 60000u);
  EXPECT_LT(stat(e, "opacity").max, 2e-6);
  EXPECT_LT(stat(e, "color").max, 2e-6);
}

// red = x^2 on constant opacity: the trilinear error in a cell is h^2 s (1 - s) (s the
// fraction across it), at most h^2 / 4 = h^2 f''/8, RMS h^2 / sqrt(30) over uniform s.
TEST(ReconstructionError, QuadraticAttributeMatchesTheInterpolationError) {
  field::Scene s = boxScene();
  Dag& d = *s.dag;
  s.root.opacity = d.constant(0.5);
  s.root.attributes["red"] = d.mul(d.x(), d.x());
  for (int res : {16, 32}) {
    const double h = 2.0 / res;
    auto e = measureAt(s, boxOpt(res), "quadratic.vdb");
    const auto& c = stat(e, "color");
    EXPECT_LE(c.max, h * h / 4 * (1 + 1e-4)) << res;
    EXPECT_NEAR(c.rms, h * h / std::sqrt(30.0), 0.02 * h * h / std::sqrt(30.0)) << res;
    EXPECT_LT(stat(e, "opacity").max, 1e-6) << res;  // constant: exact
  }
}

// sigma = 10 + 20 x^2: the density's interpolation error is at most 20 h^2 / 4, the
// opacity's at most Delta times that (dO/dsigma = Delta exp(-sigma Delta) <= Delta), and
// it falls like h^2.
TEST(ReconstructionError, QuadraticDensityConvergesAtSecondOrder) {
  const double delta = 0.01;
  field::Scene s = boxScene(delta);
  Dag& d = *s.dag;
  s.root.opacity = opacityOfDensity(d, d.add(d.constant(10), d.mul(d.constant(20), d.mul(d.x(), d.x()))), delta);
  auto e16 = measureAt(s, boxOpt(16), "q16.vdb"), e32 = measureAt(s, boxOpt(32), "q32.vdb");
  for (auto [e, res] : {std::pair{&e16, 16}, std::pair{&e32, 32}}) {
    double h = 2.0 / res;
    EXPECT_LE(stat(*e, "opacity").max, delta * 20 * h * h / 4 * (1 + 1e-3)) << res;
    EXPECT_GT(stat(*e, "opacity").rms, 0) << res;
  }
  double order = std::log2(stat(e16, "opacity").rms / stat(e32, "opacity").rms);
  EXPECT_NEAR(order, 2.0, 0.1);
}

// The sample points are hashed from the seed: the same statistics for any thread count,
// other statistics (close ones) for another seed.
TEST(ReconstructionError, DeterministicPerSeed) {
  field::Scene s = boxScene();
  Dag& d = *s.dag;
  s.root.opacity = d.constant(0.5);
  s.root.attributes["red"] = d.make(Op::Sin, d.mul(d.constant(3), d.x()));
  voxel::Options one = boxOpt(20), two = boxOpt(20);
  one.threads = 1, two.threads = 2;
  auto a = measureAt(s, one, "det1.vdb", 7), b = measureAt(s, two, "det2.vdb", 7),
       c = measureAt(s, one, "det3.vdb", 8);
  EXPECT_EQ(stat(a, "color").rms, stat(b, "color").rms);
  EXPECT_EQ(stat(a, "color").p99, stat(b, "color").p99);
  EXPECT_EQ(stat(a, "color").samples, stat(b, "color").samples);
  EXPECT_NE(stat(a, "color").rms, stat(c, "color").rms);
  EXPECT_NEAR(stat(a, "color").rms, stat(c, "color").rms, 0.05 * stat(a, "color").rms);
}

// A smooth scene voxelised to a tolerance: the file meets it when re-measured with other
// points, its metadata records it, and the level before did not meet it.
TEST(VoxelizeToTolerance, OutputMeetsItsToleranceWhenRemeasured) {
  field::Scene s = boxScene();
  Dag& d = *s.dag;
  NodeId r2 = d.add(d.add(d.mul(d.x(), d.x()), d.mul(d.y(), d.y())), d.mul(d.z(), d.z()));
  // A smooth blob: O = 0.6 exp(-3 r^2), red = 0.5 + 0.5 sin(4 x).
  s.root.opacity = d.mul(d.constant(0.6), d.make(Op::Exp, d.mul(d.constant(-3), r2)));
  s.root.attributes["red"] = d.add(d.constant(0.5), d.mul(d.constant(0.5), d.make(Op::Sin, d.mul(d.constant(4), d.x()))));
  voxel::ToleranceOptions t;
  t.tolerance = 2e-3;
  t.startResolution = 16;
  testsupport::TempFile f("tol.vdb");
  voxel::Options o = boxOpt(0);
  voxel::ToleranceStats ts = voxel::voxelizeToTolerance(s, o, t, f.path);
  ASSERT_TRUE(ts.met) << ts.capReason;
  ASSERT_GE(ts.levels.size(), 2u);
  double worstBefore = 0;
  for (auto& e : ts.levels[ts.levels.size() - 2].errors) worstBefore = std::max(worstBefore, e.rms);
  EXPECT_GT(worstBefore, t.tolerance);
  EXPECT_EQ(ts.stats.resolution, ts.levels.back().resolution);
  auto again = voxel::measureFileError(s, o, f.path, 1 << 17, 12345);
  ASSERT_EQ(again.size(), 2u);
  for (auto& e : again) {
    EXPECT_GT(e.samples, 10000u) << e.quantity;
    EXPECT_LE(e.rms, t.tolerance * 1.05) << e.quantity;
  }
  openvdb::io::File file(f.path);
  file.open();
  auto meta = file.getMetadata();
  file.close();
  EXPECT_EQ(meta->metaValue<double>(fileio::kMetaTolerance), t.tolerance);
  EXPECT_LE(meta->metaValue<double>(fileio::kMetaAchievedError), t.tolerance);
  EXPECT_TRUE(meta->metaValue<bool>(fileio::kMetaToleranceMet));
  EXPECT_EQ(meta->metaValue<int32_t>(fileio::kMetaResolution), ts.stats.resolution);
}

// A jump in opacity (a ball of O = 0.5) converges slowly; stopped by --max-res the
// finest grid is written and the result says the tolerance was not met.
TEST(VoxelizeToTolerance, CapReachedWritesTheFinestGrid) {
  field::Scene s = boxScene();
  Dag& d = *s.dag;
  NodeId r2 = d.add(d.add(d.mul(d.x(), d.x()), d.mul(d.y(), d.y())), d.mul(d.z(), d.z()));
  s.root.opacity = d.select(d.make(Op::Le, r2, d.constant(0.5)), d.constant(0.5), d.constant(0.0));
  voxel::ToleranceOptions t;
  t.tolerance = 0.05;
  t.startResolution = 16;
  t.maxResolution = 24;
  testsupport::TempFile f("cap.vdb");
  voxel::ToleranceStats ts = voxel::voxelizeToTolerance(s, boxOpt(0), t, f.path);
  EXPECT_FALSE(ts.met);
  EXPECT_NE(ts.capReason.find("--max-res 24"), std::string::npos) << ts.capReason;
  EXPECT_EQ(ts.stats.resolution, 24);
  EXPECT_NE(voxel::formatToleranceSummary(ts).find("warning"), std::string::npos);
  openvdb::io::File file(f.path);
  file.open();
  EXPECT_FALSE(file.getMetadata()->metaValue<bool>(fileio::kMetaToleranceMet));
  file.close();
}

TEST(VoxelizeToTolerance, BadTolerancesAreRefusedBeforeAnyWork) {
  field::Scene s = boxScene();
  s.root.opacity = s.dag->constant(0.5);
  testsupport::TempFile f("bad.vdb");
  for (double e : {0.0, -1.0, std::nan(""), double(INFINITY), 1e-9}) {
    voxel::ToleranceOptions t;
    t.tolerance = e;
    EXPECT_THROW(voxel::voxelizeToTolerance(s, boxOpt(0), t, f.path), voxel::VoxelizeError) << e;
    EXPECT_FALSE(std::ifstream(f.path).good()) << e;
  }
}
