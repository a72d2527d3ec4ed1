// The calibration files people have besides OpenCV's: Pose2Sim / Sports2D /
// anipose / FreeMoCap Calib.toml and Qualisys .qca.txt (as Pose2Sim reads it).
// Both describe a Z-up world; gaitlift's is Y-up with the floor at y = 0.
#include "calib_formats.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <pugixml.hpp>
#include <sstream>
#include <toml.hpp>

#include "gaitlift/core/text.h"

namespace gaitlift::camera {
namespace {

// p_yup = kYUpFromZUp p_zup: x stays, z (up) becomes y, y becomes -z.
const Eigen::Matrix3d kYUpFromZUp = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, 1, 0, -1, 0).finished();

// The numbers of a TOML array, nested arrays flattened.
StatusOr<std::vector<double>> Numbers(const toml::value& v, const std::string& field, size_t expected) {
  std::vector<double> out;
  std::function<Status(const toml::value&)> walk = [&](const toml::value& x) -> Status {
    if (x.is_array()) {
      for (const toml::value& e : x.as_array()) GAITLIFT_RETURN_IF_ERROR(walk(e));
      return Status::Ok();
    }
    if (x.is_floating()) out.push_back(x.as_floating());
    else if (x.is_integer()) out.push_back(static_cast<double>(x.as_integer()));
    else return InvalidArgument(field + ": expected numbers");
    return Status::Ok();
  };
  GAITLIFT_RETURN_IF_ERROR(walk(v));
  if (expected && out.size() != expected) {
    return InvalidArgument(field + ": has " + std::to_string(out.size()) + " values, expected " + std::to_string(expected));
  }
  for (double d : out) {
    if (!std::isfinite(d)) return InvalidArgument(field + ": values must be finite");
  }
  return out;
}

Eigen::Matrix3d Rodrigues(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  return angle < 1e-300 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
}

// The tables of a Calib.toml in the order the file writes them (toml11's
// tables do not keep it): "[name]" header lines.
std::vector<std::string> TableOrder(const std::string& text) {
  std::vector<std::string> names;
  for (std::string_view line : SplitLines(text)) {
    const std::string_view t = Trim(line);
    if (t.size() > 2 && t.front() == '[' && t[1] != '[') {
      const size_t close = t.find(']');
      if (close != std::string_view::npos) names.emplace_back(Trim(t.substr(1, close - 1)));
    }
  }
  return names;
}

}  // namespace

void TurnZUpWorldToYUp(CameraModel* cam) {
  // x_cam = R p_zup + t = R A' p_yup + t.
  cam->cam_from_world_rotation = cam->cam_from_world_rotation * kYUpFromZUp.transpose();
}

StatusOr<CameraModel> ParseCalibToml(const std::string& text, const std::string& name, const std::string& camera_name,
                                     CameraFileInfo* info) {
  toml::value root;
  try {
    std::istringstream in(text);
    root = toml::parse(in, name);
  } catch (const std::exception& e) {
    std::string what = e.what();
    const size_t eol = what.find('\n');
    return InvalidArgument(name + ": not valid TOML: " + what.substr(0, eol));
  }
  if (!root.is_table()) return InvalidArgument(name + ": expected TOML tables of cameras ([cam_01], ...)");
  std::vector<std::string> cameras;
  for (const std::string& t : TableOrder(text)) {
    if (root.contains(t) && root.at(t).is_table() && root.at(t).contains("matrix")) cameras.push_back(t);
  }
  if (cameras.empty()) {
    return InvalidArgument(name + ": no camera table; expected sections like [cam_01] with size, matrix, distortions, "
                           "rotation and translation (Pose2Sim / Sports2D / anipose Calib.toml)");
  }
  std::string chosen;
  if (camera_name.empty()) {
    chosen = cameras.front();
  } else {
    for (const std::string& c : cameras) {
      const toml::value& t = root.at(c);
      const bool named = t.contains("name") && t.at("name").is_string() && t.at("name").as_string().str == camera_name;
      if (c == camera_name || named) chosen = c;
    }
    if (chosen.empty()) {
      std::string all;
      for (const std::string& c : cameras) all += (all.empty() ? "" : ", ") + c;
      return InvalidArgument("--camera-name " + camera_name + ": " + name + " has no such camera (it has " + all + ")");
    }
  }
  const toml::value& t = root.at(chosen);
  const std::string where = name + ": [" + chosen + "]";
  auto field = [&](const char* f) -> const toml::value* { return t.contains(f) ? &t.at(f) : nullptr; };
  CameraModel cam;
  const toml::value* size = field("size");
  if (!size) return InvalidArgument(where + ": size: missing; expected [width, height] in pixels");
  GAITLIFT_ASSIGN_OR_RETURN(std::vector<double> wh, Numbers(*size, where + ": size", 2));
  if (!(wh[0] >= 1 && wh[1] >= 1 && wh[0] <= 1e6 && wh[1] <= 1e6)) {
    return InvalidArgument(where + ": size: expected [width, height], whole pixels > 0");
  }
  cam.image_width_px = static_cast<int>(std::lround(wh[0]));
  cam.image_height_px = static_cast<int>(std::lround(wh[1]));
  GAITLIFT_ASSIGN_OR_RETURN(std::vector<double> K, Numbers(t.at("matrix"), where + ": matrix", 9));
  if (K[1] != 0.0 || K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    return InvalidArgument(where + ": matrix: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  }
  cam.fx_px = K[0];
  cam.cx_px = K[2];
  cam.fy_px = K[4];
  cam.cy_px = K[5];
  if (const toml::value* d = field("distortions")) {
    GAITLIFT_ASSIGN_OR_RETURN(cam.distortion, Numbers(*d, where + ": distortions", 0));
    if (std::all_of(cam.distortion.begin(), cam.distortion.end(), [](double v) { return v == 0.0; })) cam.distortion.clear();
  }
  if (const toml::value* fish = field("fisheye"); fish && fish->is_boolean() && fish->as_boolean()) {
    return InvalidArgument(where + ": fisheye = true: fisheye lenses are not supported; calibrate with the pinhole model");
  }
  const toml::value* r = field("rotation");
  const toml::value* tr = field("translation");
  if ((r == nullptr) != (tr == nullptr)) {
    return InvalidArgument(where + ": " + (r ? "translation" : "rotation") + ": missing; extrinsics need both");
  }
  if (r) {
    GAITLIFT_ASSIGN_OR_RETURN(std::vector<double> rv, Numbers(*r, where + ": rotation", 0));
    if (rv.size() == 3) {
      cam.cam_from_world_rotation = Rodrigues(Eigen::Vector3d(rv[0], rv[1], rv[2]));
    } else if (rv.size() == 9) {
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) cam.cam_from_world_rotation(i, j) = rv[3 * i + j];
    } else {
      return InvalidArgument(where + ": rotation: expected a Rodrigues vector (3 values) or a 3x3 matrix");
    }
    GAITLIFT_ASSIGN_OR_RETURN(std::vector<double> tv, Numbers(*tr, where + ": translation", 3));
    cam.cam_from_world_translation_m = Eigen::Vector3d(tv[0], tv[1], tv[2]);
    cam.has_extrinsics = true;
    TurnZUpWorldToYUp(&cam);
  }
  GAITLIFT_RETURN_IF_ERROR(cam.Validate().WithPrefix(where));
  if (info) {
    info->format = "Calib.toml";
    info->camera = chosen;
    info->cameras = cameras;
  }
  return cam;
}

StatusOr<CameraModel> ParseQca(const std::string& text, const std::string& name, const std::string& camera_name,
                               CameraFileInfo* info) {
  pugi::xml_document doc;
  const pugi::xml_parse_result ok = doc.load_buffer(text.data(), text.size());
  if (!ok) return InvalidArgument(name + ": not valid XML (" + std::string(ok.description()) + ", byte " +
                                  std::to_string(ok.offset) + "); expected a Qualisys .qca.txt calibration");
  const pugi::xml_node cameras = doc.child("calibration").child("cameras");
  if (!cameras) return InvalidArgument(name + ": no <calibration><cameras>; expected a Qualisys .qca.txt calibration");
  // Video cameras, in natural order of their serials (as Pose2Sim takes them).
  std::vector<pugi::xml_node> video;
  for (pugi::xml_node c : cameras.children("camera")) {
    const std::string model = c.attribute("model").as_string();
    if (model == "Miqus Video" || model == "Miqus Video UnderWater" || model == "none") video.push_back(c);
  }
  auto natural = [](const std::string& a, const std::string& b) {
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
      if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
        size_t ie = i, je = j;
        while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
        while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
        const long long x = std::stoll(a.substr(i, ie - i)), y = std::stoll(b.substr(j, je - j));
        if (x != y) return x < y;
        i = ie;
        j = je;
      } else {
        const char x = static_cast<char>(std::tolower(static_cast<unsigned char>(a[i])));
        const char y = static_cast<char>(std::tolower(static_cast<unsigned char>(b[j])));
        if (x != y) return x < y;
        ++i;
        ++j;
      }
    }
    return a.size() - i < b.size() - j;
  };
  std::stable_sort(video.begin(), video.end(), [&](const pugi::xml_node& x, const pugi::xml_node& y) {
    return natural(x.attribute("serial").as_string(), y.attribute("serial").as_string());
  });
  if (video.empty()) return InvalidArgument(name + ": no video camera (model 'Miqus Video' or 'none') in the calibration");
  std::vector<std::string> serials;
  for (const pugi::xml_node& c : video) serials.push_back(c.attribute("serial").as_string());
  pugi::xml_node cam_node = video.front();
  if (!camera_name.empty()) {
    cam_node = pugi::xml_node();
    for (const pugi::xml_node& c : video) {
      if (camera_name == c.attribute("serial").as_string()) cam_node = c;
    }
    if (!cam_node) {
      std::string all;
      for (const std::string& s : serials) all += (all.empty() ? "" : ", ") + s;
      return InvalidArgument("--camera-name " + camera_name + ": " + name + " has no such camera (it has " + all + ")");
    }
  }
  const std::string serial = cam_node.attribute("serial").as_string();
  const std::string where = name + ": camera " + serial;
  auto attr = [&](const pugi::xml_node& n, const char* a, double* v) -> Status {
    const pugi::xml_attribute at = n.attribute(a);
    const std::optional<double> d = ParseDouble(at.as_string());
    if (!at || !d || !std::isfinite(*d)) {
      return InvalidArgument(where + ": <" + std::string(n.name()) + " " + a + ">: missing or not a number");
    }
    *v = *d;
    return Status::Ok();
  };
  const pugi::xml_node fov = cam_node.child("fov_video");
  const pugi::xml_node intr = cam_node.child("intrinsic");
  const pugi::xml_node tf = cam_node.child("transform");
  if (!fov || !intr || !tf) return InvalidArgument(where + ": needs <fov_video>, <intrinsic> and <transform>");
  double left = 0, right = 0, top = 0, bottom = 0;
  GAITLIFT_RETURN_IF_ERROR(attr(fov, "left", &left));
  GAITLIFT_RETURN_IF_ERROR(attr(fov, "right", &right));
  GAITLIFT_RETURN_IF_ERROR(attr(fov, "top", &top));
  GAITLIFT_RETURN_IF_ERROR(attr(fov, "bottom", &bottom));
  CameraModel cam;
  cam.image_width_px = static_cast<int>(std::lround(right - left + 1));
  cam.image_height_px = static_cast<int>(std::lround(bottom - top + 1));
  // Intrinsics in 1/64 pixel (Qualisys's sub-pixel units), as Pose2Sim reads them.
  double fu = 0, fv = 0, cu = 0, cv = 0, k1 = 0, k2 = 0, p1 = 0, p2 = 0;
  GAITLIFT_RETURN_IF_ERROR(attr(intr, "focalLengthU", &fu));
  GAITLIFT_RETURN_IF_ERROR(attr(intr, "focalLengthV", &fv));
  GAITLIFT_RETURN_IF_ERROR(attr(intr, "centerPointU", &cu));
  GAITLIFT_RETURN_IF_ERROR(attr(intr, "centerPointV", &cv));
  GAITLIFT_RETURN_IF_ERROR(attr(intr, "radialDistortion1", &k1));
  GAITLIFT_RETURN_IF_ERROR(attr(intr, "radialDistortion2", &k2));
  GAITLIFT_RETURN_IF_ERROR(attr(intr, "tangentalDistortion1", &p1));
  GAITLIFT_RETURN_IF_ERROR(attr(intr, "tangentalDistortion2", &p2));
  cam.fx_px = fu / 64;
  cam.fy_px = fv / 64;
  cam.cx_px = cu / 64 - left;
  cam.cy_px = cv / 64 - top;
  cam.distortion = {k1 / 64, k2 / 64, p1 / 64, p2 / 64};
  if (std::all_of(cam.distortion.begin(), cam.distortion.end(), [](double v) { return v == 0.0; })) cam.distortion.clear();
  // The transform is the camera's pose: its centre in the world
  // (millimetres), and r11..r33, row by row, the world-to-camera rotation of
  // a Qualisys camera, which looks along -z with y up; OpenCV's looks along
  // +z with y down (a half turn about x). As Pose2Sim's calibration reads it.
  Eigen::Matrix3d rotation;
  Eigen::Vector3d centre_mm;
  const char* r_names[9] = {"r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"};
  for (int k = 0; k < 9; ++k) GAITLIFT_RETURN_IF_ERROR(attr(tf, r_names[k], &rotation(k / 3, k % 3)));
  GAITLIFT_RETURN_IF_ERROR(attr(tf, "x", &centre_mm.x()));
  GAITLIFT_RETURN_IF_ERROR(attr(tf, "y", &centre_mm.y()));
  GAITLIFT_RETURN_IF_ERROR(attr(tf, "z", &centre_mm.z()));
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  cam.cam_from_world_rotation = flip * rotation;
  cam.cam_from_world_translation_m = -cam.cam_from_world_rotation * (centre_mm / 1000.0);
  cam.has_extrinsics = true;
  TurnZUpWorldToYUp(&cam);
  GAITLIFT_RETURN_IF_ERROR(cam.Validate().WithPrefix(where));
  if (info) {
    info->format = "Qualisys .qca.txt";
    info->camera = serial;
    info->cameras = serials;
  }
  return cam;
}

}  // namespace gaitlift::camera
