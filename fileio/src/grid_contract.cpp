// The density mapping and the name look-ups (view grids, which aprons are extrapolated)
// of the grid contract (grid_contract.h).
#include "fileio/grid_contract.h"

#include <cmath>

namespace fileio {

int viewGridIndex(const std::string& name) {
  for (int c = 0; c < kNumViewGrids; ++c)
    if (name == kViewGrids[c]) return c;
  return -1;
}

bool apronExtrapolated(const std::string& name) {
  return name != kDensityGrid && name != kGeometryGrid && viewGridIndex(name) < 0;
}

double opacityToDensity(double opacity, double delta) {
  if (!(opacity > 0.0)) return 0.0;  // also NaN
  if (opacity > kMaxOpacity) opacity = kMaxOpacity;
  return -std::log1p(-opacity) / delta;
}

double densityToOpacity(double density, double delta) {
  if (!(density > 0.0)) return 0.0;
  double o = -std::expm1(-density * delta);
  return o > kMaxOpacity ? kMaxOpacity : o;
}

double maxDensity(double delta) { return -std::log1p(-kMaxOpacity) / delta; }

const char* opacityMappingDescription() {
  return "density = -ln(1 - O) / Delta with O clamped to [0, 1 - 1e-6] "
         "(cap: density <= 13.8155 / Delta); inverse O = 1 - exp(-density * Delta)";
}

}  // namespace fileio
