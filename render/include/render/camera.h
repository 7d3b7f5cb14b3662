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
  // The rectangle of pixels [x0, x1) x [y0, y1) outside which no ray meets the box (the
  // bounding rectangle of its projected corners, a pixel wider on each side); the whole
  // image when a corner is not in front of the camera.
  void footprint(const Aabb& box, int& x0, int& y0, int& x1, int& y1) const;
  const dvec3& eye() const { return eye_; }
  const dvec3& forward() const { return w_; }

 private:
  dvec3 eye_, u_, v_, w_;
  double halfH_, halfW_;
  int width_, height_;
};

}  // namespace render
