// Marker tracking in a video (the paper's set-up): coloured disc markers on
// hip, knee and ankle of both legs. Each marker is found by its colour
// (hue band, saturation and value floors), its position is the
// brightness-weighted centroid of its blob; identity comes from the colour,
// and among several blobs of one colour from the prediction of the marker's
// own recent motion. A marker covered by the other leg (blob much smaller
// than the marker's usual size, or absent) is reported missing, not guessed.
#pragma once

#include <functional>
#include <string>

#include "gaitlift/core/status.h"
#include "gaitlift/core/types.h"
#include "gaitlift/vision/render.h"

namespace gaitlift::vision {

struct MarkerTrackOptions {
  MarkerStyle style;
  int hue_tolerance = 10;       // +- OpenCV hue units.
  int min_saturation = 90;      // 0..255
  int min_value = 70;           // 0..255
  double min_area_px = 6;       // Smaller blobs are noise.
  double occluded_fraction = 0.6;  // A blob below this share of the marker's median area is partly hidden: dropped.
  Status Validate() const;
};

struct MarkerTrackReport {
  size_t frames = 0;
  double fps = 0;
  size_t found = 0, occluded = 0, missing = 0;
};

// Reads the video with OpenCV and returns one tracks row per frame (frame
// numbers from 0, times from the video's frame rate); progress(frame, total).
StatusOr<Tracks2d> TrackMarkers(const std::string& video, const MarkerTrackOptions& options, MarkerTrackReport* report,
                                const std::function<void(size_t, size_t)>& progress = {});

}  // namespace gaitlift::vision
