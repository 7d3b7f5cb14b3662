// GridSource's sampler: opacity and optical depth from the density grid (or this class
// of rays' view grid), shading attributes interpolated with density-weighted trilinear
// weights (so apron voxels never bleed another object's value into a surface, whatever
// the file holds there), normals from the gradient of the geometry grid's interpolant,
// and the fallback source for every attribute the file lacks.
#include "grid_channel.h"
#include "grid_source_impl.h"

#include <algorithm>
#include <cmath>
#include <memory>

namespace render {

namespace {

class GridSampler : public FieldSampler {
 public:
  GridSampler(const GridSource::Impl& m, RayClass cls)
      : m_(m),
        density_(*m.density, m.origin, m.densityTable.get()),
        ranges_(m.views[int(cls)] ? m.viewRanges[int(cls)].get() : m.densityRanges.get()),
        rangeAcc_((m.views[int(cls)] ? m.views[int(cls)] : m.density)->tree()) {
    if (m.views[int(cls)])
      view_ = std::make_unique<FloatChannel>(*m.views[int(cls)], m.origin,
                                             m.viewTable[int(cls)].get());
    if (m.color) color_ = std::make_unique<VecSampler>(colorAcc(), m.color->transform());
    if (m.colorTable && !m.colorTable->empty()) colorTable_ = m.colorTable.get();
    for (int i = 0; i < kNumAttr; ++i)
      if (m.attr[i])
        attr_[i] = std::make_unique<FloatChannel>(*m.attr[i], m.origin, m.attrTable[i].get());
    if (m.geometry)
      geometry_ = std::make_unique<FloatChannel>(*m.geometry, m.origin, m.geometryTable.get());
    if (m.fallback) fallback_ = m.fallback->makeSampler();
  }

  void opacity(const float* x, const float* y, const float* z, float* out, size_t n) override {
    const FloatChannel& d = view_ ? *view_ : density_;
    for (size_t i = 0; i < n; ++i) out[i] = m_.opacityOf(d.at(x[i], y[i], z[i]));
  }
  void opticalDepth(const float* x, const float* y, const float* z, float* out,
                    size_t n) override {
    const FloatChannel& d = view_ ? *view_ : density_;
    if (m_.levelSet) {
      for (size_t i = 0; i < n; ++i) out[i] = m_.tauOf(d.at(x[i], y[i], z[i]));
      return;
    }
    // Fog: tauOf without its per-sample branches (the same values).
    const float k = m_.tauScale();
    for (size_t i = 0; i < n; ++i) out[i] = fileio::densityToTau(d.at(x[i], y[i], z[i]), k);
  }

  void scalar(const float* x, const float* y, const float* z, float* out, size_t n) override {
    for (size_t i = 0; i < n; ++i) out[i] = geometryValue(x[i], y[i], z[i]);
  }

  void shading(const float* x, const float* y, const float* z, size_t n,
               ShadingBlock& o) override {
    if (fallback_) {
      fallback_->shading(x, y, z, n, o);
    } else {
      const bool thirdPartyFog = !m_.ours && !m_.levelSet;
      for (size_t i = 0; i < n; ++i) {
        o.r[i] = o.g[i] = o.b[i] = thirdPartyFog ? m_.albedo : 1.f;
        // Third-party fog: isotropic single scattering (no ambient, no normal).
        o.ka[i] = thirdPartyFog ? 0.f : 0.2f;
        o.kd[i] = thirdPartyFog ? 1.f : 0.8f;
        o.ks[i] = thirdPartyFog ? 0.f : 0.2f;
        o.shin[i] = 20.f;
        o.refl[i] = 0.f;
        o.refr[i] = 0.f;
        o.ior[i] = 1.f;
      }
    }
    // Attributes are interpolated with weights trilinear x density of each of the 8
    // voxels, so voxels without density (apron voxels) never reach a surface. voxelize
    // now extrapolates its aprons from the matter beside them (kMetaAttributeApron), but
    // in older files and other writers' they hold whatever the scene's field is there —
    // another object's colour, a CVG tie — which plain trilinear interpolation would
    // bleed into the object's surface.
    float* dst[kNumAttr] = {o.ka, o.kd, o.ks, o.shin, o.refl, o.refr, o.ior, o.recv};
    bool anyAttr = bool(color_);
    for (int a = 0; a < kNumAttr; ++a) anyAttr |= bool(attr_[a]);
    for (size_t i = 0; anyAttr && i < n; ++i) {
      openvdb::Coord c0;
      float w[8];
      if (!density_.weights(x[i], y[i], z[i], c0, w)) {  // no density: plain trilinear
        if (color_) {
          openvdb::Vec3s c = color_->wsSample(density_.world(x[i], y[i], z[i]));
          o.r[i] = c[0];
          o.g[i] = c[1];
          o.b[i] = c[2];
        }
        for (int a = 0; a < kNumAttr; ++a)
          if (attr_[a]) dst[a][i] = attr_[a]->at(x[i], y[i], z[i]);
        continue;
      }
      if (color_) {
        openvdb::Vec3s sum(0.f);
        for (int q = 0; q < 8; ++q)
          if (w[q] > 0.f) sum += colorVoxel(c0.offsetBy(q >> 2, (q >> 1) & 1, q & 1)) * w[q];
        o.r[i] = sum[0];
        o.g[i] = sum[1];
        o.b[i] = sum[2];
      }
      for (int a = 0; a < kNumAttr; ++a) {
        if (!attr_[a]) continue;
        float sum = 0.f;
        for (int q = 0; q < 8; ++q)
          if (w[q] > 0.f) sum += attr_[a]->voxel(c0.offsetBy(q >> 2, (q >> 1) & 1, q & 1)) * w[q];
        dst[a][i] = sum;
      }
    }
    // Normals: the gradient of the trilinear interpolant of the geometry grid (the
    // density when there is none; for our files that is a monotone map of opacity, so
    // the direction is the opacity gradient's).
    const bool gradientFromGrid =
        geometry_ || (!m_.fallbackGeometry && (m_.ours || m_.levelSet));
    for (size_t i = 0; i < n; ++i) {
      if (!gradientFromGrid) {
        if (!fallback_) o.gx[i] = o.gy[i] = o.gz[i] = 0.f;
        continue;
      }
      openvdb::Vec3d g = geometry_ ? geometry_->gradient(x[i], y[i], z[i])
                                   : density_.gradient(x[i], y[i], z[i]);
      if (!geometry_ && m_.levelSet) g = -g;  // geometry = -distance: inside is higher
      o.gx[i] = float(g.x());
      o.gy[i] = float(g.y());
      o.gz[i] = float(g.z());
    }
  }

  double maxOpacity(const Aabb&) override { return 1.0; }  // fillOccupancy serves

  bool blockTauRange(int bx, int by, int bz, float& lo, float& hi) override {
    if (!ranges_) return false;
    const BlockRanges::Range r = ranges_->rangeAt(bx, by, bz, rangeAcc_);
    const float k = m_.tauScale();  // densityToTau is monotone in the density
    lo = fileio::densityToTau(r.lo, k);
    hi = fileio::densityToTau(r.hi, k);
    return true;
  }
  bool cellTauRange(int cx, int cy, int cz, float& lo, float& hi) override {
    if (!ranges_) return false;
    const FloatChannel& d = view_ ? *view_ : density_;
    float v[8];
    d.corners(cx, cy, cz, v);
    float a = v[0], b = v[0];
    for (int q = 1; q < 8; ++q) {
      a = std::min(a, v[q]);
      b = std::max(b, v[q]);
    }
    const float k = m_.tauScale();
    lo = fileio::densityToTau(a, k);
    hi = fileio::densityToTau(b, k);
    return true;
  }

 private:
  openvdb::Vec3s colorVoxel(const openvdb::Coord& c) const {
    if (colorTable_)
      if (const openvdb::Vec3s* t = colorTable_->block(c.x() >> 3, c.y() >> 3, c.z() >> 3))
        return t[((c.x() & 7) << 6) | ((c.y() & 7) << 3) | (c.z() & 7)];
    return colorAcc_->getValue(c);
  }
  openvdb::Vec3SGrid::ConstAccessor& colorAcc() {
    colorAcc_ = std::make_unique<openvdb::Vec3SGrid::ConstAccessor>(m_.color->getConstAccessor());
    return *colorAcc_;
  }
  float geometryValue(float x, float y, float z) const {
    if (geometry_) return geometry_->at(x, y, z);
    float v = density_.at(x, y, z);
    return m_.levelSet ? -v : m_.opacityOf(v);
  }

  const GridSource::Impl& m_;
  FloatChannel density_;               // what any class of rays sees; attribute weights
  std::unique_ptr<FloatChannel> view_;  // this sampler's class, when the file has views
  std::unique_ptr<openvdb::Vec3SGrid::ConstAccessor> colorAcc_;
  std::unique_ptr<VecSampler> color_;
  const BlockTable<openvdb::Vec3STree>* colorTable_ = nullptr;
  std::unique_ptr<FloatChannel> attr_[kNumAttr];
  std::unique_ptr<FloatChannel> geometry_;
  std::unique_ptr<FieldSampler> fallback_;
  const BlockRanges* ranges_;  // of the grid opacity comes from, when it has a lattice
  openvdb::tree::ValueAccessor<const openvdb::FloatTree> rangeAcc_;
};

}  // namespace

std::unique_ptr<FieldSampler> makeGridSampler(const GridSource::Impl& m, RayClass cls) {
  return std::make_unique<GridSampler>(m, cls);
}

}  // namespace render
