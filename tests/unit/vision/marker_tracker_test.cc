// Marker tracking on videos the project renders from real walking mocap:
// within 1 px RMS of the projected truth, every identity right through the
// leg crossings; and the floor view of calibrate gives the camera's pose.
#include "gaitlift/vision/marker_tracker.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>

#include "gaitlift/core/units.h"
#include "gaitlift/synth/mocap_joints.h"
#include "gaitlift/synth/synth.h"
#include "gaitlift/vision/calibration.h"
#include "gaitlift/vision/render.h"
#include "test_data.h"

namespace gaitlift::vision {
namespace {

std::filesystem::path Temp(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("gaitlift_vision_" + name + "_" + std::to_string(::getpid()));
}

class TrackClip : public ::testing::TestWithParam<std::pair<const char*, double>> {};

TEST_P(TrackClip, WithinOnePixelRmsAndIdentitiesRight) {
  const auto [clip, yaw] = GetParam();
  GAITLIFT_SKIP_WITHOUT_DATA("mocap/" + std::string(clip) + ".bvh");
  auto doc = io::bvh::ReadBvh(test::DataFile("mocap/" + std::string(clip) + ".bvh"));
  ASSERT_TRUE(doc.ok());
  synth::MocapReport mr;
  auto truth = synth::MocapToJoints(*doc, synth::MocapOptions(), &mr);
  ASSERT_TRUE(truth.ok());
  synth::CameraPlacement place;
  place.yaw_deg = yaw;
  const camera::CameraModel cam = synth::PlaceCamera(camera::PaperCamera(), *truth, place);
  const std::string video = Temp("track").string() + ".avi";
  ASSERT_TRUE(RenderMarkerVideo(video, cam, *truth, MarkerStyle()).ok());
  MarkerTrackReport report;
  auto tracks = TrackMarkers(video, MarkerTrackOptions(), &report);
  std::filesystem::remove(video);
  ASSERT_TRUE(tracks.ok()) << tracks.status().message();
  ASSERT_EQ(tracks->num_frames(), truth->num_frames());
  double se = 0;
  size_t n = 0, wrong = 0, expected = 0;
  for (size_t f = 0; f < truth->num_frames(); ++f) {
    for (Joint j : MarkerStyle::kJoints) {
      const Joint other = static_cast<Joint>((JointIndex(j) + 5) % 10);
      auto p = cam.ImgFromWorld(truth->at(f, j));
      auto q = cam.ImgFromWorld(truth->at(f, other));
      if (!p || !cam.InImage(*p)) continue;
      ++expected;
      const Observation2d& o = tracks->at(f, j);
      if (!o.valid()) continue;
      const Eigen::Vector2d m(o.x_px, o.y_px);
      const double d = (m - *p).norm();
      if (q && d > 3 && (m - *q).norm() < d) ++wrong;  // Nearer the other leg's marker: a swapped identity.
      se += d * d;
      ++n;
    }
  }
  EXPECT_EQ(wrong, 0u) << clip;
  EXPECT_GT(n, expected * 9 / 10) << clip << ": most visible markers are found";
  EXPECT_LT(std::sqrt(se / static_cast<double>(n)), 1.0) << clip;
}

INSTANTIATE_TEST_SUITE_P(SharedMocap, TrackClip,
                         ::testing::Values(std::make_pair("cmu_ccrig_007_04", 90.0),
                                           std::make_pair("cmu_ccrig_002_01", 90.0),
                                           std::make_pair("bandai_2_walk-turn-left_normal_001", 60.0)),
                         [](const auto& info) {
                           std::string s = info.param.first;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s + "_yaw" + std::to_string(static_cast<int>(info.param.second));
                         });

TEST(Calibration, FloorViewGivesTheCameraPoseWithYUp) {
  // A camera 1.4 m above the floor, looking down 35 degrees at a board on the floor 2 m ahead.
  camera::CameraModel cam;
  cam.image_width_px = 640;
  cam.image_height_px = 480;
  cam.fx_px = cam.fy_px = 600;
  cam.cx_px = 320;
  cam.cy_px = 240;
  cam.distortion = {-0.1, 0.02, 0, 0, 0};
  cam.has_extrinsics = true;
  // World: Y up; the camera looks along +Z world, tilted down.
  const double tilt = DegToRad(35);
  Eigen::Matrix3d look;  // Camera axes (x right, y down, z forward) in world.
  const Eigen::Vector3d z(0, -std::sin(tilt), std::cos(tilt)), x(1, 0, 0);
  const Eigen::Vector3d y = z.cross(x);
  look.col(0) = x;
  look.col(1) = y;
  look.col(2) = z;
  cam.cam_from_world_rotation = look.transpose();
  const Eigen::Vector3d centre(0.1, 1.4, -2.0);
  cam.cam_from_world_translation_m = -cam.cam_from_world_rotation * centre;
  BoardSpec board;
  board.cols = 9;
  board.rows = 6;
  board.square_m = 0.06;
  // The board on the floor, first corner at the world origin, columns along
  // +X, rows along +Z (board z down into the floor).
  Eigen::Matrix3d world_from_board;
  world_from_board << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  BoardPose floor;
  floor.cam_from_board = cam.cam_from_world_rotation * world_from_board;
  floor.t_m = cam.cam_from_world_translation_m;
  const auto dir = Temp("floor");
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  int k = 0;
  for (const BoardPose& pose : SpreadBoardPoses(cam, board, 20)) {
    files.push_back((dir / ("v" + std::to_string(k++) + ".png")).string());
    ASSERT_TRUE(RenderBoardImage(files.back(), cam, board, pose).ok());
  }
  CalibrationOptions o;
  o.board = board;
  o.floor_view = (dir / "floor.png").string();
  ASSERT_TRUE(RenderBoardImage(o.floor_view, cam, board, floor).ok());
  auto r = CalibrateCamera(files, o);
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_TRUE(r->camera.has_extrinsics);
  EXPECT_LT((r->camera.CentreInWorld() - centre).norm(), 0.01) << r->camera.CentreInWorld().transpose();
  EXPECT_LT((r->camera.cam_from_world_rotation - cam.cam_from_world_rotation).norm(), 0.005);
  EXPECT_LT(r->floor_rms_px, 0.2);
}

}  // namespace
}  // namespace gaitlift::vision
