#include "gaitlift/vision/render.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "opencv_quiet.h"
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aruco_dictionary.h"
#include "gaitlift/core/atomic_file.h"

namespace gaitlift::vision {
namespace {

cv::Mat Intrinsics(const camera::CameraModel& c) {
  return (cv::Mat_<double>(3, 3) << c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
}
cv::Mat Distortion(const camera::CameraModel& c) {
  std::vector<double> d = c.distortion;
  if (d.empty()) d.assign(4, 0.0);
  return cv::Mat(1, static_cast<int>(d.size()), CV_64F, d.data()).clone();
}

// Board texture in board units (metres): 1 = white, 0 = black. The board is
// drawn with a white margin of one square around it.
class BoardTexture {
 public:
  explicit BoardTexture(const BoardSpec& b) : b_(b) {
    if (b.kind == BoardSpec::Kind::kCharuco) {
      const int px_per_square = 100;
      auto dict = cv::aruco::getPredefinedDictionary(ArucoDictionary(b.dictionary).value_or(cv::aruco::DICT_4X4_50));
      auto board = cv::aruco::CharucoBoard::create(b.cols, b.rows, static_cast<float>(b.square_m),
                                                   static_cast<float>(b.marker_m), dict);
      board->draw(cv::Size(b.cols * px_per_square, b.rows * px_per_square), charuco_, 0, 1);
      scale_ = px_per_square / b.square_m;
    }
  }
  // Board-frame point (x, y) in metres, origin at the first inner corner
  // for a chessboard, at the board's corner for ChArUco; -1 off the board.
  double At(double x, double y) const {
    const double s = b_.square_m;
    if (b_.kind == BoardSpec::Kind::kChessboard) {
      // Squares from -1 .. cols (cols + 1 squares across), white margin beyond.
      const double i = std::floor(x / s) + 1, j = std::floor(y / s) + 1;
      if (i < -1 || j < -1 || i > b_.cols + 1 || j > b_.rows + 1) return -1.0;  // Off the board.
      if (i < 0 || j < 0 || i > b_.cols || j > b_.rows) return 1.0;
      return (static_cast<int>(i + j) % 2 == 0) ? 0.0 : 1.0;
    }
    const int u = static_cast<int>(std::floor(x * scale_)), v = static_cast<int>(std::floor(y * scale_));
    if (x < -s || y < -s || x > (b_.cols + 1) * s || y > (b_.rows + 1) * s) return -1.0;  // Off the board.
    if (u < 0 || v < 0 || u >= charuco_.cols || v >= charuco_.rows) return 1.0;
    return charuco_.at<unsigned char>(v, u) / 255.0;
  }

 private:
  BoardSpec b_;
  cv::Mat charuco_;
  double scale_ = 1.0;
};

}  // namespace

Status RenderBoardImage(const std::string& path, const camera::CameraModel& cam, const BoardSpec& board,
                        const BoardPose& pose) {
  GAITLIFT_RETURN_IF_ERROR(cam.Validate());
  GAITLIFT_RETURN_IF_ERROR(board.Validate());
  const int w = cam.image_width_px, h = cam.image_height_px;
  // Ideal (undistorted, normalised) coordinates on the grid of pixel
  // corners, bilinearly interpolated for the sub-samples (the distortion is
  // smooth at this scale).
  std::vector<cv::Point2f> grid;
  grid.reserve(static_cast<size_t>(w + 1) * (h + 1));
  for (int y = 0; y <= h; ++y) {
    for (int x = 0; x <= w; ++x) grid.emplace_back(static_cast<float>(x - 0.5), static_cast<float>(y - 0.5));
  }
  std::vector<cv::Point2d> ideal;
  std::vector<cv::Point2d> grid_d(grid.begin(), grid.end());
  cv::undistortPoints(grid_d, ideal, Intrinsics(cam), Distortion(cam), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-14));
  const BoardTexture tex(board);
  const Eigen::Matrix3d& R = pose.cam_from_board;
  const Eigen::Vector3d n = R.col(2);  // Board normal in the camera frame.
  const double d0 = n.dot(pose.t_m);
  constexpr int kSub = 4;  // Supersampling per axis.
  cv::Mat img(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const cv::Point2d& a = ideal[static_cast<size_t>(y) * (w + 1) + x];
      const cv::Point2d& b = ideal[static_cast<size_t>(y) * (w + 1) + x + 1];
      const cv::Point2d& c = ideal[static_cast<size_t>(y + 1) * (w + 1) + x];
      const cv::Point2d& d = ideal[static_cast<size_t>(y + 1) * (w + 1) + x + 1];
      double sum = 0;
      for (int sy = 0; sy < kSub; ++sy) {
        const double fy = (sy + 0.5) / kSub;
        for (int sx = 0; sx < kSub; ++sx) {
          const double fx = (sx + 0.5) / kSub;
          const cv::Point2d q = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
          const Eigen::Vector3d ray(q.x, q.y, 1.0);
          const double den = n.dot(ray);
          double v = 0.35;  // Background.
          if (std::abs(den) > 1e-9 && d0 / den > 0) {
            const Eigen::Vector3d pb = R.transpose() * (ray * (d0 / den) - pose.t_m);
            const double t = tex.At(pb.x(), pb.y());
            if (t >= 0) v = 0.1 + 0.8 * t;
          }
          sum += v;
        }
      }
      img.at<float>(y, x) = static_cast<float>(255.0 * sum / (kSub * kSub));
    }
  }
  // A little optical blur, as a real lens has.
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.6);
  img.convertTo(img, CV_8U);
  std::vector<unsigned char> png;
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) ext = ".png";
  if (!cv::imencode(ext, img, png)) return InvalidArgument(path + ": cannot encode an image of this type");
  return WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

std::vector<BoardPose> SpreadBoardPoses(const camera::CameraModel& cam, const BoardSpec& board, int count) {
  std::vector<BoardPose> poses;
  const int nc = board.kind == BoardSpec::Kind::kChessboard ? board.cols - 1 : board.cols;
  const int nr = board.kind == BoardSpec::Kind::kChessboard ? board.rows - 1 : board.rows;
  const Eigen::Vector3d half(0.5 * nc * board.square_m, 0.5 * nr * board.square_m, 0);
  // Distance where the board spans about 40 % of the image width.
  const double span = (nc + 2) * board.square_m;
  const double base = cam.fx_px * span / (0.4 * cam.image_width_px);
  for (int k = 0; k < count; ++k) {
    // Image positions on a 3x3 grid (then the centre), tilts alternating.
    const int cell = k % 9;
    const double u = (cell % 3 - 1) * 0.27 * cam.image_width_px, v = (cell / 3 - 1) * 0.25 * cam.image_height_px;
    const double z = base * (0.85 + 0.3 * ((k * 7) % 5) / 4.0);
    const double tx = ((k % 4) - 1.5) / 1.5 * 0.5, ty = (((k / 2) % 4) - 1.5) / 1.5 * 0.5;  // rad, +-29 deg
    const double tz = ((k % 3) - 1) * 0.2;
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(tz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tx, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(ty, Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
    const Eigen::Vector3d centre((u) / cam.fx_px * z, (v) / cam.fy_px * z, z);
    BoardPose p;
    p.cam_from_board = R;
    p.t_m = centre - R * half;
    poses.push_back(p);
  }
  return poses;
}

Status RenderMarkerVideo(const std::string& path, const camera::CameraModel& cam, const JointTrajectories3d& joints,
                         const MarkerStyle& style) {
  GAITLIFT_RETURN_IF_ERROR(cam.Validate());
  GAITLIFT_RETURN_IF_ERROR(joints.Validate());
  const size_t n = joints.num_frames();
  if (n < 2) return InvalidArgument("render: at least 2 frames are needed");
  double fps = 30.0;
  if (std::isfinite(joints.times_s[0]) && std::isfinite(joints.times_s[n - 1]) && joints.times_s[n - 1] > joints.times_s[0]) {
    fps = static_cast<double>(n - 1) / (joints.times_s[n - 1] - joints.times_s[0]);
  }
  const std::string tmp = path + ".partial.avi";
  {
    cv::VideoWriter out(tmp, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                        cv::Size(cam.image_width_px, cam.image_height_px));
    if (!out.isOpened()) return IoError(path + ": cannot open for writing an MJPG AVI");
    out.set(cv::VIDEOWRITER_PROP_QUALITY, 95);
    const Eigen::Vector3d centre = cam.CentreInWorld();
    constexpr int kShift = 4;  // Sub-pixel drawing: 1/16 px.
    auto fixed = [](const Eigen::Vector2d& p) {
      return cv::Point(static_cast<int>(std::lround(p.x() * (1 << kShift))), static_cast<int>(std::lround(p.y() * (1 << kShift))));
    };
    for (size_t f = 0; f < n; ++f) {
      cv::Mat img(cam.image_height_px, cam.image_width_px, CV_8UC3, cv::Scalar(30, 30, 30));
      // Far leg first, so the near leg's markers cover it as a body would.
      int order[2] = {0, 1};
      const double dl = (joints.at(f, Joint::kLKnee) - centre).norm(), dr = (joints.at(f, Joint::kRKnee) - centre).norm();
      if (dl < dr) std::swap(order[0], order[1]);
      for (int side : order) {
        const LegJoints lj = LegOf(static_cast<Side>(side));
        const Joint chain[4] = {lj.hip, lj.knee, lj.ankle, lj.toe};
        for (int i = 0; i + 1 < 4; ++i) {
          if (!joints.has_joint[JointIndex(chain[i])] || !joints.has_joint[JointIndex(chain[i + 1])]) continue;
          auto a = cam.ImgFromWorld(joints.at(f, chain[i])), b = cam.ImgFromWorld(joints.at(f, chain[i + 1]));
          if (a && b) cv::line(img, fixed(*a), fixed(*b), cv::Scalar(90, 90, 90), 2, cv::LINE_AA, kShift);
        }
      }
      for (int side : order) {
        for (int i = 3 * side; i < 3 * side + 3; ++i) {
          const Joint j = MarkerStyle::kJoints[static_cast<size_t>(i)];
          if (!joints.has_joint[JointIndex(j)]) continue;
          const Eigen::Vector3d& p = joints.at(f, j);
          if (!p.allFinite()) continue;
          auto q = cam.ImgFromWorld(p);
          if (!q) continue;
          cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(style.hues[static_cast<size_t>(i)], 255, 255)), bgr;
          cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
          const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
          // Perspective: a marker of the given radius at 5 m.
          const double r = style.radius_px * 5.0 / std::max(0.5, cam.CamFromWorld(p).z());
          cv::circle(img, fixed(*q), static_cast<int>(std::lround(r * (1 << kShift))), cv::Scalar(c[0], c[1], c[2]),
                     cv::FILLED, cv::LINE_AA, kShift);
        }
      }
      out.write(img);
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return IoError(path + ": cannot rename the finished video into place");
  }
  return Status::Ok();
}

StatusOr<std::pair<int, int>> VideoFrameSize(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) return IoError(path + ": no such file (--video)");
  cv::VideoCapture cap;
  if (!OpenVideo(&cap, path)) return InvalidArgument(path + ": OpenCV cannot open this video (--video)");
  const int w = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), h = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  if (w <= 0 || h <= 0) return InvalidArgument(path + ": the video's frame size is unknown (--video)");
  return std::pair<int, int>(w, h);
}

}  // namespace gaitlift::vision
