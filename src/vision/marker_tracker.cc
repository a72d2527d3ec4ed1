#include "gaitlift/vision/marker_tracker.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "opencv_quiet.h"

namespace gaitlift::vision {
namespace {

struct Blob {
  double x = 0, y = 0, area = 0;
};

// Blobs of one hue band in the HSV frame.
std::vector<Blob> FindBlobs(const cv::Mat& hsv, const cv::Mat& value, int hue, const MarkerTrackOptions& o) {
  cv::Mat mask;
  const int lo = hue - o.hue_tolerance, hi = hue + o.hue_tolerance;
  cv::inRange(hsv, cv::Scalar(std::max(0, lo), o.min_saturation, o.min_value), cv::Scalar(std::min(180, hi), 255, 255), mask);
  if (lo < 0) {  // Red wraps round.
    cv::Mat m2;
    cv::inRange(hsv, cv::Scalar(180 + lo, o.min_saturation, o.min_value), cv::Scalar(180, 255, 255), m2);
    mask |= m2;
  }
  if (hi > 180) {
    cv::Mat m2;
    cv::inRange(hsv, cv::Scalar(0, o.min_saturation, o.min_value), cv::Scalar(hi - 180, 255, 255), m2);
    mask |= m2;
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Blob> out;
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < o.min_area_px) continue;
    // Brightness-weighted centroid over the component (anti-aliased edges count less).
    const int x0 = stats.at<int>(k, cv::CC_STAT_LEFT), y0 = stats.at<int>(k, cv::CC_STAT_TOP);
    const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), h = stats.at<int>(k, cv::CC_STAT_HEIGHT);
    double sw = 0, sx = 0, sy = 0;
    for (int y = y0; y < y0 + h; ++y) {
      for (int x = x0; x < x0 + w; ++x) {
        if (labels.at<int>(y, x) != k) continue;
        const double v = value.at<unsigned char>(y, x);
        sw += v;
        sx += v * x;
        sy += v * y;
      }
    }
    if (sw <= 0) continue;
    out.push_back({sx / sw, sy / sw, static_cast<double>(area)});
  }
  return out;
}

}  // namespace

Status MarkerTrackOptions::Validate() const {
  for (int h : style.hues) {
    if (h < 0 || h > 180) return InvalidArgument("--hues: expected OpenCV hues 0..180");
  }
  if (hue_tolerance < 1 || hue_tolerance > 45) return InvalidArgument("--hue-tolerance: expected 1..45");
  if (min_saturation < 0 || min_saturation > 255 || min_value < 0 || min_value > 255) {
    return InvalidArgument("--min-saturation/--min-value: expected 0..255");
  }
  return Status::Ok();
}

StatusOr<Tracks2d> TrackMarkers(const std::string& video, const MarkerTrackOptions& o, MarkerTrackReport* report,
                                const std::function<void(size_t, size_t)>& progress) {
  GAITLIFT_RETURN_IF_ERROR(o.Validate());
  if (!std::filesystem::is_regular_file(video)) return IoError(video + ": no such file");
  cv::VideoCapture cap;
  if (!OpenVideo(&cap, video)) {
    return InvalidArgument(video + ": OpenCV cannot open this video (expected e.g. an MJPG AVI or MP4)");
  }
  double fps = cap.get(cv::CAP_PROP_FPS);
  if (!(fps > 0) || !std::isfinite(fps)) fps = 30.0;
  const size_t total = static_cast<size_t>(std::max(0.0, cap.get(cv::CAP_PROP_FRAME_COUNT)));
  Tracks2d t;
  for (Joint j : MarkerStyle::kJoints) t.has_joint[JointIndex(j)] = true;
  constexpr size_t kM = MarkerStyle::kJoints.size();
  std::vector<std::array<std::vector<Blob>, kM>> per_frame;
  cv::Mat frame, hsv;
  std::vector<cv::Mat> ch;
  constexpr size_t kMaxFrames = 10'000'000;
  while (cap.read(frame)) {
    if (per_frame.size() >= kMaxFrames) return InvalidArgument(video + ": more than 10,000,000 frames");
    if (frame.channels() != 3) return InvalidArgument(video + ": expected colour frames");
    cv::cvtColor(frame, hsv, cv::COLOR_BGR2HSV);
    cv::split(hsv, ch);
    std::array<std::vector<Blob>, kM> blobs;
    for (size_t m = 0; m < kM; ++m) blobs[m] = FindBlobs(hsv, ch[2], o.style.hues[m], o);
    per_frame.push_back(std::move(blobs));
    if (progress) progress(per_frame.size(), total);
  }
  const size_t n = per_frame.size();
  if (n < 4) return InvalidArgument(video + ": " + std::to_string(n) + " frames read; at least 4 are needed");
  report->frames = n;
  report->fps = fps;
  t.Resize(n);
  for (size_t f = 0; f < n; ++f) {
    t.frames[f] = static_cast<long long>(f);
    t.times_s[f] = static_cast<double>(f) / fps;
  }
  for (size_t m = 0; m < kM; ++m) {
    // The marker's usual size: the median area of frames with one blob.
    std::vector<double> areas;
    for (const auto& b : per_frame) {
      if (b[m].size() == 1) areas.push_back(b[m][0].area);
    }
    double usual = 0;
    if (!areas.empty()) {
      std::nth_element(areas.begin(), areas.begin() + static_cast<long>(areas.size() / 2), areas.end());
      usual = areas[areas.size() / 2];
    }
    const int j = JointIndex(MarkerStyle::kJoints[m]);
    double px = kNaN, py = kNaN, vx = 0, vy = 0;  // Last position and velocity.
    for (size_t f = 0; f < n; ++f) {
      const std::vector<Blob>& bs = per_frame[f][m];
      Observation2d& obs = t.points[f][static_cast<size_t>(j)];
      if (bs.empty()) {
        ++report->missing;
        if (!std::isnan(px)) {
          px += vx;
          py += vy;
        }
        continue;
      }
      // Several blobs of this colour: the one nearest the prediction, else the largest.
      size_t best = 0;
      for (size_t k = 1; k < bs.size(); ++k) {
        const bool better = std::isnan(px) ? bs[k].area > bs[best].area
                                           : std::hypot(bs[k].x - px, bs[k].y - py) < std::hypot(bs[best].x - px, bs[best].y - py);
        if (better) best = k;
      }
      const Blob& b = bs[best];
      if (usual > 0 && b.area < o.occluded_fraction * usual) {
        ++report->occluded;
        continue;
      }
      if (!std::isnan(px)) {
        vx = b.x - px;
        vy = b.y - py;
      }
      px = b.x;
      py = b.y;
      obs.x_px = b.x;
      obs.y_px = b.y;
      obs.confidence = usual > 0 ? std::clamp(b.area / usual, 0.0, 1.0) : 1.0;
      ++report->found;
    }
  }
  GAITLIFT_RETURN_IF_ERROR(t.Validate());
  return t;
}

}  // namespace gaitlift::vision
