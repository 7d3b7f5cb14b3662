// A plain double-precision 3-vector for scene-level data (camera, lights, transforms).
// Rendering code uses GLM; libfield keeps its public types dependency-free.
#pragma once
#include <cmath>

namespace field {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  Vec3() = default;
  Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  double dot(const Vec3& o) const { return x * o.x + y * o.y + z * o.z; }
  double length() const { return std::sqrt(dot(*this)); }
  bool operator==(const Vec3& o) const { return x == o.x && y == o.y && z == o.z; }
};

}  // namespace field
