// A calibrated pinhole camera with OpenCV's distortion model, and its pose in
// the world. Conventions: camera frame x right, y down, z forward (OpenCV);
// x_cam = cam_from_world_rotation * x_world + cam_from_world_translation_m;
// world right-handed, +Y up, metres, floor at y = 0.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "gaitlift/core/status.h"

namespace gaitlift::camera {

// Rules (Validate): image size > 0; fx, fy finite and > 0; cx, cy finite;
// distortion empty or 4, 5, 8, 12 or 14 finite values (the two tilt terms of
// 14 must be 0); rotation orthonormal with det +1 (to 1e-6); translation finite.
struct CameraModel {
  int image_width_px = 0;
  int image_height_px = 0;
  double fx_px = 0, fy_px = 0;  // Focal lengths in pixels.
  double cx_px = 0, cy_px = 0;  // Principal point in pixels.
  // OpenCV order: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tx ty]]]].
  std::vector<double> distortion;
  bool has_extrinsics = false;  // False: pose unknown; R = I, t = 0 below.
  Eigen::Matrix3d cam_from_world_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d cam_from_world_translation_m = Eigen::Vector3d::Zero();

  Status Validate() const;

  // Camera centre in the world, metres.
  Eigen::Vector3d CentreInWorld() const;
  Eigen::Vector3d CamFromWorld(const Eigen::Vector3d& p_world) const;

  // Applies the distortion model to normalised undistorted coordinates.
  Eigen::Vector2d Distort(const Eigen::Vector2d& undistorted) const;
  // Inverts Distort by Gauss-Newton (to ~1e-12 in normalised units).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted) const;

  // Projects a point in the camera frame to pixels; nullopt behind the camera.
  std::optional<Eigen::Vector2d> ImgFromCam(const Eigen::Vector3d& p_cam) const;
  std::optional<Eigen::Vector2d> ImgFromWorld(const Eigen::Vector3d& p_world) const;
  // Unit bearing in the camera frame of the ray through pixel (u, v).
  Eigen::Vector3d CamFromImg(const Eigen::Vector2d& pixel) const;

  bool InImage(const Eigen::Vector2d& pixel) const;
};

// What a camera file held and which of its cameras was read.
struct CameraFileInfo {
  std::string format;                // "OpenCV YAML", "OpenCV JSON", "Calib.toml", "Qualisys .qca.txt".
  std::string camera;                // The camera read, for files that hold several ("" otherwise).
  std::vector<std::string> cameras;  // All of them.
};

// Reads OpenCV FileStorage YAML or JSON (camera_matrix, distortion_coefficients,
// image_width, image_height, optional rotation_matrix or rvec, translation or
// tvec in metres), or the Tsai form (f_mm, dx_mm, dy_mm, u0_px, v0_px, optional
// sx, image_width, image_height); a Pose2Sim / Sports2D / anipose / FreeMoCap
// Calib.toml or a Qualisys .qca.txt (their Z-up world turned Y-up, floor at
// y = 0), whose camera `camera_name` picks (else the first). Errors name the
// file and field; a file of no known form says which forms are accepted.
StatusOr<CameraModel> ReadCameraFile(const std::string& path, const std::string& camera_name = "",
                                     CameraFileInfo* info = nullptr);
StatusOr<CameraModel> ParseCamera(const std::string& text, const std::string& name, bool json);

// OpenCV FileStorage YAML, readable by ReadCameraFile and cv::FileStorage.
StatusOr<std::string> FormatCameraYaml(const CameraModel& camera, const std::string& comment);

// The paper's camera (Tsai: f = 7.0607 mm, dx = 4.9/640 mm, dy = 3.71/480 mm,
// u0 = 322.5155, v0 = 232.47737 px; 640x480; no distortion).
CameraModel PaperCamera();

}  // namespace gaitlift::camera
