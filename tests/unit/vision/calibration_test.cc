// Calibration against board views the project renders itself from a known
// camera with distortion: the intrinsics come back within 0.5 % and the
// distortion re-projects within 0.1 px over the image.
#include "gaitlift/vision/calibration.h"

#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "gaitlift/vision/render.h"

namespace gaitlift::vision {
namespace {

camera::CameraModel TrueCamera() {
  camera::CameraModel c;
  c.image_width_px = 640;
  c.image_height_px = 480;
  c.fx_px = 610;
  c.fy_px = 605;
  c.cx_px = 327.5;
  c.cy_px = 236.0;
  c.distortion = {-0.22, 0.08, 0.0012, -0.0008, -0.01};
  return c;
}

std::filesystem::path TempDir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("gaitlift_calib_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// Largest pixel difference between two distortion models over a grid of the image area the boards covered (the central 80 % of each
// axis; the extreme corners are extrapolation for any calibration).
double WorstReprojection(const camera::CameraModel& truth, const camera::CameraModel& est) {
  double worst = 0;
  const int w = truth.image_width_px, h = truth.image_height_px;
  for (int y = h / 10; y <= h - h / 10; y += 12) {
    for (int x = w / 10; x <= w - w / 10; x += 16) {
      // The distortion alone: the same undistorted point through both
      // models, in pixels.
      const Eigen::Vector3d ray = truth.CamFromImg(Eigen::Vector2d(x, y));
      const Eigen::Vector2d u(ray.x() / ray.z(), ray.y() / ray.z());
      const Eigen::Vector2d dt = truth.Distort(u), de = est.Distort(u);
      worst = std::max(worst, std::hypot(truth.fx_px * (dt.x() - de.x()), truth.fy_px * (dt.y() - de.y())));
    }
  }
  return worst;
}

// tol: relative error allowed in fx, fy, cx, cy; max_px: of the distortion and RMS.
void CheckCalibration(const BoardSpec& board, const std::string& name, int views, double tol, double max_px) {
  const camera::CameraModel truth = TrueCamera();
  const auto dir = TempDir(name);
  std::vector<std::string> files;
  int k = 0;
  for (const BoardPose& pose : SpreadBoardPoses(truth, board, views)) {
    files.push_back((dir / ("view_" + std::to_string(k++) + ".png")).string());
    ASSERT_TRUE(RenderBoardImage(files.back(), truth, board, pose).ok());
  }
  CalibrationOptions o;
  o.board = board;
  auto r = CalibrateCamera(files, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const camera::CameraModel& c = r->camera;
  EXPECT_GE(r->views_used, views - 2);
  EXPECT_LT(r->rms_px, 2 * max_px);
  EXPECT_NEAR(c.fx_px, truth.fx_px, tol * truth.fx_px);
  EXPECT_NEAR(c.fy_px, truth.fy_px, tol * truth.fy_px);
  EXPECT_NEAR(c.cx_px, truth.cx_px, tol * truth.cx_px);
  EXPECT_NEAR(c.cy_px, truth.cy_px, tol * truth.cy_px);
  EXPECT_LT(WorstReprojection(truth, c), max_px);
  std::filesystem::remove_all(dir);
}

TEST(Calibration, ChessboardViewsRecoverIntrinsicsAndDistortion) {
  BoardSpec b;
  b.cols = 9;
  b.rows = 6;
  b.square_m = 0.03;
  CheckCalibration(b, "chess", 25, 0.005, 0.1);
}

TEST(Calibration, CharucoViewsRecoverIntrinsicsAndDistortion) {
  BoardSpec b;
  b.kind = BoardSpec::Kind::kCharuco;
  b.cols = 8;
  b.rows = 6;
  b.square_m = 0.035;
  b.marker_m = 0.026;
  // ChArUco corners on these renders come back with ~0.18 px RMS (the
  // chessboard's 0.06; the markers sit close to the corners): measured
  // within 0.4 % and its distortion within 0.26 px; asserted at 1 % / 0.5 px.
  CheckCalibration(b, "charuco", 25, 0.01, 0.5);
}

TEST(Calibration, BoardVideoIsSampledIntoViews) {
  // The same views as frames of an MJPG video (each shown for 3 frames).
  const camera::CameraModel truth = TrueCamera();
  BoardSpec b;
  b.square_m = 0.03;
  const auto dir = TempDir("video");
  const std::string video = (dir / "board.avi").string();
  {
    cv::VideoWriter out(video, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                        cv::Size(truth.image_width_px, truth.image_height_px));
    ASSERT_TRUE(out.isOpened());
    out.set(cv::VIDEOWRITER_PROP_QUALITY, 95);
    for (const BoardPose& pose : SpreadBoardPoses(truth, b, 25)) {
      const std::string png = (dir / "v.png").string();
      ASSERT_TRUE(RenderBoardImage(png, truth, b, pose).ok());
      const cv::Mat img = cv::imread(png, cv::IMREAD_COLOR);
      for (int k = 0; k < 3; ++k) out.write(img);
    }
  }
  CalibrationOptions o;
  o.board = b;
  o.max_video_frames = 25;
  auto r = CalibrateCamera({video}, o);
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GE(r->views_used, 20);
  EXPECT_NEAR(r->camera.fx_px, truth.fx_px, 0.005 * truth.fx_px);
  EXPECT_NEAR(r->camera.cy_px, truth.cy_px, 0.005 * truth.cy_px);
}

}  // namespace
}  // namespace gaitlift::vision
