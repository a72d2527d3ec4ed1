#include "gaitlift/camera/camera_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <random>

namespace gaitlift::camera {
namespace {

using ::testing::HasSubstr;

const char kYaml[] = R"(%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 900., 0., 320., 0., 910., 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.2, 0.05, 0.001, -0.002, 0.01 ]
rvec: [0.1, -0.2, 0.05]
tvec: [0.3, 1.0, 5.0]
)";

const char kJson[] = R"({
  "image_width": 640, "image_height": 480,
  "camera_matrix": {"type_id": "opencv-matrix", "rows": 3, "cols": 3, "dt": "d",
                    "data": [900.0, 0.0, 320.0, 0.0, 910.0, 240.0, 0.0, 0.0, 1.0]},
  "distortion_coefficients": [-0.2, 0.05, 0.001, -0.002, 0.01, 0.0, 0.0, 0.0]
})";

TEST(CameraFile, ReadsOpenCvYamlWithRvecAndTvec) {
  auto cam = ParseCamera(kYaml, "cam.yaml", false);
  ASSERT_TRUE(cam.ok()) << cam.status().message();
  EXPECT_DOUBLE_EQ(cam->fx_px, 900);
  EXPECT_DOUBLE_EQ(cam->cy_px, 240);
  EXPECT_EQ(cam->distortion.size(), 5u);
  EXPECT_TRUE(cam->has_extrinsics);
  cv::Mat R;
  cv::Rodrigues(cv::Vec3d(0.1, -0.2, 0.05), R);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(cam->cam_from_world_rotation(i, j), R.at<double>(i, j), 1e-12);
  }
  EXPECT_DOUBLE_EQ(cam->cam_from_world_translation_m.z(), 5.0);
}

TEST(CameraFile, ReadsOpenCvJson) {
  auto cam = ParseCamera(kJson, "cam.json", true);
  ASSERT_TRUE(cam.ok()) << cam.status().message();
  EXPECT_DOUBLE_EQ(cam->fy_px, 910);
  EXPECT_EQ(cam->distortion.size(), 8u);
  EXPECT_FALSE(cam->has_extrinsics);
}

TEST(CameraFile, ReadsTheTsaiForm) {
  auto cam = ParseCamera(
      "image_width: 640\nimage_height: 480\nf_mm: 7.0607\ndx_mm: 0.00765625\ndy_mm: 0.00772916666\n"
      "u0_px: 322.5155\nv0_px: 232.47737\n",
      "tsai.yaml", false);
  ASSERT_TRUE(cam.ok()) << cam.status().message();
  EXPECT_NEAR(cam->fx_px, 922.2, 0.1);
  EXPECT_NEAR(cam->fy_px, 913.5, 0.1);
  EXPECT_NEAR(cam->fx_px, PaperCamera().fx_px, 1e-9);
}

TEST(CameraFile, YamlRoundTrips) {
  auto cam = ParseCamera(kYaml, "cam.yaml", false);
  ASSERT_TRUE(cam.ok());
  auto yaml = FormatCameraYaml(*cam, "test");
  ASSERT_TRUE(yaml.ok());
  auto back = ParseCamera(*yaml, "back.yaml", false);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->fx_px, cam->fx_px);
  EXPECT_EQ(back->distortion, cam->distortion);
  EXPECT_TRUE((back->cam_from_world_rotation - cam->cam_from_world_rotation).cwiseAbs().maxCoeff() < 1e-15);
}

// The files are OpenCV's though OpenCV does not read them here (libyaml does):
// cv::FileStorage reads what FormatCameraYaml writes, to the bit ...
TEST(CameraFile, OpenCvReadsWhatIsWritten) {
  auto cam = ParseCamera(kYaml, "cam.yaml", false);
  ASSERT_TRUE(cam.ok());
  cam->fx_px = 922.2138775510202;  // Digits that need all 17.
  cam->cam_from_world_translation_m.x() = -1.0 / 3.0;
  auto yaml = FormatCameraYaml(*cam, "a comment\nover two lines");
  ASSERT_TRUE(yaml.ok());
  cv::FileStorage fs(*yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 640);
  EXPECT_EQ(static_cast<int>(fs["image_height"]), 480);
  cv::Mat K, d, R, t;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> d;
  fs["rotation_matrix"] >> R;
  fs["translation"] >> t;
  ASSERT_EQ(K.rows, 3);
  ASSERT_EQ(K.cols, 3);
  EXPECT_EQ(K.at<double>(0, 0), cam->fx_px);
  EXPECT_EQ(K.at<double>(1, 2), cam->cy_px);
  EXPECT_EQ(K.at<double>(2, 2), 1.0);
  ASSERT_EQ(d.total(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(d.at<double>(i), cam->distortion[i]);
  ASSERT_EQ(R.rows, 3);
  ASSERT_EQ(t.total(), 3u);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(R.at<double>(i, j), cam->cam_from_world_rotation(i, j));
    EXPECT_EQ(t.at<double>(i), cam->cam_from_world_translation_m(i));
  }
}

// ... and ParseCamera what cv::FileStorage writes, YAML and JSON.
TEST(CameraFile, ReadsWhatOpenCvWrites) {
  for (const int format : {cv::FileStorage::FORMAT_YAML, cv::FileStorage::FORMAT_JSON}) {
    cv::FileStorage fs(format == cv::FileStorage::FORMAT_YAML ? ".yaml" : ".json",
                       cv::FileStorage::WRITE | cv::FileStorage::MEMORY | format);
    fs.writeComment("written by OpenCV");
    fs << "image_width" << 1280 << "image_height" << 720;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 1050.25, 0, 639.5, 0, 1049.75, 359.5, 0, 0, 1);
    fs << "distortion_coefficients" << (cv::Mat_<double>(1, 5) << -0.1, 0.01, 1e-4, -2e-4, 0);
    cv::Mat R;
    cv::Rodrigues(cv::Vec3d(0.2, -0.1, 0.3), R);
    fs << "rotation_matrix" << R << "translation" << (cv::Mat_<double>(3, 1) << 0.25, 1.5, 6.125);
    const std::string text = fs.releaseAndGetString();
    auto cam = ParseCamera(text, "opencv", format == cv::FileStorage::FORMAT_JSON);
    ASSERT_TRUE(cam.ok()) << cam.status().message() << "\n" << text;
    EXPECT_EQ(cam->image_width_px, 1280);
    EXPECT_EQ(cam->fx_px, 1050.25);
    EXPECT_EQ(cam->fy_px, 1049.75);
    EXPECT_EQ(cam->cx_px, 639.5);
    ASSERT_EQ(cam->distortion.size(), 5u);
    EXPECT_EQ(cam->distortion[3], -2e-4);
    ASSERT_TRUE(cam->has_extrinsics);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) EXPECT_EQ(cam->cam_from_world_rotation(i, j), R.at<double>(i, j));
    }
    EXPECT_EQ(cam->cam_from_world_translation_m.z(), 6.125);
  }
}

// OpenCV's reader's leniencies that hand-written files lean on: "name:value" without the space, CRLF, a block list.
TEST(CameraFile, ReadsWhatOpenCvsReaderForgives) {
  for (const char* text :
       {"image_width:640\nimage_height:480\ncamera_matrix:[900, 0, 320, 0, 900, 240, 0, 0, 1]\n",
        "%YAML:1.0\r\nimage_width: 640\r\nimage_height: 480\r\n"
        "camera_matrix: [900, 0, 320, 0, 900, 240, 0, 0, 1]\r\n",
        "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data:\n    - 900\n    - 0\n    - 320\n"
        "    - 0\n    - 900\n    - 240\n    - 0\n    - 0\n    - 1\n"}) {
    auto cam = ParseCamera(text, "hand.yaml", false);
    ASSERT_TRUE(cam.ok()) << cam.status().message() << "\n" << text;
    EXPECT_EQ(cam->image_width_px, 640);
    EXPECT_EQ(cam->fx_px, 900.0);
    EXPECT_EQ(cam->cy_px, 240.0);
  }
}

struct BadCamera {
  const char* text;
  const char* expect;
};
void PrintTo(const BadCamera& b, std::ostream* os) { *os << b.expect; }
class CameraFileBad : public ::testing::TestWithParam<BadCamera> {};

TEST_P(CameraFileBad, NamesTheField) {
  auto cam = ParseCamera(GetParam().text, "bad.yaml", false);
  ASSERT_FALSE(cam.ok());
  EXPECT_THAT(cam.status().message(), HasSubstr("bad.yaml"));
  EXPECT_THAT(cam.status().message(), HasSubstr(GetParam().expect));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CameraFileBad,
    ::testing::Values(
        BadCamera{"", "empty"}, BadCamera{"image_width: 640\nimage_height: 480\n", "camera_matrix: missing"},
        BadCamera{"image_width: 0\nimage_height: 480\ncamera_matrix: [1,0,1,0,1,1,0,0,1]\n", "image_width"},
        BadCamera{"image_width: 640\nimage_height: 480\ncamera_matrix: [-5,0,1,0,1,1,0,0,1]\n", "fx and fy"},
        BadCamera{"image_width: 640\nimage_height: 480\ncamera_matrix: [1,0,1,0,1,1,0,0]\n", "expected 9"},
        BadCamera{"image_width: 640\nimage_height: 480\ncamera_matrix: [1,0,1,0,1,1,0,0,1]\n"
                  "distortion_coefficients: [0.1,0,0,0,0,0]\n",
                  "expected 4, 5, 8, 12 or 14"},
        BadCamera{"image_width: 640\nimage_height: 480\ncamera_matrix: [1,0,1,0,1,1,0,0,1]\n"
                  "rotation_matrix: [1,0,0,0,1,0,0,0,2]\ntranslation: [0,0,0]\n",
                  "orthonormal"},
        BadCamera{"image_width: 640\nimage_height: 480\ncamera_matrix: [1,0,1,0,1,1,0,0,1]\n"
                  "rotation_matrix: [1,0,0,0,-1,0,0,0,1]\ntranslation: [0,0,0]\n",
                  "determinant +1"},
        BadCamera{"image_width: 640\nimage_height: 480\ncamera_matrix: [1,0,1,0,1,1,0,0,1]\n"
                  "rotation_matrix: [1,0,0,0,1,0,0,0,1]\n",
                  "translation"},
        BadCamera{"image_width: 640\nimage_height: 480\nf_mm: 7\ndx_mm: 0\ndy_mm: 0.01\nu0_px: 1\nv0_px: 1\n", "dx_mm"},
        BadCamera{"image_width: 640\nimage_height: [\n", "not valid OpenCV YAML"},
        BadCamera{"image_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: three\n   cols: 3\n"
                  "   data: [1,0,1,0,1,1,0,0,1]\n",
                  "rows must be a whole number"},
        BadCamera{"image_width: 640\nimage_height: 480\ncamera_matrix: [1,0,1,0,'1',1,0,0,1]\n", "found text '1'"},
        BadCamera{"image_width: 640\nimage_height: 480\ncamera_matrix: [1,0,1,0,.Inf,1,0,0,1]\n",
                  "camera_matrix: values must be finite"},
        BadCamera{"a: &x [1,1,1,1,1,1,1,1]\nb: &y [*x,*x,*x,*x,*x,*x,*x,*x]\nc: &z [*y,*y,*y,*y,*y,*y,*y,*y]\n"
                  "d: &w [*z,*z,*z,*z,*z,*z,*z,*z]\ne: &v [*w,*w,*w,*w,*w,*w,*w,*w]\nf: [*v,*v,*v,*v,*v,*v,*v,*v]\n",
                  "too large for a camera file"},
        BadCamera{"image_width: 640\n[1, 2]: 3\n", "a map's key must be a name"}));

// Found by fuzz_camera: OpenCV's YAML parser throws a non-cv::Exception that
// used to escape ParseCamera (std::terminate). Repro in tests/fuzz/corpus/camera/.
TEST(CameraFile, FuzzRegressionMalformedYamlIsAnError) {
  const std::string text =
      "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   "
      "cols: 3\n   dt: d\n   :adta %YAML:1.0\n-[ 90--\nimage_width: 640\n0., 0., 320i.";
  auto cam = ParseCamera(text, "fuzz.yaml", false);
  ASSERT_FALSE(cam.ok());
  EXPECT_THAT(cam.status().message(), HasSubstr("fuzz.yaml: "));  // Refused, with the file named.
}

// Found by fuzz_camera: inputs on which OpenCV 4.6's YAML parser never returns.
// Repros in tests/fuzz/corpus/camera/regression_hang_*.yaml.
TEST(CameraFile, FuzzRegressionInputsThatHangOpenCvAreRefused) {
  auto a = ParseCamera("%YAML:1.0\n---%YAML:1.0\n--\n-\nimag", "a.yaml", false);
  ASSERT_FALSE(a.ok());
  EXPECT_THAT(a.status().message(), HasSubstr("directive after the first line"));
  auto b = ParseCamera(std::string("%Y\xff\xff-w: 3\n   dt: d\n", 18), "b.yaml", false);
  ASSERT_FALSE(b.ok());
  auto c = ParseCamera(std::string("image_width: 640\n\x01", 18), "c.yaml", false);
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(c.status().message(), HasSubstr("control character"));
}

TEST(CameraModel, ProjectionMatchesOpenCvWithDistortion) {
  auto cam = ParseCamera(kYaml, "cam.yaml", false);
  ASSERT_TRUE(cam.ok());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(u(rng), u(rng), 0.5 * u(rng));
  cv::Mat R(3, 3, CV_64F), rvec, tvec(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R.at<double>(i, j) = cam->cam_from_world_rotation(i, j);
    tvec.at<double>(i) = cam->cam_from_world_translation_m(i);
  }
  cv::Rodrigues(R, rvec);
  cv::Mat K = (cv::Mat_<double>(3, 3) << cam->fx_px, 0, cam->cx_px, 0, cam->fy_px, cam->cy_px, 0, 0, 1);
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, rvec, tvec, K, cam->distortion, ref);
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto px = cam->ImgFromWorld(Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z));
    ASSERT_TRUE(px);
    EXPECT_NEAR(px->x(), ref[i].x, 1e-9);
    EXPECT_NEAR(px->y(), ref[i].y, 1e-9);
    // Back-projection recovers the ray.
    const Eigen::Vector3d ray = cam->CamFromImg(*px);
    const Eigen::Vector3d pc = cam->CamFromWorld(Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z)).normalized();
    EXPECT_LT((ray - pc).norm(), 1e-10);
  }
}

TEST(CameraModel, BehindTheCameraDoesNotProject) {
  CameraModel cam = PaperCamera();
  EXPECT_FALSE(cam.ImgFromCam(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(cam.Validate().ok());
}

}  // namespace
}  // namespace gaitlift::camera
