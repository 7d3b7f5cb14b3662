#include "render/camera.h"

#include <algorithm>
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

void Camera::footprint(const Aabb& box, int& x0, int& y0, int& x1, int& y1) const {
  x0 = y0 = 0;
  x1 = width_;
  y1 = height_;
  if (box.empty()) return;
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (int c = 0; c < 8; ++c) {
    const dvec3 p((c & 1) ? box.hi.x : box.lo.x, (c & 2) ? box.hi.y : box.lo.y,
                  (c & 4) ? box.hi.z : box.lo.z);
    const dvec3 d = p - eye_;
    const double z = glm::dot(d, w_);
    if (!(z > 1e-9 * glm::length(d)) || !std::isfinite(z)) return;  // behind or beside the eye
    // ray(px, py) points along w + sx u + sy v: invert for the corner's direction.
    const double px = (glm::dot(d, u_) / z / halfW_ + 1.0) * 0.5 * width_;
    const double py = (1.0 - glm::dot(d, v_) / z / halfH_) * 0.5 * height_;
    lo[0] = std::min(lo[0], px);
    hi[0] = std::max(hi[0], px);
    lo[1] = std::min(lo[1], py);
    hi[1] = std::max(hi[1], py);
  }
  auto clampi = [](double v, int n) { return int(std::min(std::max(v, 0.0), double(n))); };
  x0 = clampi(std::floor(lo[0]) - 1, width_);
  x1 = clampi(std::ceil(hi[0]) + 1, width_);
  y0 = clampi(std::floor(lo[1]) - 1, height_);
  y1 = clampi(std::ceil(hi[1]) + 1, height_);
}

}  // namespace render
