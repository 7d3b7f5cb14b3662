// The voxeliser's message formats and its summary (reporting.h, voxelizer.h).
#include "reporting.h"

#include <iomanip>
#include <sstream>

namespace voxel {

std::string fmtDouble(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string fmtBytes(double b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024 && u < 4) {
    b /= 1024;
    ++u;
  }
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(u == 0 ? 0 : 1);
  s << b << " " << units[u];
  return s.str();
}

std::string boundsString(const double lo[3], const double hi[3]) {
  std::ostringstream s;
  s << "(" << lo[0] << ", " << lo[1] << ", " << lo[2] << ") - (" << hi[0] << ", " << hi[1]
    << ", " << hi[2] << ")";
  return s.str();
}

std::string formatSummary(const Stats& st) {
  std::ostringstream s;
  s << "grids written: " << st.grids.size() << "\n";
  for (auto& g : st.grids)
    s << "  " << g.name << " (" << g.type << "): " << g.activeVoxels << " active voxels, "
      << g.activeTiles << " tiles, " << g.leaves << " leaves, " << fmtBytes(double(g.memoryBytes))
      << ", " << g.evaluations << " evaluations\n";
  if (st.localOrigin[0] != 0 || st.localOrigin[1] != 0 || st.localOrigin[2] != 0)
    s << "local frame: fields evaluated relative to (" << std::setprecision(12)
      << st.localOrigin[0] << ", " << st.localOrigin[1] << ", " << st.localOrigin[2]
      << std::setprecision(6) << ") (far from the world origin)\n";
  s << "resolution: " << st.resolution << " (voxel size " << fmtDouble(st.voxelSize) << ", bounds "
    << boundsString(st.boundsMin, st.boundsMax) << ")\n";
  if (!st.axes.empty()) s << "axes: " << st.axes << "\n";
  s << "active voxels: " << st.activeVoxels << ", active tiles: " << st.activeTiles << "\n";
  s << "memory: " << fmtBytes(double(st.memoryBytes)) << " (estimated beforehand: "
    << fmtBytes(double(st.estimatedBytes)) << ")\n";
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "time: " << st.seconds << " s\n";
  s << "field evaluations: " << st.fieldEvaluations << " (" << st.evaluationsPerActiveVoxel
    << " per active voxel; density " << st.densityEvaluationsPerActiveVoxel << "), "
    << st.intervalEvaluations << " interval evaluations\n";
  for (auto& r : st.nonFinite)
    s << "warning: field '" << r.field << "' produced " << r.count
      << " non-finite values, e.g. at (" << r.x << ", " << r.y << ", " << r.z << "); "
      << r.replacement << "\n";
  for (auto& w : st.warnings) s << "warning: " << w << "\n";
  return s.str();
}

}  // namespace voxel
