#include "gaitlift/vision/calibration.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aruco_dictionary.h"
#include "opencv_quiet.h"

#include "gaitlift/core/text.h"

namespace gaitlift::vision {
namespace {

struct View {
  std::string name;
  std::vector<cv::Point2f> image;
  std::vector<cv::Point3f> board;
};

StatusOr<cv::aruco::PREDEFINED_DICTIONARY_NAME> DictionaryByName(const std::string& name) {
  if (auto d = ArucoDictionary(name)) return *d;
  return InvalidArgument("--dictionary: unknown ArUco dictionary '" + name + "'; expected e.g. DICT_4X4_50, DICT_5X5_100, DICT_6X6_250");
}

// Finds the board in a grey image; false when it is not (fully) there.
bool Detect(const cv::Mat& grey, const BoardSpec& b, View* v) {
  v->image.clear();
  v->board.clear();
  const std::vector<std::array<double, 3>> corners = b.Corners();
  if (b.kind == BoardSpec::Kind::kChessboard) {
    std::vector<cv::Point2f> found;
    if (!cv::findChessboardCorners(grey, cv::Size(b.cols, b.rows), found,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      return false;
    }
    cv::cornerSubPix(grey, found, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-4));
    v->image = found;
    for (const auto& c : corners) v->board.emplace_back(c[0], c[1], c[2]);
    return true;
  }
  auto dict = cv::aruco::getPredefinedDictionary(*DictionaryByName(b.dictionary));
  auto board = cv::aruco::CharucoBoard::create(b.cols, b.rows, static_cast<float>(b.square_m),
                                               static_cast<float>(b.marker_m), dict);
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(grey, dict, marker_corners, ids);
  if (ids.size() < 4) return false;
  std::vector<cv::Point2f> charuco;
  std::vector<int> charuco_ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, ids, grey, board, charuco, charuco_ids);
  if (charuco.size() < 8) return false;
  // A small window: the markers' edges lie close to the corners.
  cv::cornerSubPix(grey, charuco, cv::Size(3, 3), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-4));
  for (size_t i = 0; i < charuco.size(); ++i) {
    const auto& c = corners[static_cast<size_t>(charuco_ids[i])];
    v->image.push_back(charuco[i]);
    v->board.emplace_back(c[0], c[1], c[2]);
  }
  return true;
}

bool IsVideo(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".avi" || ext == ".mp4" || ext == ".mov" || ext == ".mkv" || ext == ".webm" || ext == ".m4v";
}

Status ReadImageSize(const cv::Mat& m, const std::string& name, cv::Size* size) {
  if (size->width == 0) {
    *size = m.size();
  } else if (m.size() != *size) {
    return InvalidArgument(name + ": image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                           ", the first was " + std::to_string(size->width) + "x" + std::to_string(size->height) +
                           "; all views must come from one camera at one resolution");
  }
  return Status::Ok();
}

cv::Mat Grey(const cv::Mat& m) {
  if (m.channels() == 1) return m;
  cv::Mat g;
  cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  return g;
}

}  // namespace

Status BoardSpec::Validate() const {
  if (cols < 2 || rows < 2 || cols > 100 || rows > 100) {
    return InvalidArgument("--board: expected COLSxROWS between 2 and 100 each, e.g. 9x6");
  }
  if (!(square_m > 0) || !std::isfinite(square_m) || square_m > 10) {
    return InvalidArgument("--square: expected the square size in metres (> 0), got " + FormatDouble(square_m));
  }
  if (kind == Kind::kCharuco) {
    if (!(marker_m > 0) || !(marker_m < square_m)) {
      return InvalidArgument("--marker: expected the ArUco marker size in metres, smaller than --square");
    }
    GAITLIFT_RETURN_IF_ERROR(DictionaryByName(dictionary).status());
    if (cols < 3 || rows < 3) return InvalidArgument("--board: a ChArUco board needs at least 3x3 squares");
  }
  return Status::Ok();
}

std::vector<std::array<double, 3>> BoardSpec::Corners() const {
  // Chessboard: inner corners row by row (OpenCV's order). ChArUco: inner
  // corners of a cols x rows squares board, ids row by row.
  const int nc = kind == Kind::kChessboard ? cols : cols - 1;
  const int nr = kind == Kind::kChessboard ? rows : rows - 1;
  std::vector<std::array<double, 3>> out;
  for (int r = 0; r < nr; ++r) {
    for (int c = 0; c < nc; ++c) {
      const double off = kind == Kind::kChessboard ? 0.0 : square_m;
      out.push_back({off + c * square_m, off + r * square_m, 0.0});
    }
  }
  return out;
}

StatusOr<BoardSpec> ParseBoardSize(const std::string& text, BoardSpec board) {
  const size_t x = text.find_first_of("xX");
  auto cols = x == std::string::npos ? std::nullopt : ParseInt(text.substr(0, x));
  auto rows = x == std::string::npos ? std::nullopt : ParseInt(text.substr(x + 1));
  if (!cols || !rows) return InvalidArgument("--board: expected COLSxROWS, e.g. 9x6, got '" + text + "'");
  board.cols = static_cast<int>(*cols);
  board.rows = static_cast<int>(*rows);
  return board;
}

Status CalibrationOptions::Validate() const {
  GAITLIFT_RETURN_IF_ERROR(board.Validate());
  if (distortion_terms != 4 && distortion_terms != 5 && distortion_terms != 8) {
    return InvalidArgument("--distortion: expected 4, 5 or 8 coefficients");
  }
  if (max_video_frames < 3) return InvalidArgument("--max-views: expected at least 3");
  return Status::Ok();
}

StatusOr<CalibrationResult> CalibrateCamera(const std::vector<std::string>& inputs, const CalibrationOptions& o,
                                            const std::function<void(int, int)>& progress) {
  GAITLIFT_RETURN_IF_ERROR(o.Validate());
  if (inputs.empty()) return InvalidArgument("calibrate: no images or video given");
  CalibrationResult result;
  std::vector<View> views;
  cv::Size size(0, 0);
  int done = 0;
  const int total = static_cast<int>(inputs.size());
  for (const std::string& in : inputs) {
    if (!std::filesystem::is_regular_file(in)) return IoError(in + ": no such file");
    if (IsVideo(in)) {
      cv::VideoCapture cap;
      if (!OpenVideo(&cap, in)) {
        return InvalidArgument(in + ": OpenCV cannot open this video (expected e.g. an MJPG AVI or MP4)");
      }
      const int frames = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT));
      const int step = std::max(1, frames / o.max_video_frames);
      cv::Mat frame;
      for (int f = 0; cap.read(frame); ++f) {
        if (f % step) continue;
        GAITLIFT_RETURN_IF_ERROR(ReadImageSize(frame, in, &size));
        View v;
        v.name = in + " frame " + std::to_string(f);
        if (Detect(Grey(frame), o.board, &v)) views.push_back(std::move(v));
      }
    } else {
      cv::Mat img;
      {
        QuietOpenCv quiet;
        img = cv::imread(in, cv::IMREAD_GRAYSCALE);
      }
      if (img.empty()) return InvalidArgument(in + ": not an image OpenCV can read (expected PNG, JPEG, BMP, TIFF)");
      GAITLIFT_RETURN_IF_ERROR(ReadImageSize(img, in, &size));
      View v;
      v.name = in;
      if (Detect(img, o.board, &v)) {
        views.push_back(std::move(v));
      } else {
        result.unused.push_back(in);
      }
    }
    if (progress) progress(++done, total);
  }
  if (views.size() < 3) {
    return InvalidArgument("calibrate: the " + std::string(o.board.kind == BoardSpec::Kind::kChessboard ? "chessboard" : "ChArUco board") +
                           " (" + std::to_string(o.board.cols) + "x" + std::to_string(o.board.rows) +
                           ") was found in " + std::to_string(views.size()) +
                           " views; at least 3 are needed (check --board: inner corners for a chessboard, squares for ChArUco)");
  }
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<std::vector<cv::Point3f>> object_points;
  for (const View& v : views) {
    image_points.push_back(v.image);
    object_points.push_back(v.board);
  }
  cv::Mat K, D;
  std::vector<cv::Mat> rvecs, tvecs;
  int flags = 0;
  if (o.distortion_terms == 4) flags |= cv::CALIB_FIX_K3;
  if (o.distortion_terms == 8) flags |= cv::CALIB_RATIONAL_MODEL;
  const double rms = cv::calibrateCamera(object_points, image_points, size, K, D, rvecs, tvecs, flags,
                                         cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12));
  camera::CameraModel& cam = result.camera;
  cam.image_width_px = size.width;
  cam.image_height_px = size.height;
  cam.fx_px = K.at<double>(0, 0);
  cam.fy_px = K.at<double>(1, 1);
  cam.cx_px = K.at<double>(0, 2);
  cam.cy_px = K.at<double>(1, 2);
  const int nd = o.distortion_terms;
  cam.distortion.assign(nd, 0.0);
  for (int i = 0; i < nd && i < static_cast<int>(D.total()); ++i) cam.distortion[i] = D.at<double>(i);
  result.rms_px = rms;
  result.views_used = static_cast<int>(views.size());

  // Coverage: which cells of a 4x4 grid over the image saw corners.
  bool cells[4][4] = {};
  for (const View& v : views) {
    for (const cv::Point2f& p : v.image) {
      const int cx = std::clamp(static_cast<int>(4 * p.x / size.width), 0, 3);
      const int cy = std::clamp(static_cast<int>(4 * p.y / size.height), 0, 3);
      cells[cy][cx] = true;
    }
  }
  int covered = 0;
  for (auto& row : cells) {
    for (bool c : row) covered += c ? 1 : 0;
  }
  result.coverage = covered / 16.0;
  if (result.coverage < 0.75) {
    result.warnings.push_back("poor coverage: corners fell in " + std::to_string(covered) +
                              " of 16 image cells; move the board into the corners and edges of the view, or the "
                              "distortion away from the centre is a guess");
  }
  if (views.size() < 10) {
    result.warnings.push_back("only " + std::to_string(views.size()) + " views with the board; 10-30 at varied tilts give a stable calibration");
  }
  if (rms > 1.0) {
    result.warnings.push_back("RMS reprojection error " + FormatDouble(rms) + " px is large (expected < 0.5 px): blur, a wrong --square or a board that is not flat?");
  }

  if (!o.floor_view.empty()) {
    cv::Mat img;
    {
      QuietOpenCv quiet;
      img = cv::imread(o.floor_view, cv::IMREAD_GRAYSCALE);
    }
    if (img.empty()) return InvalidArgument(o.floor_view + ": not an image OpenCV can read (--floor)");
    if (img.size() != size) return InvalidArgument(o.floor_view + ": --floor image size differs from the calibration views");
    View v;
    if (!Detect(img, o.board, &v)) return InvalidArgument(o.floor_view + ": no board found in the --floor view");
    cv::Mat rvec, tvec;
    cv::solvePnP(v.board, v.image, K, D, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
    std::vector<cv::Point2f> back;
    cv::projectPoints(v.board, rvec, tvec, K, D, back);
    double e2 = 0;
    for (size_t i = 0; i < back.size(); ++i) {
      const cv::Point2f d = back[i] - v.image[i];
      e2 += d.dot(d);
    }
    result.floor_rms_px = std::sqrt(e2 / static_cast<double>(back.size()));
    cv::Mat Rm;
    cv::Rodrigues(rvec, Rm);
    Eigen::Matrix3d R_cb;
    Eigen::Vector3d t_cb;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R_cb(i, j) = Rm.at<double>(i, j);
      t_cb(i) = tvec.at<double>(i);
    }
    // World from board: x along the board's columns, up out of the floor
    // towards the camera, z completing a right-handed frame; origin at the
    // board's first corner.
    const Eigen::Vector3d centre_in_board = -R_cb.transpose() * t_cb;
    Eigen::Matrix3d world_from_board;
    if (centre_in_board.z() < 0) {  // Board z points away from the camera: into the floor.
      world_from_board << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    } else {
      world_from_board << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    }
    cam.has_extrinsics = true;
    cam.cam_from_world_rotation = R_cb * world_from_board.transpose();
    cam.cam_from_world_translation_m = t_cb;
  }
  GAITLIFT_RETURN_IF_ERROR(cam.Validate());
  return result;
}

}  // namespace gaitlift::vision
