// Readers of the calibration files people have besides OpenCV's (private to
// the camera module; ReadCameraFile dispatches to them).
#pragma once

#include <string>

#include "gaitlift/camera/camera_model.h"

namespace gaitlift::camera {

// Pose2Sim / Sports2D / anipose / FreeMoCap Calib.toml: [cam_XX] tables of
// size, matrix, distortions, rotation (Rodrigues, world to camera),
// translation (m); the Z-up world turned Y-up. `camera_name` picks a table
// (by its name or its `name` field), else the first.
StatusOr<CameraModel> ParseCalibToml(const std::string& text, const std::string& name, const std::string& camera_name,
                                     CameraFileInfo* info);

// Qualisys .qca.txt (XML) as Pose2Sim reads it: a video camera's fov_video,
// intrinsic (1/64 px) and transform (mm); the Z-up world turned Y-up.
// `camera_name` picks a camera by serial, else the first in natural order.
StatusOr<CameraModel> ParseQca(const std::string& text, const std::string& name, const std::string& camera_name,
                               CameraFileInfo* info);

// x_cam = R p_world + t for a Z-up world, made so for gaitlift's Y-up one.
void TurnZUpWorldToYUp(CameraModel* cam);

}  // namespace gaitlift::camera
