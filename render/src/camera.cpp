#include "render/camera.h"

#include <cmath>
#include <stdexcept>

namespace render {

Camera::Camera(const dvec3& eye, const dvec3& lookAt, const dvec3& up, double fovDegrees,
               int width, int height)
    : eye_(eye), width_(width), height_(height) {
  dvec3 f = lookAt - eye;
  if (!(glm::length(f) > 0)) throw std::invalid_argument("camera: eye and look_at coincide");
  w_ = glm::normalize(f);
  dvec3 r = glm::cross(w_, up);
  if (!(glm::length(r) > 1e-12)) {
    // up parallel to the view direction: pick any perpendicular.
    r = glm::cross(w_, std::fabs(w_.y) < 0.9 ? dvec3(0, 1, 0) : dvec3(1, 0, 0));
  }
  u_ = glm::normalize(r);
  v_ = glm::cross(u_, w_);
  if (!(fovDegrees > 0 && fovDegrees < 180))
    throw std::invalid_argument("camera: fov must be in (0, 180) degrees");
  halfH_ = std::tan(fovDegrees * M_PI / 360.0);
  halfW_ = halfH_ * double(width) / double(height);
}

Ray Camera::ray(double px, double py) const {
  double sx = (2.0 * px / width_ - 1.0) * halfW_;
  double sy = (1.0 - 2.0 * py / height_) * halfH_;
  return {eye_, glm::normalize(w_ + sx * u_ + sy * v_)};
}

}  // namespace render
