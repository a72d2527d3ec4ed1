// Camera files: YAML as OpenCV's FileStorage writes it (read with libyaml),
// JSON (nlohmann), plus the paper's Tsai parameters. Not through OpenCV
// itself: its core and what it brings (TBB, GLX and X11, LAPACK: fifteen
// shared libraries) cost every start of the binary ~3 ms, a few per cent of
// a short clip's whole reconstruct. The files stay OpenCV's: what
// FormatCameraYaml writes, cv::FileStorage reads, and the other way round
// (tests/unit/camera/camera_model_test.cc).
#include <yaml.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "calib_formats.h"
#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/text.h"

namespace gaitlift::camera {
namespace {

// A parsed YAML or JSON document, as FromNodes reads it.
struct Node;
const Node& MissingNode();

struct Node {
  enum class Kind { kMissing, kScalar, kSequence, kMap };
  Kind kind = Kind::kMissing;
  std::string text;                                  // A scalar's.
  bool numeric = false;                              // A scalar that is a number (a quoted YAML one is text)...
  double value = 0.0;                                // ... this one.
  std::vector<Node> items;                           // A sequence's.
  std::vector<std::string> keys;                     // A map's, in order ...
  std::vector<Node> values;                          // ... and their values (a pair would need Node complete here).

  bool empty() const { return kind == Kind::kMissing; }
  bool isMap() const { return kind == Kind::kMap; }
  bool isSeq() const { return kind == Kind::kSequence; }
  bool isString() const { return kind == Kind::kScalar && !numeric; }
  // The first field named `key`, or a missing node.
  const Node& operator[](std::string_view key) const {
    for (size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] == key) return values[i];
    }
    return MissingNode();
  }
};

const Node& MissingNode() {
  static const Node kMissing;
  return kMissing;
}

// A plain YAML scalar that reads as a number, YAML 1.1's .inf and .nan (as
// OpenCV writes them) included.
bool YamlNumber(std::string_view t, double* v) {
  const std::string lower = ToLower(std::string(t));
  if (lower == ".inf" || lower == "+.inf" || lower == "-.inf") {
    *v = lower.front() == '-' ? -INFINITY : INFINITY;
    return true;
  }
  if (lower == ".nan") {
    *v = NAN;
    return true;
  }
  const std::optional<double> d = ParseDouble(t);
  if (d) *v = *d;
  return d.has_value();
}

// Nodes at most this deep and this many (aliases repeat theirs): a camera
// file has a few dozen.
constexpr int kMaxDepth = 32;
constexpr size_t kMaxNodes = 100000;

Status FromYamlNode(yaml_document_t* doc, const yaml_node_t* y, int depth, size_t* count, Node* out) {
  if (depth > kMaxDepth || ++*count > kMaxNodes) {
    return InvalidArgument("nested too deeply or too large for a camera file");
  }
  switch (y->type) {
    case YAML_SCALAR_NODE:
      out->kind = Node::Kind::kScalar;
      out->text.assign(reinterpret_cast<const char*>(y->data.scalar.value), y->data.scalar.length);
      out->numeric = y->data.scalar.style == YAML_PLAIN_SCALAR_STYLE && YamlNumber(out->text, &out->value);
      return Status::Ok();
    case YAML_SEQUENCE_NODE:
      out->kind = Node::Kind::kSequence;
      for (const yaml_node_item_t* i = y->data.sequence.items.start; i < y->data.sequence.items.top; ++i) {
        const yaml_node_t* item = yaml_document_get_node(doc, *i);
        if (item == nullptr) return InvalidArgument("a broken sequence");
        out->items.emplace_back();
        GAITLIFT_RETURN_IF_ERROR(FromYamlNode(doc, item, depth + 1, count, &out->items.back()));
      }
      return Status::Ok();
    case YAML_MAPPING_NODE:
      out->kind = Node::Kind::kMap;
      for (const yaml_node_pair_t* p = y->data.mapping.pairs.start; p < y->data.mapping.pairs.top; ++p) {
        const yaml_node_t* key = yaml_document_get_node(doc, p->key);
        const yaml_node_t* value = yaml_document_get_node(doc, p->value);
        if (key == nullptr || value == nullptr) return InvalidArgument("a broken map");
        if (key->type != YAML_SCALAR_NODE) {
          return InvalidArgument("line " + std::to_string(key->start_mark.line + 1) + ": a map's key must be a name");
        }
        out->keys.emplace_back(reinterpret_cast<const char*>(key->data.scalar.value), key->data.scalar.length);
        out->values.emplace_back();
        GAITLIFT_RETURN_IF_ERROR(FromYamlNode(doc, value, depth + 1, count, &out->values.back()));
      }
      return Status::Ok();
    default:
      return InvalidArgument("an empty node");
  }
}

// The document's root (missing when it holds none).
StatusOr<Node> ParseYaml(const std::string& text) {
  yaml_parser_t parser;
  if (!yaml_parser_initialize(&parser)) return Internal("libyaml: out of memory");
  yaml_parser_set_input_string(&parser, reinterpret_cast<const unsigned char*>(text.data()), text.size());
  yaml_document_t doc;
  if (!yaml_parser_load(&parser, &doc)) {
    std::string why = "line " + std::to_string(parser.problem_mark.line + 1) + ", column " +
                      std::to_string(parser.problem_mark.column + 1) + ": " +
                      (parser.problem ? parser.problem : "malformed");
    if (parser.context) why += " " + std::string(parser.context);
    yaml_parser_delete(&parser);
    return InvalidArgument(why);
  }
  Node root;
  Status st = Status::Ok();
  size_t count = 0;
  if (const yaml_node_t* y = yaml_document_get_root_node(&doc)) st = FromYamlNode(&doc, y, 0, &count, &root);
  yaml_document_delete(&doc);
  yaml_parser_delete(&parser);
  if (!st.ok()) return st;
  return root;
}

Status FromJson(const nlohmann::json& j, int depth, Node* out) {
  if (depth > kMaxDepth) return InvalidArgument("nested too deeply for a camera file");
  if (j.is_object()) {
    out->kind = Node::Kind::kMap;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out->keys.push_back(it.key());
      out->values.emplace_back();
      GAITLIFT_RETURN_IF_ERROR(FromJson(it.value(), depth + 1, &out->values.back()));
    }
  } else if (j.is_array()) {
    out->kind = Node::Kind::kSequence;
    for (const auto& v : j) {
      out->items.emplace_back();
      GAITLIFT_RETURN_IF_ERROR(FromJson(v, depth + 1, &out->items.back()));
    }
  } else {
    out->kind = Node::Kind::kScalar;
    out->numeric = j.is_number();
    if (out->numeric) out->value = j.get<double>();
    out->text = j.is_string() ? j.get<std::string>() : j.dump();
  }
  return Status::Ok();
}

// Reads a node's numbers: an opencv-matrix map (its `data`), a sequence
// (nested sequences flattened) or a single number. Sets rows/cols when known.
Status ReadNumbers(const Node& node, const std::string& field, std::vector<double>* out, int* rows, int* cols) {
  out->clear();
  *rows = *cols = -1;
  std::function<Status(const Node&)> walk = [&](const Node& n) -> Status {
    if (n.isSeq()) {
      for (const Node& item : n.items) GAITLIFT_RETURN_IF_ERROR(walk(item));
      return Status::Ok();
    }
    if (n.numeric) {
      out->push_back(n.value);
      return Status::Ok();
    }
    return InvalidArgument(field + ": expected numbers, found " +
                           (n.isString() ? "text '" + n.text + "'" : "another kind of value"));
  };
  if (node.isMap()) {
    const Node& data = node["data"];
    if (data.empty()) return InvalidArgument(field + ": a matrix needs rows, cols and data");
    for (const auto& [key, dim] :
         {std::pair<const char*, int*>("rows", rows), std::pair<const char*, int*>("cols", cols)}) {
      const Node& d = node[key];
      if (d.empty()) continue;
      if (!d.numeric || !(d.value >= 0 && d.value <= 1e6) || d.value != std::floor(d.value)) {
        return InvalidArgument(field + ": " + key + " must be a whole number");
      }
      *dim = static_cast<int>(d.value);
    }
    GAITLIFT_RETURN_IF_ERROR(walk(data));
    if (*rows >= 0 && *cols >= 0 && static_cast<size_t>(*rows) * static_cast<size_t>(*cols) != out->size()) {
      return InvalidArgument(field + ": rows x cols = " + std::to_string(*rows) + "x" + std::to_string(*cols) +
                             " but data has " + std::to_string(out->size()) + " values");
    }
    return Status::Ok();
  }
  return walk(node);
}

StatusOr<std::vector<double>> Numbers(const Node& node, const std::string& field, size_t expected) {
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

StatusOr<double> Scalar(const Node& root, const std::string& field) {
  const Node& n = root[field];
  if (n.empty()) return InvalidArgument(field + ": missing");
  if (!n.numeric) return InvalidArgument(field + ": expected a number");
  const double v = n.value;
  if (!std::isfinite(v)) return InvalidArgument(field + ": must be finite");
  return v;
}

StatusOr<int> ImageSize(const Node& root, const std::string& field) {
  GAITLIFT_ASSIGN_OR_RETURN(double v, Scalar(root, field));
  if (v <= 0 || v > 1e6 || v != std::floor(v)) {
    return InvalidArgument(field + ": expected a whole number of pixels > 0, got " + FormatDouble(v));
  }
  return static_cast<int>(v);
}

const Node& FirstOf(const Node& root, std::initializer_list<const char*> names, std::string* which) {
  for (const char* n : names) {
    const Node& node = root[n];
    if (!node.empty()) {
      *which = n;
      return node;
    }
  }
  return MissingNode();
}

Status ReadExtrinsics(const Node& root, CameraModel* cam) {
  std::string rname, tname;
  const Node& rnode = FirstOf(root, {"rotation_matrix", "R", "rvec"}, &rname);
  const Node& tnode = FirstOf(root, {"translation", "tvec", "T"}, &tname);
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

StatusOr<CameraModel> FromNodes(const Node& root) {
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
    const Node& k = root["camera_matrix"];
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
    const Node& d = FirstOf(root, {"distortion_coefficients", "dist_coeffs", "distortion"}, &dname);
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
  // Refused before parsing, with a plain message (OpenCV 4.6's YAML parser,
  // the reader before libyaml, looped forever on these; found by fuzz_camera):
  // control characters, a '%' directive after the first line.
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
  Node root;
  if (json) {
    // Comments allowed: OpenCV's JSON writer puts them in.
    if (!nlohmann::json::accept(body, /*ignore_comments=*/true)) {
      return InvalidArgument(name + ": not valid OpenCV JSON: the text is not JSON (check braces, commas and quotes)");
    }
    const Status st =
        FromJson(nlohmann::json::parse(body, nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true), 0, &root);
    if (!st.ok()) return InvalidArgument(name + ": not valid OpenCV JSON: " + st.message());
  } else {
    if (body.rfind("%YAML", 0) == 0) {
      // One header, "%YAML:1.x" (OpenCV's) or "%YAML 1.x", alone on the first line.
      const size_t eol = body.find_first_of("\r\n");
      const std::string_view head = Trim(std::string_view(body).substr(0, eol));
      const bool header_ok = head.size() >= 9 && (head[5] == ':' || head[5] == ' ') && head.substr(6, 2) == "1." &&
                             head.substr(8).find_first_not_of("0123456789") == std::string_view::npos;
      if (!header_ok) return InvalidArgument(name + ": line 1: '" + std::string(head) + "' is not a %YAML:1.0 header");
      if (body.find("%YAML", 1) != std::string::npos) {
        return InvalidArgument(name + ": a second %YAML header; expected one, on the first line");
      }
      // libyaml reads YAML 1.1 and 1.2 and OpenCV's header is neither: it goes (the line stays, for line numbers).
      body.replace(0, eol == std::string::npos ? body.size() : eol, "");
    } else if (body.find('%') == 0) {
      return InvalidArgument(name + ": line 1: expected the header %YAML:1.0");
    }
    // OpenCV's reader takes "name:value" without the space YAML needs after the colon (hand-written files have it):
    // a line that starts with a plain name and a colon gets the space.
    std::string spaced;
    spaced.reserve(body.size() + 64);
    for (size_t at = 0; at < body.size();) {
      const size_t eol = std::min(body.find('\n', at), body.size());
      size_t i = at;
      while (i < eol && body[i] == ' ') ++i;
      const size_t name_begin = i;
      while (i < eol && (std::isalnum(static_cast<unsigned char>(body[i])) || body[i] == '_')) ++i;
      const bool add = i > name_begin && i + 1 < eol && body[i] == ':' &&
                       !std::isspace(static_cast<unsigned char>(body[i + 1])) && body[i + 1] != ':';
      spaced.append(body, at, add ? i + 1 - at : eol - at);
      if (add) spaced.append(" ").append(body, i + 1, eol - i - 1);
      if (eol < body.size()) spaced += '\n';
      at = eol + 1;
    }
    body = std::move(spaced);
    auto parsed = ParseYaml(body);
    if (!parsed.ok()) return InvalidArgument(name + ": not valid OpenCV YAML: " + parsed.status().message());
    root = std::move(*parsed);
  }
  if (!root.isMap()) return InvalidArgument(name + ": expected a map of camera fields at the top level");
  auto cam = FromNodes(root);
  if (!cam.ok()) return cam.status().WithPrefix(name);
  return cam;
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
  // OpenCV's layout (cv::FileStorage's YAML: !!opencv-matrix maps of rows,
  // cols, dt and data), each number in its shortest exact form.
  std::string out = "%YAML:1.0\n---\n";
  if (!comment.empty()) {
    std::string line = comment;
    for (char& c : line) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    out += "# " + line + "\n";
  }
  out += "image_width: " + std::to_string(cam.image_width_px) + "\n";
  out += "image_height: " + std::to_string(cam.image_height_px) + "\n";
  const auto matrix = [&out](const char* field, int rows, int cols, const std::vector<double>& v) {
    out += std::string(field) + ": !!opencv-matrix\n   rows: " + std::to_string(rows) +
           "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: [";
    for (size_t i = 0; i < v.size(); ++i) {
      std::string x = FormatDouble(v[i]);
      // A real, as OpenCV writes them ("0." not "0").
      if (x.find_first_of(".en") == std::string::npos) x += ".";
      out += (i == 0 ? " " : ", ") + x;
    }
    out += " ]\n";
  };
  matrix("camera_matrix", 3, 3, {cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1});
  std::vector<double> d = cam.distortion;
  if (d.empty()) d.assign(5, 0.0);
  matrix("distortion_coefficients", 1, static_cast<int>(d.size()), d);
  if (cam.has_extrinsics) {
    std::vector<double> R, t;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R.push_back(cam.cam_from_world_rotation(i, j));
      t.push_back(cam.cam_from_world_translation_m(i));
    }
    matrix("rotation_matrix", 3, 3, R);
    matrix("translation", 3, 1, t);
  }
  return out;
}

}  // namespace gaitlift::camera
