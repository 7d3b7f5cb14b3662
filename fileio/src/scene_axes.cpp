// The axes of voxelize's files (scene_axes.h): the signed permutation that turns the
// scene's up axis onto +Z, composed into grid transforms, recorded and undone.
#include "fileio/scene_axes.h"

#include "fileio/grid_contract.h"

#include <cmath>
#include <set>
#include <stdexcept>

namespace fileio {

namespace {

const char* kAxisNames = "xyz";

std::string signedAxis(int sign, int axis) {
  return std::string(sign < 0 ? "-" : "+") + kAxisNames[axis];
}

// Post-multiplies each distinct transform of `grids` once by `m`.
void postMultiplyTransforms(openvdb::GridPtrVec& grids, const openvdb::Mat4d& m) {
  std::set<const openvdb::math::Transform*> done;
  for (auto& g : grids) {
    if (!g) continue;
    openvdb::math::Transform& xf = g->transform();
    // Transform::postMult simplifies the affine result: a diagonal matrix comes back as
    // the (uniform) scale(-translate) map it was.
    if (done.insert(&xf).second) xf.postMult(m);
  }
}

}  // namespace

bool SceneAxes::identity() const {
  for (int i = 0; i < 3; ++i)
    if (axis[i] != i || sign[i] != 1) return false;
  return true;
}

openvdb::Vec3d SceneAxes::sceneUp() const {
  openvdb::Vec3d up(0, 0, 0);
  up[axis[2]] = sign[2];
  return up;
}

openvdb::Vec3d SceneAxes::toFile(const openvdb::Vec3d& v) const {
  return {sign[0] * v[axis[0]], sign[1] * v[axis[1]], sign[2] * v[axis[2]]};
}

openvdb::Mat4d SceneAxes::matrix() const {
  // Row-vector convention: file_j = sum_i scene_i * m(i, j), and file_j = sign_j *
  // scene_{axis_j}, so m(axis_j, j) = sign_j.
  openvdb::Mat4d m = openvdb::Mat4d::zero();
  for (int j = 0; j < 3; ++j) m(axis[j], j) = sign[j];
  m(3, 3) = 1;
  return m;
}

std::string SceneAxes::describe() const {
  std::string s;
  for (int i = 0; i < 3; ++i)
    s += std::string(i ? ", " : "") + "file " + signedAxis(1, i) + " = scene " +
         signedAxis(sign[i], axis[i]);
  return s;
}

SceneAxes sceneAxesForUp(const double up[3]) {
  int a = 1, s = 1;  // +Y unless the vector says otherwise
  double best = 0;
  for (int i = 0; i < 3; ++i)
    if (std::isfinite(up[i]) && std::fabs(up[i]) > best) best = std::fabs(up[i]), a = i, s = up[i] < 0 ? -1 : 1;
  if (!(best > 0)) a = 1, s = 1;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(up[i])) a = 1, s = 1;
  SceneAxes r;
  // The smallest rotation taking the signed axis (a, s) onto +Z (table in the header).
  auto set = [&r](int a0, int s0, int a1, int s1, int a2, int s2) {
    r.axis[0] = a0, r.sign[0] = s0, r.axis[1] = a1, r.sign[1] = s1, r.axis[2] = a2, r.sign[2] = s2;
  };
  if (a == 2 && s > 0) set(0, 1, 1, 1, 2, 1);
  if (a == 2 && s < 0) set(0, 1, 1, -1, 2, -1);
  if (a == 1 && s > 0) set(0, 1, 2, -1, 1, 1);
  if (a == 1 && s < 0) set(0, 1, 2, 1, 1, -1);
  if (a == 0 && s > 0) set(2, -1, 1, 1, 0, 1);
  if (a == 0 && s < 0) set(2, 1, 1, 1, 0, -1);
  return r;
}

void applySceneAxes(openvdb::GridPtrVec& grids, const SceneAxes& axes) {
  if (!axes.identity()) postMultiplyTransforms(grids, axes.matrix());
}

void writeSceneAxes(openvdb::MetaMap& meta, const SceneAxes& axes) {
  meta.removeMeta(kMetaSceneToFile);
  meta.removeMeta(kMetaSceneUp);
  meta.removeMeta(kMetaAxes);
  meta.insertMeta(kMetaSceneToFile, openvdb::Mat4DMetadata(axes.matrix()));
  meta.insertMeta(kMetaSceneUp, openvdb::Vec3DMetadata(axes.sceneUp()));
  meta.insertMeta(kMetaAxes, openvdb::StringMetadata(axes.describe() + (axes.identity()
      ? " (the scene's own axes, voxelize --scene-axes)"
      : " (the scene's up axis onto +Z, Blender's up)")));
}

bool readSceneAxes(const openvdb::GridBase& grid, const openvdb::MetaMap* fileMeta,
                   const std::string& path, SceneAxes& out) {
  auto m = grid.getMetadata<openvdb::Mat4DMetadata>(kMetaSceneToFile);
  if (!m && fileMeta) m = fileMeta->getMetadata<openvdb::Mat4DMetadata>(kMetaSceneToFile);
  if (!m) return false;
  const openvdb::Mat4d& a = m->value();
  SceneAxes r;
  bool ok = a(3, 3) == 1 && a(0, 3) == 0 && a(1, 3) == 0 && a(2, 3) == 0 && a(3, 0) == 0 &&
            a(3, 1) == 0 && a(3, 2) == 0;
  bool used[3] = {false, false, false};
  for (int j = 0; j < 3 && ok; ++j) {
    int found = 0;
    for (int i = 0; i < 3; ++i) {
      if (a(i, j) == 0) continue;
      if (std::fabs(a(i, j)) != 1 || used[i]) ok = false;
      r.axis[j] = i, r.sign[j] = a(i, j) < 0 ? -1 : 1, used[i] = true, ++found;
    }
    if (found != 1) ok = false;
  }
  if (!ok)
    throw std::runtime_error("'" + path + "': grid '" + grid.getName() + "': its " +
                             kMetaSceneToFile + " metadata is not a rotation of the axes (" +
                             a.str() + ")");
  out = r;
  return true;
}

bool undoSceneAxes(openvdb::GridPtrVec& grids, const openvdb::MetaMap* fileMeta,
                   const std::string& path, SceneAxes* axes) {
  bool any = false;
  // Each grid by its own record (one file has one, but nothing requires it); a transform
  // shared by several grids is undone once.
  std::set<const openvdb::math::Transform*> done;
  for (auto& g : grids) {
    SceneAxes ax;
    if (!g || !readSceneAxes(*g, fileMeta, path, ax)) continue;
    if (!any && axes) *axes = ax;
    any = true;
    if (ax.identity() || !done.insert(&g->transform()).second) continue;
    // The inverse of a signed permutation is its transpose, exactly.
    g->transform().postMult(ax.matrix().transpose());
  }
  return any;
}

}  // namespace fileio
