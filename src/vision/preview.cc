#include "gaitlift/vision/preview.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "gaitlift/core/atomic_file.h"
#include "gaitlift/core/text.h"
#include "gaitlift/core/units.h"
#include "opencv_quiet.h"

namespace gaitlift::vision {
namespace {

constexpr double kSizeTolerance = 0.05;  // Video and camera image sizes this far apart are the same camera.

const cv::Scalar kLeft(255, 160, 40), kRight(40, 60, 255), kText(235, 235, 235);  // BGR: left blue, right red.

cv::Point Px(const Eigen::Vector2d& p) { return cv::Point(static_cast<int>(std::lround(p.x() * 16)), static_cast<int>(std::lround(p.y() * 16))); }

// Line widths and sizes grow with the image (s = 1 at 640x480).
void DrawLegs(cv::Mat* img, const camera::CameraModel& cam, const JointTrajectories3d& j, size_t f, double s) {
  for (int side = 0; side < 2; ++side) {
    const LegJoints lj = LegOf(static_cast<Side>(side));
    const cv::Scalar col = side == 0 ? kLeft : kRight;
    const Joint chain[5] = {lj.hip, lj.knee, lj.ankle, lj.heel, lj.toe};
    std::optional<Eigen::Vector2d> prev;
    for (int i = 0; i < 5; ++i) {
      if (!j.has_joint[JointIndex(chain[i])] || !j.at(f, chain[i]).allFinite()) continue;
      auto p = cam.ImgFromWorld(j.at(f, chain[i]));
      if (!p) continue;
      // The toe hangs off the ankle, as does the heel.
      if (i == 4 && j.has_joint[JointIndex(lj.ankle)]) prev = cam.ImgFromWorld(j.at(f, lj.ankle));
      if (prev) cv::line(*img, Px(*prev), Px(*p), col, static_cast<int>(std::lround(3 * s)), cv::LINE_AA, 4);
      cv::circle(*img, Px(*p), static_cast<int>(std::lround(5 * s * 16)), col, cv::FILLED, cv::LINE_AA, 4);
      prev = p;
    }
  }
  if (j.has_joint[JointIndex(Joint::kLHip)] && j.has_joint[JointIndex(Joint::kRHip)]) {
    auto a = cam.ImgFromWorld(j.at(f, Joint::kLHip)), b = cam.ImgFromWorld(j.at(f, Joint::kRHip));
    if (a && b) cv::line(*img, Px(*a), Px(*b), cv::Scalar(200, 200, 200), static_cast<int>(std::lround(2 * s)), cv::LINE_AA, 4);
  }
}

void DrawTracked(cv::Mat* img, const Tracks2d& t, size_t f, double s) {
  for (int k = 0; k < kNumJoints; ++k) {
    const Observation2d& o = t.points[f][static_cast<size_t>(k)];
    if (!o.valid()) continue;
    cv::drawMarker(*img, cv::Point(static_cast<int>(std::lround(o.x_px)), static_cast<int>(std::lround(o.y_px))),
                   cv::Scalar(0, 255, 255), cv::MARKER_CROSS,
                   static_cast<int>(std::lround(9 * s)), std::max(1, static_cast<int>(std::lround(s))));
  }
}

// Decimals that tell ticks `step` apart (a 0.3 m range is not labelled 0, 0, 0, 1).
int TickDecimals(double step) {
  if (!(step > 0) || !std::isfinite(step)) return 0;
  return std::clamp(static_cast<int>(std::ceil(-std::log10(step) + 1e-9)), 0, 4);
}

// A line plot of several series against time into `img`'s rectangle `r`.
void Plot(cv::Mat* img, cv::Rect r, const std::string& title, const std::vector<double>& t,
          const std::vector<std::pair<const std::vector<double>*, cv::Scalar>>& series, const std::string& unit) {
  double lo = 1e300, hi = -1e300;
  for (const auto& [s, c] : series) {
    for (double v : *s) {
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  if (!(hi > lo)) {
    lo -= 1;
    hi += 1;
  }
  const double pad = 0.08 * (hi - lo);
  lo -= pad;
  hi += pad;
  const cv::Rect area(r.x + 60, r.y + 30, r.width - 80, r.height - 60);
  cv::rectangle(*img, area, cv::Scalar(120, 120, 120), 1);
  cv::putText(*img, title, cv::Point(r.x + 60, r.y + 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  const double t0 = t.front(), t1 = t.back() > t.front() ? t.back() : t.front() + 1;
  auto X = [&](double v) { return area.x + (v - t0) / (t1 - t0) * area.width; };
  auto Y = [&](double v) { return area.y + area.height - (v - lo) / (hi - lo) * area.height; };
  const int value_decimals = TickDecimals((hi - lo) / 4), time_decimals = std::max(1, TickDecimals((t1 - t0) / 4));
  for (int k = 0; k <= 4; ++k) {  // Value ticks.
    const double v = lo + (hi - lo) * k / 4;
    cv::line(*img, cv::Point(area.x - 4, static_cast<int>(Y(v))), cv::Point(area.x, static_cast<int>(Y(v))), cv::Scalar(80, 80, 80));
    cv::putText(*img, FormatFixed(v, value_decimals), cv::Point(r.x + 5, static_cast<int>(Y(v)) + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  for (int k = 0; k <= 4; ++k) {  // Time ticks.
    const double v = t0 + (t1 - t0) * k / 4;
    cv::putText(*img, FormatFixed(v, time_decimals) + (k == 4 ? " s" : ""), cv::Point(static_cast<int>(X(v)) - (k == 4 ? 24 : 10), area.y + area.height + 16),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  cv::putText(*img, unit, cv::Point(r.x + 5, r.y + 20), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  for (const auto& [s, c] : series) {
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < s->size() && i < t.size(); ++i) {
      if (!std::isfinite((*s)[i])) continue;
      pts.emplace_back(static_cast<int>(X(t[i])), static_cast<int>(Y((*s)[i])));
    }
    if (pts.size() > 1) cv::polylines(*img, pts, false, c, 2, cv::LINE_AA);
  }
}

Status WritePng(const std::string& path, const cv::Mat& img) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) return Internal(path + ": PNG encoding failed");
  return WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace

LegAngles ComputeLegAngles(const JointTrajectories3d& j) {
  LegAngles a;
  const size_t n = j.num_frames();
  for (int s = 0; s < 2; ++s) {
    a.hip_flexion_deg[s].assign(n, kNaN);
    a.knee_flexion_deg[s].assign(n, kNaN);
  }
  const Eigen::Vector3d up(0, 1, 0);
  for (size_t f = 0; f < n; ++f) {
    Eigen::Vector3d right = j.at(f, Joint::kRHip) - j.at(f, Joint::kLHip);
    right.y() = 0;
    if (!right.allFinite() || right.norm() < 1e-9) continue;
    right.normalize();
    const Eigen::Vector3d fwd = up.cross(right);
    for (int s = 0; s < 2; ++s) {
      const LegJoints lj = LegOf(static_cast<Side>(s));
      const Eigen::Vector3d thigh = j.at(f, lj.knee) - j.at(f, lj.hip), shank = j.at(f, lj.ankle) - j.at(f, lj.knee);
      if (!thigh.allFinite() || !shank.allFinite() || thigh.norm() < 1e-9 || shank.norm() < 1e-9) continue;
      a.hip_flexion_deg[s][f] = RadToDeg(std::atan2(thigh.dot(fwd), -thigh.dot(up)));
      a.knee_flexion_deg[s][f] = RadToDeg(std::acos(std::clamp(thigh.normalized().dot(shank.normalized()), -1.0, 1.0)));
    }
  }
  return a;
}

// A camera file without extrinsics: reconstruct took the camera as level at
// (0, h, 0) (x_cam = x, y_cam = -(y - h), z_cam = -z) with h from the feet;
// h is found again here as the height that re-projects the joints onto the tracks.
StatusOr<camera::CameraModel> ImpliedLevelCamera(camera::CameraModel cam, const JointTrajectories3d& joints,
                                                 const Tracks2d* tracks) {
  if (!tracks) {
    return InvalidArgument("preview: the camera file has no extrinsics; give --tracks (the camera height is found from "
                           "them) or a camera with extrinsics");
  }
  std::map<long long, size_t> row;
  for (size_t i = 0; i < tracks->num_frames(); ++i) row[tracks->frames[i]] = i;
  cam.has_extrinsics = true;
  cam.cam_from_world_rotation = Eigen::Vector3d(1, -1, -1).asDiagonal();
  auto cost = [&](double h) {
    cam.cam_from_world_translation_m = Eigen::Vector3d(0, h, 0);
    std::vector<double> e;
    for (size_t f = 0; f < joints.num_frames(); f += std::max<size_t>(1, joints.num_frames() / 200)) {
      auto it = row.find(joints.frames[f]);
      if (it == row.end()) continue;
      for (int j = 0; j < kNumJoints; ++j) {
        const Observation2d& o = tracks->points[it->second][static_cast<size_t>(j)];
        if (!o.valid() || !joints.has_joint[static_cast<size_t>(j)] || !joints.positions[f][static_cast<size_t>(j)].allFinite()) continue;
        auto p = cam.ImgFromWorld(joints.positions[f][static_cast<size_t>(j)]);
        e.push_back(p ? (*p - Eigen::Vector2d(o.x_px, o.y_px)).norm() : 1e6);
      }
    }
    if (e.empty()) return 1e300;
    std::nth_element(e.begin(), e.begin() + static_cast<long>(e.size() / 2), e.end());
    return e[e.size() / 2];
  };
  double best = 0, best_cost = 1e300;
  for (double h = -10; h <= 10; h += 0.02) {
    const double c = cost(h);
    if (c < best_cost) {
      best_cost = c;
      best = h;
    }
  }
  double lo = best - 0.02, hi = best + 0.02;
  for (int it = 0; it < 40; ++it) {  // Golden section.
    const double a = hi - 0.618 * (hi - lo), b = lo + 0.618 * (hi - lo);
    if (cost(a) < cost(b)) hi = b; else lo = a;
  }
  cam.cam_from_world_translation_m = Eigen::Vector3d(0, 0.5 * (lo + hi), 0);
  return cam;
}

StatusOr<PreviewFiles> WritePreview(const std::string& out_dir, const camera::CameraModel& camera_in,
                                    const JointTrajectories3d& joints, const Tracks2d* tracks,
                                    const PreviewOptions& o) {
  GAITLIFT_RETURN_IF_ERROR(camera_in.Validate());
  camera::CameraModel cam = camera_in;
  if (!cam.has_extrinsics) {
    GAITLIFT_ASSIGN_OR_RETURN(cam, ImpliedLevelCamera(cam, joints, tracks));
  }
  GAITLIFT_RETURN_IF_ERROR(joints.Validate());
  const size_t n = joints.num_frames();
  if (n == 0) return InvalidArgument("preview: the joints file has no frames");
  PreviewFiles files;
  cv::VideoCapture cap;
  if (!o.video.empty()) {
    if (!std::filesystem::is_regular_file(o.video)) return IoError(o.video + ": no such file (--video)");
    if (!OpenVideo(&cap, o.video)) return InvalidArgument(o.video + ": OpenCV cannot open this video (--video)");
    // The video must be the camera's: a few percent apart is padding (codecs
    // round 1080 up to 1088), more is another camera or a rescaled video.
    const int vw = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), vh = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
    const std::string sizes = "the video is " + std::to_string(vw) + "x" + std::to_string(vh) + ", the camera's image " +
                              std::to_string(cam.image_width_px) + "x" + std::to_string(cam.image_height_px);
    const double rw = static_cast<double>(vw) / cam.image_width_px, rh = static_cast<double>(vh) / cam.image_height_px;
    if (vw > 0 && vh > 0 && (std::abs(rw - 1) > kSizeTolerance || std::abs(rh - 1) > kSizeTolerance)) {
      return InvalidArgument(o.video + ": " + sizes + ": not this camera's video (calibrate the camera that filmed it, or "
                             "give its calibration)");
    }
    if (vw != cam.image_width_px || vh != cam.image_height_px) {
      files.warnings.push_back(o.video + ": " + sizes + " (a few pixels of padding); frames are drawn at the camera's size");
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir)) return IoError(out_dir + ": cannot create the output folder");
  const std::filesystem::path dir(out_dir);
  files.video = o.write_video ? (dir / "preview.avi").string() : "";
  files.contact_sheet = (dir / "contact_sheet.png").string();
  files.angles = (dir / "angles.png").string();
  files.trajectories = (dir / "trajectories.png").string();

  std::map<long long, size_t> track_row;
  if (tracks) {
    for (size_t i = 0; i < tracks->num_frames(); ++i) track_row[tracks->frames[i]] = i;
  }
  double fps = 30.0;
  if (n > 1 && std::isfinite(joints.times_s[0]) && std::isfinite(joints.times_s[n - 1]) && joints.times_s[n - 1] > joints.times_s[0]) {
    fps = static_cast<double>(n - 1) / (joints.times_s[n - 1] - joints.times_s[0]);
  }
  const cv::Size size(cam.image_width_px, cam.image_height_px);
  const double scale = std::max(1.0, std::min(size.width, size.height) / 480.0);
  const std::string tmp_video = files.video + ".partial.avi";
  cv::VideoWriter writer;
  if (o.write_video) {
    writer.open(tmp_video, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, size);
    if (!writer.isOpened()) return IoError(files.video + ": cannot open for writing");
  }
  const int sheet_n = o.sheet_columns * o.sheet_rows;
  std::vector<size_t> sheet_frames;
  for (int k = 0; k < sheet_n; ++k) sheet_frames.push_back(n == 1 ? 0 : static_cast<size_t>(std::lround(static_cast<double>(k) * (n - 1) / std::max(1, sheet_n - 1))));
  const cv::Size cell(size.width / 2, size.height / 2);
  cv::Mat sheet(cell.height * o.sheet_rows, cell.width * o.sheet_columns, CV_8UC3, cv::Scalar(0, 0, 0));
  long long video_frame = -1;
  cv::Mat frame;
  for (size_t f = 0; f < n; ++f) {
    cv::Mat img;
    if (cap.isOpened()) {
      // Video frames are numbered from 0; the joints' frame numbers index them.
      while (video_frame < joints.frames[f] && cap.read(frame)) ++video_frame;
      if (video_frame == joints.frames[f] && !frame.empty()) {
        cv::resize(frame, img, size);
        img = img * 0.7;  // Dim, so the overlay stands out.
      }
    }
    if (img.empty()) img = cv::Mat(size, CV_8UC3, cv::Scalar(48, 48, 48));
    DrawLegs(&img, cam, joints, f, scale);
    if (tracks) {  // Over the legs: where the model disagrees with the tracks shows.
      auto it = track_row.find(joints.frames[f]);
      if (it != track_row.end()) DrawTracked(&img, *tracks, it->second, scale);
    }
    const std::string label = "frame " + std::to_string(joints.frames[f]) +
                              (std::isfinite(joints.times_s[f]) ? "  t " + FormatFixed(joints.times_s[f], 2) + " s" : "");
    const int th = std::max(1, static_cast<int>(std::lround(scale)));
    cv::putText(img, label, cv::Point(10, static_cast<int>(24 * scale)), cv::FONT_HERSHEY_SIMPLEX, 0.6 * scale, kText, th, cv::LINE_AA);
    cv::putText(img, "left", cv::Point(10, size.height - static_cast<int>(34 * scale)), cv::FONT_HERSHEY_SIMPLEX, 0.55 * scale, kLeft, 2 * th, cv::LINE_AA);
    cv::putText(img, "right", cv::Point(10, size.height - static_cast<int>(12 * scale)), cv::FONT_HERSHEY_SIMPLEX, 0.55 * scale, kRight, 2 * th, cv::LINE_AA);
    if (o.write_video) writer.write(img);
    for (int k = 0; k < sheet_n; ++k) {
      if (sheet_frames[static_cast<size_t>(k)] != f) continue;
      cv::Mat small;
      cv::resize(img, small, cell, 0, 0, cv::INTER_AREA);
      small.copyTo(sheet(cv::Rect((k % o.sheet_columns) * cell.width, (k / o.sheet_columns) * cell.height, cell.width, cell.height)));
    }
  }
  if (o.write_video) {
    writer.release();
    std::filesystem::rename(tmp_video, files.video, ec);
    if (ec) {
      std::filesystem::remove(tmp_video, ec);
      return IoError(files.video + ": cannot rename the finished video into place");
    }
  }
  GAITLIFT_RETURN_IF_ERROR(WritePng(files.contact_sheet, sheet));

  std::vector<double> t(n);
  for (size_t f = 0; f < n; ++f) t[f] = std::isfinite(joints.times_s[f]) ? joints.times_s[f] : static_cast<double>(f) / fps;
  const LegAngles a = ComputeLegAngles(joints);
  cv::Mat plots(640, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  Plot(&plots, cv::Rect(0, 0, 900, 320), "hip flexion (left blue, right red)", t,
       {{&a.hip_flexion_deg[0], kLeft}, {&a.hip_flexion_deg[1], kRight}}, "deg");
  Plot(&plots, cv::Rect(0, 320, 900, 320), "knee flexion (left blue, right red)", t,
       {{&a.knee_flexion_deg[0], kLeft}, {&a.knee_flexion_deg[1], kRight}}, "deg");
  GAITLIFT_RETURN_IF_ERROR(WritePng(files.angles, plots));

  // Trajectories: x, y (height) and z of hip, knee and ankle against time, a plot per coordinate.
  cv::Mat traj(960, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  const char* axes[3] = {"x (m)", "y, height (m)", "z (m)"};
  for (int c = 0; c < 3; ++c) {
    std::vector<std::vector<double>> s;
    std::vector<cv::Scalar> cols;
    for (int side = 0; side < 2; ++side) {
      const LegJoints lj = LegOf(static_cast<Side>(side));
      int shade = 0;
      for (Joint jj : {lj.hip, lj.knee, lj.ankle}) {
        std::vector<double> v(n);
        for (size_t f = 0; f < n; ++f) v[f] = joints.at(f, jj)[c];
        s.push_back(std::move(v));
        const cv::Scalar base = side == 0 ? kLeft : kRight;
        cols.push_back(base * (1.0 - 0.3 * shade++));
      }
    }
    std::vector<std::pair<const std::vector<double>*, cv::Scalar>> series;
    for (size_t k = 0; k < s.size(); ++k) series.emplace_back(&s[k], cols[k]);
    Plot(&traj, cv::Rect(0, 320 * c, 900, 320),
         std::string("3D trajectories, ") + axes[c] + ": hip, knee, ankle (darker = lower joint)", t, series, "m");
  }
  GAITLIFT_RETURN_IF_ERROR(WritePng(files.trajectories, traj));
  return files;
}

}  // namespace gaitlift::vision
