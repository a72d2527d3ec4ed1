// A preview a person can look at before opening Blender: the reconstructed
// legs re-projected over the video frames (or a blank image) with the
// tracked points, as a video and a PNG contact sheet, and PNG plots of the
// hip and knee angles over time and of the 3D trajectories.
#pragma once

#include <string>
#include <vector>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/status.h"
#include "gaitlift/core/types.h"

namespace gaitlift::vision {

struct PreviewOptions {
  std::string video;        // Frames to draw over; empty = a blank image of the camera's size.
  int sheet_columns = 4, sheet_rows = 3;
  bool write_video = true;
};

struct PreviewFiles {
  std::string video, contact_sheet, angles, trajectories;
  std::vector<std::string> warnings;  // A video a little larger or smaller than the camera's image, say.
};

// Joint angles of one leg per frame, degrees: knee flexion (0 = straight)
// and hip flexion (thigh forward of the downward vertical in the body's
// sagittal plane; forward from the hips' left-right axis and +Y up).
struct LegAngles {
  std::vector<double> hip_flexion_deg[2], knee_flexion_deg[2];  // [left, right]
};
LegAngles ComputeLegAngles(const JointTrajectories3d& joints);

// Writes OUT_DIR/preview.avi (MJPG), contact_sheet.png, angles.png and
// trajectories.png. `tracks` may be empty (no tracked points drawn);
// frames are matched by frame number.
StatusOr<PreviewFiles> WritePreview(const std::string& out_dir, const camera::CameraModel& camera,
                                    const JointTrajectories3d& joints, const Tracks2d* tracks,
                                    const PreviewOptions& options);

}  // namespace gaitlift::vision
