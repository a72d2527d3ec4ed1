// Camera calibration from views of a planar board (OpenCV calib3d):
// intrinsics and distortion from many views, and optionally the floor's
// pose from one view of the board lying on the floor, so that the world is
// Y-up with the floor at y = 0 (docs/formats.md, "Frames and units").
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/status.h"

namespace gaitlift::vision {

// A planar calibration target. Chessboard: `cols` x `rows` inner corners.
// ChArUco: `cols` x `rows` squares, ArUco markers of `marker_m` from `dictionary`.
struct BoardSpec {
  enum class Kind { kChessboard, kCharuco };
  Kind kind = Kind::kChessboard;
  int cols = 9, rows = 6;
  double square_m = 0.025;
  double marker_m = 0.0;                 // ChArUco only.
  std::string dictionary = "DICT_4X4_50";  // ChArUco only.
  Status Validate() const;
  // Board-frame corner positions (z = 0), metres, in detection order.
  std::vector<std::array<double, 3>> Corners() const;
};

// "9x6" -> cols 9, rows 6.
StatusOr<BoardSpec> ParseBoardSize(const std::string& text, BoardSpec board);

struct CalibrationOptions {
  BoardSpec board;
  int max_video_frames = 60;  // A video is sampled evenly down to this many views with a board.
  int distortion_terms = 5;   // 4 (k1 k2 p1 p2), 5 (+k3) or 8 (rational).
  std::string floor_view;     // Image of the board lying on the floor (optional): sets the extrinsics.
  Status Validate() const;
};

struct CalibrationResult {
  camera::CameraModel camera;
  double rms_px = 0;            // RMS reprojection error over all corners of all views.
  double floor_rms_px = -1;     // Of the floor view, when given.
  int views_used = 0;
  double coverage = 0;          // Fraction of a 4x4 grid of image cells that corners fell in.
  std::vector<std::string> unused;    // Inputs where no board was found.
  std::vector<std::string> warnings;  // Poor coverage, few views, large error.
};

// Images (PNG/JPEG/...) or one or more videos; each input that OpenCV cannot
// read is an error naming it. `progress(done, total)` is called per view.
StatusOr<CalibrationResult> CalibrateCamera(const std::vector<std::string>& inputs, const CalibrationOptions& options,
                                            const std::function<void(int, int)>& progress = {});

}  // namespace gaitlift::vision
