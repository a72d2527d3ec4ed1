// Importers for what 2D trackers write, all into Tracks2d:
// - OpenPose: a folder of per-frame JSON files (or one file), BODY_25 or
//   BODY_25B keypoint order (told apart by where MidHip is, or given),
//   several people per frame (the subject is the largest person in the first
//   frame, then the nearest to where the subject was), "0,0,0" = missing;
//   frame numbers from the trailing digits of the file names.
// - DeepLabCut: analysis or labelled-data CSV with the 3-row (scorer,
//   bodyparts, coords) or 4-row (+ individuals) header; likelihood ->
//   confidence; body parts mapped to joints by name (hip_left, LeftKnee,
//   r_ankle, ...) or by --joint-map.
// - MediaPipe Pose: NormalizedLandmarkList text protos (.pbtxt, one frame
//   each, or a folder), 33 landmarks normalised to [0, 1] -> pixels with the
//   camera's image size; visibility -> confidence.
// - the canonical tracks CSV.
// Frames without times get time = frame / fps. Trackers drop frames and
// people: a frame with nothing detected (an empty MediaPipe list, an
// OpenPose frame with no person) and a frame number the file skips are
// frames with every joint missing, counted in one warning each.
#pragma once

#include <string>
#include <vector>

#include "gaitlift/core/types.h"

namespace gaitlift::io {

enum class TrackFormat { kAuto, kCsv, kOpenPose, kDeepLabCut, kMediaPipe };
StatusOr<TrackFormat> ParseTrackFormat(const std::string& name);
const char* TrackFormatName(TrackFormat f);

struct TrackImportOptions {
  TrackFormat format = TrackFormat::kAuto;
  std::string keypoints = "auto";  // OpenPose: auto, body25, body25b.
  std::string joint_map;           // "LHip=hip_l,LKnee=knee_l,..." (names in the file).
  int image_width_px = 0, image_height_px = 0;  // MediaPipe: pixels per normalised unit.
  double fps = 30.0;               // For formats without times.
};

// Reads `path` (file or folder). `detected` (may be null) gets the format used.
StatusOr<Tracks2d> ReadTracks(const std::string& path, const TrackImportOptions& options,
                              std::vector<std::string>* warnings, TrackFormat* detected = nullptr);

// Inserts a row with nothing observed for every frame number between the
// first and the last that `tracks` lacks (times interpolated), with one
// warning; refuses gaps so large they would be most of the rows.
Status FillFrameGaps(Tracks2d* tracks, std::vector<std::string>* warnings);

}  // namespace gaitlift::io
