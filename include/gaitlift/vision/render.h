// Synthetic camera images made by the project itself, for tests and demos
// that need no downloads: board views from known cameras (distortion
// included) and marker videos of known 3D motion.
#pragma once

#include <utility>

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/status.h"
#include "gaitlift/core/types.h"
#include "gaitlift/vision/calibration.h"

namespace gaitlift::vision {

// The pose of a board in the camera frame: x_cam = R * x_board + t.
struct BoardPose {
  Eigen::Matrix3d cam_from_board = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_m = Eigen::Vector3d(0, 0, 1);
};

// Renders the board (a white margin of one square around it) seen by
// `camera` (its distortion applied), 8-bit grey, and writes it as an image.
Status RenderBoardImage(const std::string& path, const camera::CameraModel& camera, const BoardSpec& board,
                        const BoardPose& pose);

// Board poses that cover the image: distances, tilts and offsets spread
// deterministically over `count` views.
std::vector<BoardPose> SpreadBoardPoses(const camera::CameraModel& camera, const BoardSpec& board, int count);

// Marker appearance in the videos `track` reads and `RenderMarkerVideo` makes.
// One colour per marker: hip, knee and ankle of the left leg, then the
// right (OpenCV hues 0..180, fully saturated), so identity survives leg
// crossings by colour.
struct MarkerStyle {
  std::array<int, 6> hues = {0, 30, 60, 90, 120, 150};
  double radius_px = 5.0;
  static constexpr std::array<Joint, 6> kJoints = {Joint::kLHip, Joint::kLKnee, Joint::kLAnkle,
                                                    Joint::kRHip, Joint::kRKnee, Joint::kRAnkle};
};

// Writes an MJPG AVI of `joints` seen by `camera`: dark background, grey
// stick legs, coloured disc markers on the joints (near leg drawn last).
// Frame rate from the joints' times.
Status RenderMarkerVideo(const std::string& path, const camera::CameraModel& camera, const JointTrajectories3d& joints,
                         const MarkerStyle& style);

// A video's frame size in pixels (width, height), as OpenCV reads it.
StatusOr<std::pair<int, int>> VideoFrameSize(const std::string& path);

}  // namespace gaitlift::vision
