#include "gaitlift/camera/camera_model.h"

#include <Eigen/Dense>
#include <cmath>

namespace gaitlift::camera {

Status CameraModel::Validate() const {
  if (image_width_px <= 0 || image_height_px <= 0) {
    return InvalidArgument("image_width/image_height: must be > 0 (got " + std::to_string(image_width_px) + "x" +
                           std::to_string(image_height_px) + ")");
  }
  if (!std::isfinite(fx_px) || !std::isfinite(fy_px) || fx_px <= 0 || fy_px <= 0) {
    return InvalidArgument("camera_matrix: fx and fy must be finite and > 0");
  }
  if (!std::isfinite(cx_px) || !std::isfinite(cy_px)) return InvalidArgument("camera_matrix: cx, cy must be finite");
  const size_t n = distortion.size();
  if (!(n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14)) {
    return InvalidArgument("distortion_coefficients: has " + std::to_string(n) +
                           " values; expected 4, 5, 8, 12 or 14 (OpenCV order k1 k2 p1 p2 k3 ...)");
  }
  for (double d : distortion) {
    if (!std::isfinite(d)) return InvalidArgument("distortion_coefficients: values must be finite");
  }
  if (n == 14 && (distortion[12] != 0.0 || distortion[13] != 0.0)) {
    return InvalidArgument("distortion_coefficients: tilted-sensor terms (tauX, tauY) are not supported; they must be 0");
  }
  if (!cam_from_world_rotation.allFinite() ||
      (cam_from_world_rotation * cam_from_world_rotation.transpose() - Eigen::Matrix3d::Identity())
              .cwiseAbs()
              .maxCoeff() > 1e-6 ||
      std::abs(cam_from_world_rotation.determinant() - 1.0) > 1e-6) {
    return InvalidArgument("rotation_matrix: must be orthonormal with determinant +1 (a proper rotation)");
  }
  if (!cam_from_world_translation_m.allFinite()) return InvalidArgument("translation: must be finite");
  return Status::Ok();
}

Eigen::Vector3d CameraModel::CentreInWorld() const {
  return -cam_from_world_rotation.transpose() * cam_from_world_translation_m;
}

Eigen::Vector3d CameraModel::CamFromWorld(const Eigen::Vector3d& p_world) const {
  return cam_from_world_rotation * p_world + cam_from_world_translation_m;
}

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& u) const {
  if (distortion.empty()) return u;
  auto d = [&](size_t i) { return i < distortion.size() ? distortion[i] : 0.0; };
  const double x = u.x(), y = u.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + d(0) * r2 + d(1) * r4 + d(4) * r6) / (1 + d(5) * r2 + d(6) * r4 + d(7) * r6);
  const double xd = x * radial + 2 * d(2) * x * y + d(3) * (r2 + 2 * x * x) + d(8) * r2 + d(9) * r4;
  const double yd = y * radial + d(2) * (r2 + 2 * y * y) + 2 * d(3) * x * y + d(10) * r2 + d(11) * r4;
  return {xd, yd};
}

Eigen::Vector2d CameraModel::Undistort(const Eigen::Vector2d& distorted) const {
  if (distortion.empty()) return distorted;
  Eigen::Vector2d u = distorted;
  constexpr double kStep = 1e-7;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d r = Distort(u) - distorted;
    if (r.norm() < 1e-15) break;
    Eigen::Matrix2d J;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d h = Eigen::Vector2d::Zero();
      h[k] = kStep;
      J.col(k) = (Distort(u + h) - Distort(u - h)) / (2 * kStep);
    }
    const Eigen::Vector2d step = J.partialPivLu().solve(r);
    if (!step.allFinite()) break;
    u -= step;
  }
  return u;
}

std::optional<Eigen::Vector2d> CameraModel::ImgFromCam(const Eigen::Vector3d& p) const {
  if (!(p.z() > 1e-9)) return std::nullopt;
  const Eigen::Vector2d d = Distort(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
  return Eigen::Vector2d(fx_px * d.x() + cx_px, fy_px * d.y() + cy_px);
}

std::optional<Eigen::Vector2d> CameraModel::ImgFromWorld(const Eigen::Vector3d& p_world) const {
  return ImgFromCam(CamFromWorld(p_world));
}

Eigen::Vector3d CameraModel::CamFromImg(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d d((pixel.x() - cx_px) / fx_px, (pixel.y() - cy_px) / fy_px);
  const Eigen::Vector2d u = Undistort(d);
  return Eigen::Vector3d(u.x(), u.y(), 1.0).normalized();
}

bool CameraModel::InImage(const Eigen::Vector2d& px) const {
  return px.x() >= -0.5 && px.y() >= -0.5 && px.x() <= image_width_px - 0.5 && px.y() <= image_height_px - 0.5;
}

CameraModel PaperCamera() {
  CameraModel c;
  c.image_width_px = 640;
  c.image_height_px = 480;
  c.fx_px = 7.0607 / (4.9 / 640.0);
  c.fy_px = 7.0607 / (3.71 / 480.0);
  c.cx_px = 322.5155;
  c.cy_px = 232.47737;
  return c;
}

}  // namespace gaitlift::camera
