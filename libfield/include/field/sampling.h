// Correct sampling (paper section 4.2): opacity in a scene is defined for the global
// sampling distance Delta; a renderer stepping by delta corrects each sample with
//     O' = 1 - (1 - O)^(delta / Delta)
// computed stably as -expm1((delta / Delta) * log1p(-O)). O <= 0 gives 0, O >= 1
// gives 1 (for any delta > 0), NaN gives 0, and delta -> 0 gives O' -> 0 smoothly.
#pragma once
#include <cmath>

namespace field {

inline double correctOpacity(double O, double delta, double Delta) {
  if (!(O > 0)) return 0.0;          // also NaN
  if (O >= 1) return 1.0;
  if (!(delta > 0) || !(Delta > 0)) return 0.0;
  return -std::expm1((delta / Delta) * std::log1p(-O));
}

// Float version for the integrator's inner loop: `ratio` = delta / Delta.
inline float correctOpacityF(float O, float ratio) {
  if (!(O > 0.f)) return 0.f;
  if (O >= 1.f) return 1.f;
  return -std::expm1(ratio * std::log1p(-O));
}

}  // namespace field
