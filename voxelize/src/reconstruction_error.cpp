// The reconstruction error of built grids (reconstruction_error.h), and
// measureFileError (voxelizer.h): the same measure on a file voxelize wrote.
#include "reconstruction_error.h"

#include "build.h"
#include "reporting.h"

#include "fileio/grid_contract.h"

#include <openvdb/math/Half.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace voxel {

namespace {

uint64_t splitmix(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
double unit(uint64_t h) { return double(h >> 11) * 0x1.0p-53; }  // [0, 1)

struct Region {
  int a[3];          // its first voxel (the key's coordinates)
  double lo[3], hi[3];  // the sampled index box: the cells [a - 1/2, b + 1/2] of voxels
                        // a..b, clipped to [imin, imax] (between the outermost centres)
  uint64_t key;
  uint64_t first = 0, count = 0;  // its samples
};

uint64_t regionKey(uint64_t seed, const int a[3]) {
  uint64_t k = splitmix(seed);
  for (int d = 0; d < 3; ++d) k = splitmix(k ^ uint64_t(uint32_t(a[d])));
  return k;
}

// Trilinear weights of the 8 voxels around index point p (q = (i << 2) | (j << 1) | k).
struct Stencil {
  Coord c0;
  double tri[8];
  explicit Stencil(const double p[3]) {
    double f[3], t[3];
    for (int d = 0; d < 3; ++d) f[d] = std::floor(p[d]), t[d] = p[d] - f[d];
    c0 = Coord(int(f[0]), int(f[1]), int(f[2]));
    for (int q = 0; q < 8; ++q) {
      int i = q >> 2, j = (q >> 1) & 1, k = q & 1;
      tri[q] = (i ? t[0] : 1 - t[0]) * (j ? t[1] : 1 - t[1]) * (k ? t[2] : 1 - t[2]);
    }
  }
  Coord at(int q) const { return c0.offsetBy(q >> 2, (q >> 1) & 1, q & 1); }
};

float stored(float v, bool half) { return half ? float(openvdb::math::half(v)) : v; }
openvdb::Vec3s stored(const openvdb::Vec3s& v, bool half) {
  return half ? openvdb::Vec3s(stored(v[0], true), stored(v[1], true), stored(v[2], true)) : v;
}

constexpr float kNotCounted = std::numeric_limits<float>::quiet_NaN();

ErrorStats statsOf(const std::string& name, const std::vector<float>& err) {
  ErrorStats s;
  s.quantity = name;
  std::vector<float> counted;
  double sum2 = 0;
  for (float e : err)
    if (!std::isnan(e)) {
      counted.push_back(e);
      sum2 += double(e) * double(e);
      s.max = std::max(s.max, double(e));
    }
  s.samples = counted.size();
  if (counted.empty()) return s;
  s.rms = std::sqrt(sum2 / double(counted.size()));
  size_t k = size_t(std::ceil(0.99 * double(counted.size()))) - 1;
  std::nth_element(counted.begin(), counted.begin() + k, counted.end());
  s.p99 = counted[k];
  return s;
}

// Plan p (its grid g) into what `t` measures, unless the stored fields alone are measured
// and p is not one (voxel/voxelizer.h, "voxelising to an error").
void addToTarget(MeasureTarget& t, const Plan& p, openvdb::GridBase::ConstPtr g, const Options& opt) {
  if (!opt.storedFields.empty() && !p.stored) return;
  if (p.kind == Plan::Density) t.measureOpacity = true;
  else t.attrs.push_back({&p, std::move(g)});
}

}  // namespace

MeasureTarget measureTargetOf(const BuiltGrids& b, const Options& opt) {
  MeasureTarget t;
  t.geo = &b.geo;
  t.delta = b.delta;
  t.density = b.density.get();
  t.opacity = b.opacity;
  t.half = opt.half;
  t.measureOpacity = false;
  for (size_t i = 0; i < b.plans.size(); ++i) addToTarget(t, b.plans[i], b.grids[i], opt);
  return t;
}

std::vector<ErrorStats> measureReconstructionError(const MeasureTarget& t, uint64_t samples,
                                                   uint64_t seed) {
  const Geometry& geo = *t.geo;
  // The regions: active leaves and tiles of the density, clipped to the index box.
  std::vector<Region> regions;
  auto addRegion = [&](const openvdb::CoordBBox& bb) {
    Region r;
    for (int d = 0; d < 3; ++d) {
      r.a[d] = bb.min()[d];
      r.lo[d] = std::max(bb.min()[d] - 0.5, double(geo.imin[d]));
      r.hi[d] = std::min(bb.max()[d] + 0.5, double(geo.imax[d]));
      // A one-voxel-thick index box along d: its single plane of centres.
      if (geo.imin[d] == geo.imax[d]) r.lo[d] = r.hi[d] = geo.imin[d];
      else if (!(r.lo[d] < r.hi[d])) return;
    }
    r.key = regionKey(seed, r.a);
    regions.push_back(r);
  };
  for (auto it = t.density->cbeginLeaf(); it; ++it)
    if (!it->isEmpty()) addRegion(it->getNodeBoundingBox());
  {
    auto it = t.density->cbeginValueOn();
    it.setMaxDepth(FloatTree::ValueOnCIter::LEAF_DEPTH - 1);  // tiles only
    for (; it; ++it)
      if (it.isTileValue()) {
        openvdb::CoordBBox bb;
        it.getBoundingBox(bb);
        addRegion(bb);
      }
  }
  auto volumeOf = [&](const Region& r) {
    double v = 1;
    for (int d = 0; d < 3; ++d) v *= geo.imin[d] == geo.imax[d] ? 1.0 : r.hi[d] - r.lo[d];
    return v;
  };
  double volume = 0;
  for (auto& r : regions) volume += volumeOf(r);
  uint64_t total = 0;
  for (auto& r : regions) {
    double v = volumeOf(r);
    double x = double(samples) * v / volume;
    double whole = std::floor(x);
    r.count = uint64_t(whole) + (unit(splitmix(r.key ^ 0xa11c0ULL)) < x - whole ? 1 : 0);
    r.first = total;
    total += r.count;
  }

  // The quantities: opacity, then the attributes.
  struct Quantity {
    std::string name;
    const MeasureTarget::Attr* attr = nullptr;  // null: the opacity
    bool asOpacity = false;                     // a view grid: compared as opacity
  };
  std::vector<Quantity> qs;
  if (t.measureOpacity) qs.push_back({"opacity", nullptr, false});
  for (auto& a : t.attrs) {
    bool view = a.plan->kind == Plan::Float && fileio::viewGridIndex(a.plan->name) >= 0;
    qs.push_back({a.plan->name, &a, view});
  }
  std::vector<std::vector<float>> err(qs.size(), std::vector<float>(total, kNotCounted));

  const double delta = t.delta;
  const bool half = t.half;
  struct Local {
    EvalCache cache;
  };
  tbb::enumerable_thread_specific<Local> locals;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, regions.size(), 16), [&](const tbb::blocked_range<size_t>& rg) {
    Local& L = locals.local();
    openvdb::tree::ValueAccessor<const FloatTree> dacc(*t.density);
    constexpr size_t kChunk = 256;
    float xs[kChunk], ys[kChunk], zs[kChunk], live[kChunk], comp[3][kChunk];
    double pts[kChunk][3];
    for (size_t ri = rg.begin(); ri != rg.end(); ++ri) {
      const Region& r = regions[ri];
      for (uint64_t s0 = 0; s0 < r.count; s0 += kChunk) {
        size_t n = size_t(std::min<uint64_t>(kChunk, r.count - s0));
        for (size_t j = 0; j < n; ++j) {
          uint64_t hj = splitmix(r.key + 3 * (s0 + j));
          for (int d = 0; d < 3; ++d) {
            double u = unit(splitmix(hj + uint64_t(d)));
            pts[j][d] = r.lo[d] + u * (r.hi[d] - r.lo[d]);
          }
          xs[j] = float((pts[j][0] - geo.o[0]) * geo.h);
          ys[j] = float((pts[j][1] - geo.o[1]) * geo.h);
          zs[j] = float((pts[j][2] - geo.o[2]) * geo.h);
        }
        L.cache.get(t.opacity).eval(xs, ys, zs, live, n);
        // The density's stencil at each point (kept for the attributes' weights).
        std::vector<Stencil> st;
        st.reserve(n);
        std::vector<std::array<float, 8>> dv(n);
        std::vector<float> oLive(n), oGrid(n);
        for (size_t j = 0; j < n; ++j) {
          st.emplace_back(pts[j]);
          double d = 0;
          for (int q = 0; q < 8; ++q) {
            dv[j][q] = stored(dacc.getValue(st[j].at(q)), half);
            d += st[j].tri[q] * dv[j][q];
          }
          oLive[j] = float(std::clamp(double(live[j]), 0.0, fileio::kMaxOpacity));
          oGrid[j] = float(fileio::densityToOpacity(d, delta));
        }
        const uint64_t base = r.first + s0;
        for (size_t qi = 0; qi < qs.size(); ++qi) {
          const Quantity& Q = qs[qi];
          float* out = err[qi].data() + base;
          if (!Q.attr) {
            for (size_t j = 0; j < n; ++j)
              if (oLive[j] > 0 || oGrid[j] > 0) out[j] = std::fabs(oLive[j] - oGrid[j]);
            continue;
          }
          const AttrSpec& spec = Q.attr->plan->spec;
          const size_t K = spec.progs.size();
          for (size_t k = 0; k < K; ++k) {
            if (spec.progs[k]) L.cache.get(spec.progs[k]).eval(xs, ys, zs, comp[k], n);
            else std::fill(comp[k], comp[k] + n, spec.constants[k]);
          }
          if (Q.asOpacity) {  // a view grid: sigma, compared as opacity
            auto g = openvdb::gridConstPtrCast<openvdb::FloatGrid>(Q.attr->grid);
            openvdb::tree::ValueAccessor<const FloatTree> acc(g->tree());
            for (size_t j = 0; j < n; ++j) {
              double sg = 0;
              for (int q = 0; q < 8; ++q) sg += st[j].tri[q] * stored(acc.getValue(st[j].at(q)), half);
              double a = fileio::densityToOpacity(comp[0][j], delta), b = fileio::densityToOpacity(sg, delta);
              if (a > 0 || b > 0) out[j] = float(std::fabs(a - b));
            }
            continue;
          }
          // The renderer's weights: trilinear x density, normalised; plain trilinear
          // where the 8 voxels hold no density.
          auto weights = [&](size_t j, double w[8]) {
            double tot = 0;
            for (int q = 0; q < 8; ++q) tot += (w[q] = dv[j][q] > 0 ? st[j].tri[q] * dv[j][q] : 0.0);
            if (tot > 0) for (int q = 0; q < 8; ++q) w[q] /= tot;
            else for (int q = 0; q < 8; ++q) w[q] = st[j].tri[q];
          };
          if (Q.attr->plan->kind == Plan::Color) {
            auto g = openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(Q.attr->grid);
            openvdb::tree::ValueAccessor<const Vec3Tree> acc(g->tree());
            for (size_t j = 0; j < n; ++j) {
              if (!(oLive[j] > 0)) continue;
              double w[8], c[3] = {0, 0, 0};
              weights(j, w);
              for (int q = 0; q < 8; ++q) {
                if (w[q] == 0) continue;
                openvdb::Vec3s v = stored(acc.getValue(st[j].at(q)), half);
                for (int k = 0; k < 3; ++k) c[k] += w[q] * v[k];
              }
              double e = 0;
              for (int k = 0; k < 3; ++k) e = std::max(e, std::fabs(c[k] - comp[k][j]));
              out[j] = float(e);
            }
          } else if (Q.attr->plan->stored) {
            // A stored field: plain trilinear (render --field), at every sample, in
            // matter or between its shells.
            auto g = openvdb::gridConstPtrCast<openvdb::FloatGrid>(Q.attr->grid);
            openvdb::tree::ValueAccessor<const FloatTree> acc(g->tree());
            for (size_t j = 0; j < n; ++j) {
              double c = 0;
              for (int q = 0; q < 8; ++q) c += st[j].tri[q] * stored(acc.getValue(st[j].at(q)), half);
              out[j] = float(std::fabs(c - comp[0][j]));
            }
          } else {
            auto g = openvdb::gridConstPtrCast<openvdb::FloatGrid>(Q.attr->grid);
            openvdb::tree::ValueAccessor<const FloatTree> acc(g->tree());
            for (size_t j = 0; j < n; ++j) {
              if (!(oLive[j] > 0)) continue;
              double w[8], c = 0;
              weights(j, w);
              for (int q = 0; q < 8; ++q)
                if (w[q] != 0) c += w[q] * stored(acc.getValue(st[j].at(q)), half);
              out[j] = float(std::fabs(c - comp[0][j]));
            }
          }
        }
      }
    }
  });

  std::vector<ErrorStats> out;
  for (size_t qi = 0; qi < qs.size(); ++qi) out.push_back(statsOf(qs[qi].name, err[qi]));
  return out;
}

std::vector<ErrorStats> measureFileError(const field::Scene& scene, const Options& opt,
                                         const std::string& vdbPath, uint64_t samples,
                                         uint64_t seed) {
  openvdb::initialize();
  openvdb::GridPtrVecPtr grids;
  openvdb::MetaMap::Ptr meta;
  try {
    openvdb::io::File f(vdbPath);
    f.open();
    grids = f.getGrids();
    meta = f.getMetadata();
    f.close();
  } catch (const std::exception& e) {
    throw VoxelizeError("cannot read " + vdbPath + ": " + e.what());
  }
  auto find = [&](const std::string& name) -> openvdb::GridBase::Ptr {
    for (auto& g : *grids)
      if (g->getName() == name) return g;
    return nullptr;
  };
  auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(find(fileio::kDensityGrid));
  if (!density) throw VoxelizeError(vdbPath + " has no float '" + fileio::kDensityGrid + "' grid");
  double lo[3], hi[3];
  try {
    auto bmin = meta->metaValue<openvdb::Vec3d>(fileio::kMetaBoundsMin);
    auto bmax = meta->metaValue<openvdb::Vec3d>(fileio::kMetaBoundsMax);
    for (int d = 0; d < 3; ++d) lo[d] = bmin[d], hi[d] = bmax[d];
  } catch (const std::exception&) {
    throw VoxelizeError(vdbPath + " has no bounds metadata (not written by voxelize)");
  }
  const double delta = meta->metaValue<double>(fileio::kMetaSamplingDistance);
  Geometry geo = latticeFor(lo, hi, density->voxelSize()[0]);
  std::vector<Plan> plans = planFields(scene, opt);
  std::unordered_map<field::NodeId, field::NodeId> memo;
  ProgPtr opacity = compileInFrame(scene, geo, memo, scene.root.anyView(*scene.dag));
  MeasureTarget t;
  t.geo = &geo;
  t.delta = delta;
  t.density = &density->tree();
  t.opacity = opacity;
  t.half = opt.half;
  t.measureOpacity = false;
  for (auto& p : plans) {
    for (field::NodeId n : p.spec.nodes)
      p.spec.progs.push_back(n == field::kNoNode ? nullptr : compileInFrame(scene, geo, memo, n));
    if (p.kind == Plan::Density) continue;
    openvdb::GridBase::Ptr g = find(p.name);
    bool ok = g && (p.kind == Plan::Color ? g->isType<openvdb::Vec3SGrid>() : g->isType<openvdb::FloatGrid>());
    if (!ok) throw VoxelizeError(vdbPath + " has no grid '" + p.name + "' of the expected type");
  }
  for (auto& p : plans) addToTarget(t, p, p.kind == Plan::Density ? nullptr : find(p.name), opt);
  return measureReconstructionError(t, samples, seed);
}

}  // namespace voxel
