// Perlin's improved noise (Perlin 2002, "Improving Noise"), shared by every evaluator:
// the reference permutation table, the quintic fade 6t^5 - 15t^4 + 10t^3 and the twelve
// edge gradients (16 hash slots, slots 12..15 repeat four of them), exactly as in
// Perlin's Java reference implementation (so noise(3.14, 42, 7) = 0.13691995878400012).
// Period 256 on every axis; 0 at every integer lattice point.
//
// Bounds used by the interval rule, for every point and every axis k:
//   |noise(p)|         <= kNoiseBound = 1.1
//   |d noise / d x_k|  <= kNoiseSlope = 3.9
// so |noise(p) - noise(c)| <= kNoiseSlope * (|px-cx| + |py-cy| + |pz-cz|).
// Proof (docs/scene-language.md, "Procedural fields"; re-run by the test
// Noise.BoundsProvenBySubcellIntervals): inside a lattice cell noise is
// sum_i W_i(t) g_i . (t - c_i) over the 8 corners; bounding every corner's term by its
// worst gradient of the 12 (so for every possible permutation table) with interval
// arithmetic on 64^3 subcells of [0, 0.5]^3 (the rest follows by mirror symmetry) gives
// |noise| <= 1.0888 and |d/dx| <= 3.8904 (y, z by axis symmetry). The exact suprema
// over all gradient assignments are about 1.036 and 3.75; random samples of this
// table reach about 1.00 and 3.3.
#pragma once
#include <cmath>
#include <cstdint>

namespace field {

constexpr double kNoiseBound = 1.1;
constexpr double kNoiseSlope = 3.9;

namespace noise_detail {

inline constexpr uint8_t kPerm[256] = {
    151, 160, 137,  91,  90,  15, 131,  13, 201,  95,  96,  53, 194, 233,   7, 225,
    140,  36, 103,  30,  69, 142,   8,  99,  37, 240,  21,  10,  23, 190,   6, 148,
    247, 120, 234,  75,   0,  26, 197,  62,  94, 252, 219, 203, 117,  35,  11,  32,
     57, 177,  33,  88, 237, 149,  56,  87, 174,  20, 125, 136, 171, 168,  68, 175,
     74, 165,  71, 134, 139,  48,  27, 166,  77, 146, 158, 231,  83, 111, 229, 122,
     60, 211, 133, 230, 220, 105,  92,  41,  55,  46, 245,  40, 244, 102, 143,  54,
     65,  25,  63, 161,   1, 216,  80,  73, 209,  76, 132, 187, 208,  89,  18, 169,
    200, 196, 135, 130, 116, 188, 159,  86, 164, 100, 109, 198, 173, 186,   3,  64,
     52, 217, 226, 250, 124, 123,   5, 202,  38, 147, 118, 126, 255,  82,  85, 212,
    207, 206,  59, 227,  47,  16,  58,  17, 182, 189,  28,  42, 223, 183, 170, 213,
    119, 248, 152,   2,  44, 154, 163,  70, 221, 153, 101, 155, 167,  43, 172,   9,
    129,  22,  39, 253,  19,  98, 108, 110,  79, 113, 224, 232, 178, 185, 112, 104,
    218, 246,  97, 228, 251,  34, 242, 193, 238, 210, 144,  12, 191, 179, 162, 241,
     81,  51, 145, 235, 249,  14, 239, 107,  49, 192, 214,  31, 181, 199, 106, 157,
    184,  84, 204, 176, 115, 121,  50,  45, 127,   4, 150, 254, 138, 236, 205,  93,
    222, 114,  67,  29,  24,  72, 243, 141, 128, 195,  78,  66, 215,  61, 156, 180,
};

// Gradient of hash slot h & 15 (Perlin's grad(): u = h<8 ? x : y,
// v = h<4 ? y : (h==12 || h==14 ? x : z), signs from bits 0 and 1), as vectors so the
// kernel needs no branches.
inline constexpr int8_t kGrad[16][3] = {
    {1, 1, 0},  {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}, {1, 0, 1},  {-1, 0, 1},
    {1, 0, -1}, {-1, 0, -1}, {0, 1, 1}, {0, -1, 1},  {0, 1, -1}, {0, -1, -1},
    {1, 1, 0},  {0, -1, 1}, {-1, 1, 0}, {0, -1, -1}};

inline int perm(int i) { return kPerm[i & 255]; }

// Lattice cell index (mod 256) and fractional part of one coordinate. Non-finite
// coordinates are treated as 0 (the defined result: noise never yields NaN).
template <class T> inline int cell(T& v) {
  v = std::isfinite(v) ? v : T(0);
  T f = std::floor(v);
  T m = f - T(256) * std::floor(f * T(1.0 / 256));  // exact: 256 is a power of two
  v -= f;
  return static_cast<int>(m) & 255;
}

template <class T> inline T fade(T t) { return t * t * t * (t * (t * T(6) - T(15)) + T(10)); }
template <class T> inline T fadeDerivative(T t) {
  T s = t * (t - T(1));
  return T(30) * s * s;
}
template <class T> inline T lerp(T t, T a, T b) { return a + t * (b - a); }

}  // namespace noise_detail

// Improved noise at (x, y, z); if `grad` is given, also its exact partial derivatives
// (the derivative of the interpolant: the fade is C2, so the gradient is continuous).
template <class T> inline T perlinNoise(T x, T y, T z, T* grad = nullptr) {
  using namespace noise_detail;
  int X = cell(x), Y = cell(y), Z = cell(z);
  const T u = fade(x), v = fade(y), w = fade(z);
  const int A = perm(X) + Y, AA = perm(A) + Z, AB = perm(A + 1) + Z;
  const int B = perm(X + 1) + Y, BA = perm(B) + Z, BB = perm(B + 1) + Z;
  // Corner c = i + 2j + 4k at offset (i, j, k).
  const int h[8] = {perm(AA),     perm(BA),     perm(AB),     perm(BB),
                    perm(AA + 1), perm(BA + 1), perm(AB + 1), perm(BB + 1)};
  T val[8];
  for (int c = 0; c < 8; ++c) {
    const int8_t* g = kGrad[h[c] & 15];
    val[c] = T(g[0]) * (x - T(c & 1)) + T(g[1]) * (y - T((c >> 1) & 1)) +
             T(g[2]) * (z - T((c >> 2) & 1));
  }
  const T n = lerp(w, lerp(v, lerp(u, val[0], val[1]), lerp(u, val[2], val[3])),
                   lerp(v, lerp(u, val[4], val[5]), lerp(u, val[6], val[7])));
  if (grad) {
    const T wx[2] = {T(1) - u, u}, wy[2] = {T(1) - v, v}, wz[2] = {T(1) - w, w};
    const T du = fadeDerivative(x), dv = fadeDerivative(y), dw = fadeDerivative(z);
    T g0 = 0, g1 = 0, g2 = 0;
    for (int c = 0; c < 8; ++c) {  // sum of weights times corner gradients
      const int i = c & 1, j = (c >> 1) & 1, k = (c >> 2) & 1;
      const int8_t* g = kGrad[h[c] & 15];
      const T W = wx[i] * wy[j] * wz[k];
      g0 += W * T(g[0]);
      g1 += W * T(g[1]);
      g2 += W * T(g[2]);
    }
    for (int e = 0; e < 4; ++e) {  // plus the derivative of the fade weights
      const int j = e & 1, k = e >> 1;
      g0 += du * wy[j] * wz[k] * (val[1 + 2 * j + 4 * k] - val[2 * j + 4 * k]);
      g1 += dv * wx[j] * wz[k] * (val[j + 2 + 4 * k] - val[j + 4 * k]);
      g2 += dw * wx[j] * wy[k] * (val[j + 2 * k + 4] - val[j + 2 * k]);
    }
    grad[0] = g0;
    grad[1] = g1;
    grad[2] = g2;
  }
  return n;
}

}  // namespace field
