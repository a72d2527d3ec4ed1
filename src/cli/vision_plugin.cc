// libgaitlift_vision.so: the table of vision functions (see vision_plugin.h).
#include "vision_plugin.h"

extern "C" __attribute__((visibility("default"))) const gaitlift::cli::VisionApi* gaitlift_vision_api() {
  static const gaitlift::cli::VisionApi api = [] {
    namespace v = gaitlift::vision;
    gaitlift::cli::VisionApi a;
    a.parse_board_size = &v::ParseBoardSize;
    a.validate_board = [](const v::BoardSpec& b) { return b.Validate(); };
    a.calibrate_camera = &v::CalibrateCamera;
    a.spread_board_poses = &v::SpreadBoardPoses;
    a.render_board_image = &v::RenderBoardImage;
    a.track_markers = &v::TrackMarkers;
    a.write_preview = &v::WritePreview;
    a.render_marker_video = &v::RenderMarkerVideo;
    a.video_frame_size = &v::VideoFrameSize;
    return a;
  }();
  return &api;
}
