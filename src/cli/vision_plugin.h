// The vision commands' link to OpenCV's image and video libraries, loaded
// only when such a command runs.
//
// OpenCV's videoio and imgcodecs pull in ~230 shared libraries (FFmpeg,
// GStreamer, GDCM, ...); linked into the gaitlift binary they cost every
// command ~0.2 s of process start. They live in libgaitlift_vision.so beside
// the binary (or in ../lib/gaitlift/ after an install), which exports one
// table of the gaitlift::vision functions the CLI calls.
#pragma once

#include "gaitlift/core/status.h"
#include "gaitlift/vision/calibration.h"
#include "gaitlift/vision/marker_tracker.h"
#include "gaitlift/vision/preview.h"
#include "gaitlift/vision/render.h"

namespace gaitlift::cli {

struct VisionApi {
  // Bumped whenever the table or a type it passes changes; a plugin from
  // another build is refused rather than called.
  static constexpr int kVersion = 2;
  int version = kVersion;
  decltype(&vision::ParseBoardSize) parse_board_size = nullptr;
  Status (*validate_board)(const vision::BoardSpec&) = nullptr;
  decltype(&vision::CalibrateCamera) calibrate_camera = nullptr;
  decltype(&vision::SpreadBoardPoses) spread_board_poses = nullptr;
  decltype(&vision::RenderBoardImage) render_board_image = nullptr;
  decltype(&vision::TrackMarkers) track_markers = nullptr;
  decltype(&vision::WritePreview) write_preview = nullptr;
  decltype(&vision::RenderMarkerVideo) render_marker_video = nullptr;
  decltype(&vision::VideoFrameSize) video_frame_size = nullptr;
};

// The plugin's one exported symbol.
inline constexpr const char* kVisionApiSymbol = "gaitlift_vision_api";

// Loads the plugin once (later calls return the same table); an error names
// the places looked in and how to fix the installation.
StatusOr<const VisionApi*> LoadVision();

}  // namespace gaitlift::cli
