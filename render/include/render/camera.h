// A pinhole camera: eye, look-at, up and a vertical field of view.
#pragma once
#include "render/geometry.h"

namespace render {

class Camera {
 public:
  Camera(const dvec3& eye, const dvec3& lookAt, const dvec3& up, double fovDegrees,
         int width, int height);
  // Ray through image position (px, py) in pixels, (0, 0) the top-left corner.
  Ray ray(double px, double py) const;
  const dvec3& eye() const { return eye_; }
  const dvec3& forward() const { return w_; }

 private:
  dvec3 eye_, u_, v_, w_;
  double halfH_, halfW_;
  int width_, height_;
};

}  // namespace render
