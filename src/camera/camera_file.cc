// Camera files through OpenCV's FileStorage (YAML and JSON as OpenCV's
// calibration writes them), plus the paper's Tsai parameters.
#include <Eigen/Dense>
#include <cmath>
#include <opencv2/core.hpp>
#include <nlohmann/json.hpp>

#include "gaitlift/camera/camera_model.h"
#include "calib_formats.h"
#include "gaitlift/core/text.h"

namespace gaitlift::camera {
namespace {

// Reads a node's numbers: an opencv-matrix map (its `data`), a sequence
// (nested sequences flattened) or a single number. Sets rows/cols when known.
Status ReadNumbers(const cv::FileNode& node, const std::string& field, std::vector<double>* out, int* rows,
                   int* cols) {
  out->clear();
  *rows = *cols = -1;
  std::function<Status(const cv::FileNode&)> walk = [&](const cv::FileNode& n) -> Status {
    if (n.isSeq()) {
      for (auto it = n.begin(); it != n.end(); ++it) GAITLIFT_RETURN_IF_ERROR(walk(*it));
      return Status::Ok();
    }
    if (n.isInt() || n.isReal()) {
      out->push_back(static_cast<double>(n.real()));
      return Status::Ok();
    }
    return InvalidArgument(field + ": expected numbers, found " + (n.isString() ? "text '" + n.string() + "'" : "another kind of value"));
  };
  if (node.isMap()) {
    const cv::FileNode data = node["data"];
    if (data.empty()) return InvalidArgument(field + ": a matrix needs rows, cols and data");
    if (!node["rows"].empty()) *rows = static_cast<int>(node["rows"]);
    if (!node["cols"].empty()) *cols = static_cast<int>(node["cols"]);
    GAITLIFT_RETURN_IF_ERROR(walk(data));
    if (*rows >= 0 && *cols >= 0 && static_cast<size_t>(*rows) * static_cast<size_t>(*cols) != out->size()) {
      return InvalidArgument(field + ": rows x cols = " + std::to_string(*rows) + "x" + std::to_string(*cols) +
                             " but data has " + std::to_string(out->size()) + " values");
    }
    return Status::Ok();
  }
  return walk(node);
}

StatusOr<std::vector<double>> Numbers(const cv::FileNode& node, const std::string& field, size_t expected) {
  std::vector<double> v;
  int rows = 0, cols = 0;
  GAITLIFT_RETURN_IF_ERROR(ReadNumbers(node, field, &v, &rows, &cols));
  if (expected && v.size() != expected) {
    return InvalidArgument(field + ": has " + std::to_string(v.size()) + " values, expected " +
                           std::to_string(expected));
  }
  for (double d : v) {
    if (!std::isfinite(d)) return InvalidArgument(field + ": values must be finite");
  }
  return v;
}

StatusOr<double> Scalar(const cv::FileNode& root, const std::string& field) {
  const cv::FileNode n = root[field];
  if (n.empty()) return InvalidArgument(field + ": missing");
  if (!(n.isInt() || n.isReal())) return InvalidArgument(field + ": expected a number");
  const double v = n.real();
  if (!std::isfinite(v)) return InvalidArgument(field + ": must be finite");
  return v;
}

StatusOr<int> ImageSize(const cv::FileNode& root, const std::string& field) {
  GAITLIFT_ASSIGN_OR_RETURN(double v, Scalar(root, field));
  if (v <= 0 || v > 1e6 || v != std::floor(v)) {
    return InvalidArgument(field + ": expected a whole number of pixels > 0, got " + FormatDouble(v));
  }
  return static_cast<int>(v);
}

cv::FileNode FirstOf(const cv::FileNode& root, std::initializer_list<const char*> names, std::string* which) {
  for (const char* n : names) {
    cv::FileNode node = root[n];
    if (!node.empty()) {
      *which = n;
      return node;
    }
  }
  return cv::FileNode();
}

Status ReadExtrinsics(const cv::FileNode& root, CameraModel* cam) {
  std::string rname, tname;
  const cv::FileNode rnode = FirstOf(root, {"rotation_matrix", "R", "rvec"}, &rname);
  const cv::FileNode tnode = FirstOf(root, {"translation", "tvec", "T"}, &tname);
  if (rnode.empty() && tnode.empty()) return Status::Ok();
  if (rnode.empty() || tnode.empty()) {
    return InvalidArgument(std::string(rnode.empty() ? "rotation_matrix" : "translation") +
                           ": missing; extrinsics need both a rotation (rotation_matrix or rvec) and a translation "
                           "(translation or tvec, metres)");
  }
  if (rname == "rvec") {
    GAITLIFT_ASSIGN_OR_RETURN(std::vector<double> r, Numbers(rnode, rname, 3));
    // Rodrigues's formula: the vector's direction is the axis, its length the angle (as cv::Rodrigues;
    // done here so that reading a camera does not load OpenCV's calib3d and the libraries it pulls in).
    const Eigen::Vector3d rv(r[0], r[1], r[2]);
    const double angle = rv.norm();
    cam->cam_from_world_rotation = angle < 1e-300 ? Eigen::Matrix3d::Identity()
                                                  : Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix();
  } else {
    GAITLIFT_ASSIGN_OR_RETURN(std::vector<double> r, Numbers(rnode, rname, 9));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) cam->cam_from_world_rotation(i, j) = r[3 * i + j];
  }
  GAITLIFT_ASSIGN_OR_RETURN(std::vector<double> t, Numbers(tnode, tname, 3));
  cam->cam_from_world_translation_m = Eigen::Vector3d(t[0], t[1], t[2]);
  cam->has_extrinsics = true;
  return Status::Ok();
}

StatusOr<CameraModel> FromNodes(const cv::FileNode& root) {
  CameraModel cam;
  const bool tsai = !root["f_mm"].empty() || !root["dx_mm"].empty();
  GAITLIFT_ASSIGN_OR_RETURN(cam.image_width_px, ImageSize(root, "image_width"));
  GAITLIFT_ASSIGN_OR_RETURN(cam.image_height_px, ImageSize(root, "image_height"));
  if (tsai) {
    GAITLIFT_ASSIGN_OR_RETURN(double f, Scalar(root, "f_mm"));
    GAITLIFT_ASSIGN_OR_RETURN(double dx, Scalar(root, "dx_mm"));
    GAITLIFT_ASSIGN_OR_RETURN(double dy, Scalar(root, "dy_mm"));
    GAITLIFT_ASSIGN_OR_RETURN(cam.cx_px, Scalar(root, "u0_px"));
    GAITLIFT_ASSIGN_OR_RETURN(cam.cy_px, Scalar(root, "v0_px"));
    double sx = 1.0;
    if (!root["sx"].empty()) {
      GAITLIFT_ASSIGN_OR_RETURN(sx, Scalar(root, "sx"));
    }
    if (f <= 0) return InvalidArgument("f_mm: focal length must be > 0 mm");
    if (dx <= 0 || dy <= 0) return InvalidArgument(std::string(dx <= 0 ? "dx_mm" : "dy_mm") + ": pixel pitch must be > 0 mm/px");
    if (sx <= 0) return InvalidArgument("sx: scale factor must be > 0");
    cam.fx_px = sx * f / dx;
    cam.fy_px = f / dy;
  } else {
    const cv::FileNode k = root["camera_matrix"];
    if (k.empty()) {
      return InvalidArgument("camera_matrix: missing; expected a 3x3 matrix (or the Tsai fields f_mm, dx_mm, dy_mm, u0_px, v0_px)");
    }
    GAITLIFT_ASSIGN_OR_RETURN(std::vector<double> K, Numbers(k, "camera_matrix", 9));
    if (K[1] != 0.0 || K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
      return InvalidArgument("camera_matrix: expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
    }
    cam.fx_px = K[0];
    cam.cx_px = K[2];
    cam.fy_px = K[4];
    cam.cy_px = K[5];
    std::string dname;
    const cv::FileNode d = FirstOf(root, {"distortion_coefficients", "dist_coeffs", "distortion"}, &dname);
    if (!d.empty()) {
      GAITLIFT_ASSIGN_OR_RETURN(cam.distortion, Numbers(d, "distortion_coefficients", 0));
      bool all_zero = true;
      for (double v : cam.distortion) all_zero = all_zero && v == 0.0;
      const size_t n = cam.distortion.size();
      if (!(n == 4 || n == 5 || n == 8 || n == 12 || n == 14)) {
        return InvalidArgument("distortion_coefficients: has " + std::to_string(n) +
                               " values; expected 4, 5, 8, 12 or 14 (OpenCV order k1 k2 p1 p2 k3 ...)");
      }
      if (all_zero) cam.distortion.clear();
    }
  }
  GAITLIFT_RETURN_IF_ERROR(ReadExtrinsics(root, &cam));
  GAITLIFT_RETURN_IF_ERROR(cam.Validate());
  return cam;
}

}  // namespace

StatusOr<CameraModel> ParseCamera(const std::string& text, const std::string& name, bool json) {
  if (Trim(text).empty()) return InvalidArgument(name + ": file is empty; expected OpenCV YAML or JSON camera parameters");
  std::string body = HasUtf8Bom(text) ? text.substr(3) : text;
  // OpenCV 4.6's YAML parser loops forever on some malformed input (found by
  // fuzz_camera: a '%' directive after the first line, binary bytes); refuse those first.
  for (size_t i = 0; i < body.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(body[i]);
    if ((c < 0x20 && c != '\n' && c != '\r' && c != '\t') || c == 0x7f) {
      return InvalidArgument(name + ": byte " + std::to_string(i) + " is a control character; expected a text file (OpenCV " +
                             (json ? "JSON" : "YAML") + ")");
    }
    if (c == '%' && i > 0 && (body[i - 1] == '\n' || body[i - 1] == '\r' || body[i - 1] == '-')) {
      return InvalidArgument(name + ": a '%' directive after the first line; expected one %YAML:1.0 header at the top");
    }
  }
  // OpenCV's JSON parser can also loop forever on malformed text: only valid JSON reaches it.
  if (json && !nlohmann::json::accept(body)) {
    return InvalidArgument(name + ": not valid OpenCV JSON: the text is not JSON (check braces, commas and quotes)");
  }
  if (!json && body.rfind("%YAML", 0) != 0) {
    if (body.find('%') == 0) return InvalidArgument(name + ": line 1: expected the header %YAML:1.0");
    body = "%YAML:1.0\n" + body;
  }
  if (!json) {
    // One header, "%YAML:1.x" or "%YAML 1.x", alone on the first line.
    const size_t eol = body.find_first_of("\r\n");
    const std::string_view head = Trim(std::string_view(body).substr(0, eol));
    const bool header_ok = head.size() >= 9 && (head[5] == ':' || head[5] == ' ') && head.substr(6, 2) == "1." &&
                           head.substr(8).find_first_not_of("0123456789") == std::string_view::npos;
    if (!header_ok) return InvalidArgument(name + ": line 1: '" + std::string(head) + "' is not a %YAML:1.0 header");
    if (body.find("%YAML", 1) != std::string::npos) {
      return InvalidArgument(name + ": a second %YAML header; expected one, on the first line");
    }
  }
  try {
    cv::FileStorage fs(body, cv::FileStorage::READ | cv::FileStorage::MEMORY |
                                 (json ? cv::FileStorage::FORMAT_JSON : cv::FileStorage::FORMAT_YAML));
    if (!fs.isOpened()) return InvalidArgument(name + ": not readable as OpenCV " + (json ? "JSON" : "YAML"));
    const cv::FileNode root = fs.root();
    if (!root.isMap()) return InvalidArgument(name + ": expected a map of camera fields at the top level");
    auto cam = FromNodes(root);
    if (!cam.ok()) return cam.status().WithPrefix(name);
    return cam;
  } catch (const cv::Exception& e) {
    std::string what = e.err.empty() ? e.what() : e.err;
    return InvalidArgument(name + ": not valid OpenCV " + std::string(json ? "JSON" : "YAML") + ": " + what);
  } catch (const std::exception& e) {
    // OpenCV's parsers also throw standard exceptions on some malformed input (found by fuzzing).
    return InvalidArgument(name + ": not valid OpenCV " + std::string(json ? "JSON" : "YAML") + ": " + e.what());
  } catch (...) {
    return InvalidArgument(name + ": not valid OpenCV " + std::string(json ? "JSON" : "YAML"));
  }
}

StatusOr<CameraModel> ReadCameraFile(const std::string& path, const std::string& camera_name, CameraFileInfo* info) {
  GAITLIFT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path, 16u << 20));
  if (HasUtf8Bom(text)) text = text.substr(3);
  const std::string lower = ToLower(path);
  const std::string_view t = Trim(std::string_view(text));
  // The form from the name, else from the text.
  const bool qca = EndsWith(lower, ".qca.txt") || EndsWith(lower, ".qca") ||
                   (t.rfind("<?xml", 0) == 0 && t.find("<calibration") != std::string_view::npos);
  const bool toml = EndsWith(lower, ".toml") || (!qca && !t.empty() && t.front() == '[');
  if (qca) return ParseQca(text, path, camera_name, info);
  if (toml) return ParseCalibToml(text, path, camera_name, info);
  bool json = EndsWith(lower, ".json");
  const bool yaml = EndsWith(lower, ".yaml") || EndsWith(lower, ".yml") || t.rfind("%YAML", 0) == 0;
  if (!json && !yaml) json = !t.empty() && t.front() == '{';
  if (!camera_name.empty()) {
    return InvalidArgument("--camera-name " + camera_name + ": " + path + " is an OpenCV camera file, which holds one camera");
  }
  auto cam = ParseCamera(text, path, json);
  if (!cam.ok() && !json && !yaml) {
    // Neither named nor shaped as a known form: say which are accepted.
    const std::string first(Trim(t.substr(0, std::min<size_t>(t.find_first_of("\r\n"), 40))));
    return InvalidArgument(path + ": not a camera file gaitlift reads (found '" + first + "'); accepted: OpenCV YAML or "
                           "JSON (image_width, image_height, camera_matrix, distortion_coefficients[, rotation_matrix|rvec, "
                           "translation|tvec]), a Pose2Sim / Sports2D / anipose / FreeMoCap Calib.toml ([cam_XX] with size, "
                           "matrix, distortions, rotation, translation), a Qualisys .qca.txt, or 'paper'");
  }
  if (cam.ok() && info) {
    info->format = json ? "OpenCV JSON" : "OpenCV YAML";
    info->camera.clear();
    info->cameras.clear();
  }
  return cam;
}

StatusOr<std::string> FormatCameraYaml(const CameraModel& cam, const std::string& comment) {
  GAITLIFT_RETURN_IF_ERROR(cam.Validate());
  try {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!comment.empty()) fs.writeComment(comment);
    fs << "image_width" << cam.image_width_px << "image_height" << cam.image_height_px;
    cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1);
    fs << "camera_matrix" << K;
    std::vector<double> d = cam.distortion;
    if (d.empty()) d.assign(5, 0.0);
    fs << "distortion_coefficients" << cv::Mat(1, static_cast<int>(d.size()), CV_64F, d.data()).clone();
    if (cam.has_extrinsics) {
      cv::Mat R(3, 3, CV_64F), t(3, 1, CV_64F);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) R.at<double>(i, j) = cam.cam_from_world_rotation(i, j);
        t.at<double>(i) = cam.cam_from_world_translation_m(i);
      }
      fs << "rotation_matrix" << R << "translation" << t;
    }
    return fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    return Internal(std::string("writing camera YAML: ") + e.what());
  }
}

}  // namespace gaitlift::camera
