#include "gaitlift/io/track_importers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <nlohmann/json.hpp>

#include "csv_table.h"
#include "gaitlift/core/text.h"
#include "gaitlift/io/tracks_csv.h"

namespace gaitlift::io {
namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxFiles = 2'000'000;

// Joint -> keypoint index, -1 where the model has none.
using KeypointMap = std::array<int, kNumJoints>;
//                      LHip LKnee LAnkle LHeel LToe RHip RKnee RAnkle RHeel RToe MidHip
constexpr KeypointMap kBody25 = {12, 13, 14, 21, 19, 9, 10, 11, 24, 22, 8};
constexpr KeypointMap kBody25B = {11, 13, 15, 21, 19, 12, 14, 16, 24, 22, -1};
constexpr KeypointMap kMediaPipe = {23, 25, 27, 29, 31, 24, 26, 28, 30, 32, -1};

std::string Normalise(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c))) out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

// Guesses the joint a tracker's body-part name stands for: hip/knee/ankle/
// heel/toe with a left or right mark (left_hip, hipL, LeftKnee, r_ankle, ...).
std::optional<Joint> GuessJoint(const std::string& raw) {
  const std::string n = Normalise(raw);
  struct Part {
    const char* word;
    Joint left, right;
  };
  const Part parts[] = {{"hip", Joint::kLHip, Joint::kRHip},       {"knee", Joint::kLKnee, Joint::kRKnee},
                        {"ankle", Joint::kLAnkle, Joint::kRAnkle}, {"heel", Joint::kLHeel, Joint::kRHeel},
                        {"toe", Joint::kLToe, Joint::kRToe},       {"bigtoe", Joint::kLToe, Joint::kRToe}};
  if (n == "midhip" || n == "pelvis" || n == "hipcenter" || n == "hipcentre") return Joint::kMidHip;
  for (const Part& p : parts) {
    const size_t at = n.find(p.word);
    if (at == std::string::npos) continue;
    std::string rest = n.substr(0, at) + "|" + n.substr(at + std::string(p.word).size());
    const bool left = rest.find("left") != std::string::npos || rest.front() == 'l' || rest.back() == 'l';
    const bool right = rest.find("right") != std::string::npos || rest.front() == 'r' || rest.back() == 'r';
    if (left != right) return left ? p.left : p.right;
  }
  return std::nullopt;
}

// Parses "LHip=a,LKnee=b" into joint -> source name.
StatusOr<std::map<Joint, std::string>> ParseJointMap(const std::string& text) {
  std::map<Joint, std::string> m;
  if (Trim(text).empty()) return m;
  for (std::string_view item : SplitFields(text, ',')) {
    const size_t eq = item.find('=');
    if (eq == std::string_view::npos) return InvalidArgument("--joint-map: '" + std::string(item) + "' is not JOINT=NAME");
    const std::string_view j = Trim(item.substr(0, eq)), name = Trim(item.substr(eq + 1));
    const std::optional<Joint> joint = JointFromName(j);
    if (!joint) return InvalidArgument("--joint-map: '" + std::string(j) + "' is not a joint (LHip LKnee LAnkle LHeel LToe RHip RKnee RAnkle RHeel RToe MidHip)");
    if (name.empty()) return InvalidArgument("--joint-map: '" + std::string(item) + "' names no tracker point");
    if (m.count(*joint)) return InvalidArgument("--joint-map: " + std::string(j) + " is mapped twice");
    for (const auto& [other, other_name] : m) {
      if (other_name == name) {
        return InvalidArgument("--joint-map: '" + std::string(name) + "' is given to both " +
                               std::string(JointName(other)) + " and " + std::string(j) +
                               "; each joint needs a tracker point of its own");
      }
    }
    m[*joint] = std::string(name);
  }
  return m;
}

// Joint columns a tracker has but never observed are left out.
void DropUnseenJoints(Tracks2d* t) {
  for (int j = 0; j < kNumJoints; ++j) {
    bool seen = false;
    for (const auto& row : t->points) seen = seen || row[j].valid();
    if (!seen) t->has_joint[j] = false;
  }
}

void FillTimes(Tracks2d* t, double fps) {
  DropUnseenJoints(t);
  for (size_t f = 0; f < t->num_frames(); ++f) {
    if (std::isnan(t->times_s[f])) t->times_s[f] = static_cast<double>(t->frames[f]) / fps;
  }
}

// Files of a folder (sorted by name), or the file itself.
StatusOr<std::vector<fs::path>> FilesOf(const std::string& path, const std::vector<std::string>& extensions) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return std::vector<fs::path>{fs::path(path)};
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    const std::string ext = ToLower(e.path().extension().string());
    if (e.is_regular_file() && std::find(extensions.begin(), extensions.end(), ext) != extensions.end()) {
      files.push_back(e.path());
      if (files.size() > kMaxFiles) return InvalidArgument(path + ": more than " + std::to_string(kMaxFiles) + " files");
    }
  }
  if (files.empty()) return InvalidArgument(path + ": folder has no " + extensions[0] + " files");
  std::sort(files.begin(), files.end());
  return files;
}

// The trailing number of a file name (cam01.0012.json, 000012_keypoints.json), or -1.
long long TrailingNumber(const fs::path& p) {
  std::string stem = p.stem().string();
  const size_t k = stem.find("_keypoints");
  if (k != std::string::npos) stem = stem.substr(0, k);
  size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  size_t start = end;
  while (start > 0 && std::isdigit(static_cast<unsigned char>(stem[start - 1]))) --start;
  if (start == end || end - start > 15) return -1;
  return std::stoll(stem.substr(start, end - start));
}

struct Person {
  std::vector<double> k;  // x, y, c triples.
};

Eigen::Vector2d LegCentre(const Person& p, const KeypointMap& map, double* extent) {
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY), sum(0, 0);
  int n = 0;
  for (int idx : map) {
    if (idx < 0 || static_cast<size_t>(3 * idx + 2) >= p.k.size() || p.k[3 * idx + 2] <= 0) continue;
    const Eigen::Vector2d q(p.k[3 * idx], p.k[3 * idx + 1]);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    sum += q;
    ++n;
  }
  if (extent) *extent = n ? (hi - lo).norm() : 0.0;
  return n ? Eigen::Vector2d(sum / n) : Eigen::Vector2d(kNaN, kNaN);
}

StatusOr<Tracks2d> ReadOpenPose(const std::string& path, const TrackImportOptions& o, std::vector<std::string>* warnings) {
  GAITLIFT_ASSIGN_OR_RETURN(std::vector<fs::path> files, FilesOf(path, {".json"}));
  std::vector<std::vector<Person>> frames;
  std::vector<long long> numbers;
  for (const fs::path& f : files) {
    GAITLIFT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(f.string(), 64u << 20));
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return InvalidArgument(f.string() + ": not valid JSON (expected OpenPose {\"people\": [...]})");
    if (!j.contains("people") || !j["people"].is_array()) return InvalidArgument(f.string() + ": field 'people': missing; expected an OpenPose keypoints file");
    std::vector<Person> people;
    for (size_t i = 0; i < j["people"].size(); ++i) {
      const auto& pj = j["people"][i];
      if (!pj.is_object() || !pj.contains("pose_keypoints_2d") || !pj["pose_keypoints_2d"].is_array()) {
        return InvalidArgument(f.string() + ": people[" + std::to_string(i) + "].pose_keypoints_2d: missing or not a list");
      }
      Person p;
      for (const auto& v : pj["pose_keypoints_2d"]) {
        if (!v.is_number()) return InvalidArgument(f.string() + ": people[" + std::to_string(i) + "].pose_keypoints_2d: expected numbers");
        p.k.push_back(v.get<double>());
      }
      // 25 keypoints only: a COCO-18 list (54 values) would be read past its end (found by fuzz_openpose).
      if (p.k.size() != 75) {
        return InvalidArgument(f.string() + ": people[" + std::to_string(i) + "].pose_keypoints_2d has " +
                               std::to_string(p.k.size()) + " values; expected 75 (BODY_25 or BODY_25B, x y c each)");
      }
      for (double v : p.k) {
        if (!std::isfinite(v)) return InvalidArgument(f.string() + ": a keypoint value is not finite");
      }
      people.push_back(std::move(p));
    }
    frames.push_back(std::move(people));
    numbers.push_back(TrailingNumber(f));
  }
  // Frame numbers: the file names' numbers when they increase, else 0, 1, 2, ...
  bool increasing = numbers.size() > 0 && numbers[0] >= 0;
  for (size_t i = 1; i < numbers.size() && increasing; ++i) increasing = numbers[i] > numbers[i - 1];
  if (!increasing) std::iota(numbers.begin(), numbers.end(), 0LL);
  // BODY_25 or BODY_25B: read each way, the true order puts each hip above
  // its knee above its ankle (image y down) in upright people, and the wrong
  // one strings together wrists, eyes and feet.
  KeypointMap map = kBody25;
  std::string model = ToLower(o.keypoints);
  if (model == "auto") {
    double ordered[2] = {0, 0};
    const KeypointMap* maps[2] = {&kBody25, &kBody25B};
    for (const auto& people : frames) {
      for (const Person& p : people) {
        for (int m = 0; m < 2; ++m) {
          for (int side = 0; side < 2; ++side) {
            const LegJoints lj = LegOf(static_cast<Side>(side));
            const int a = (*maps[m])[JointIndex(lj.hip)], k = (*maps[m])[JointIndex(lj.knee)], n = (*maps[m])[JointIndex(lj.ankle)];
            if (p.k[3 * a + 2] <= 0 || p.k[3 * k + 2] <= 0 || p.k[3 * n + 2] <= 0) continue;
            const double ya = p.k[3 * a + 1], yk = p.k[3 * k + 1], yn = p.k[3 * n + 1];
            const double leg = std::abs(yn - ya) + 1e-9;
            // Hip above knee above ankle, each step a real part of the leg.
            if (yk - ya > 0.2 * leg && yn - yk > 0.2 * leg) ordered[m] += 1;
          }
        }
      }
    }
    model = ordered[1] > ordered[0] ? "body25b" : "body25";
    if (warnings) warnings->push_back(path + ": OpenPose keypoints read as " + std::string(model == "body25" ? "BODY_25" : "BODY_25B") +
                                      " (give --keypoints body25|body25b to choose)");
  }
  if (model == "body25b") map = kBody25B;
  else if (model != "body25") return InvalidArgument("--keypoints: '" + o.keypoints + "' is not auto, body25 or body25b");
  // The subject: the largest person in the first frame with people, then the nearest.
  Tracks2d t;
  t.Resize(frames.size());
  for (int j = 0; j < kNumJoints; ++j) t.has_joint[j] = map[j] >= 0;
  Eigen::Vector2d last(kNaN, kNaN);
  double last_extent = 0;
  size_t switched = 0, nobody = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    t.frames[f] = numbers[f];
    int pick = -1;
    double best = INFINITY;
    for (size_t i = 0; i < frames[f].size(); ++i) {
      double extent = 0;
      const Eigen::Vector2d c = LegCentre(frames[f][i], map, &extent);
      if (std::isnan(c.x())) continue;
      const double score = std::isnan(last.x()) ? -extent : (c - last).norm();
      if (score < best) {
        best = score;
        pick = static_cast<int>(i);
      }
    }
    if (pick < 0) {
      ++nobody;
      continue;
    }
    double extent = 0;
    const Eigen::Vector2d c = LegCentre(frames[f][pick], map, &extent);
    if (!std::isnan(last.x()) && (c - last).norm() > std::max(last_extent, extent)) ++switched;
    last = c;
    last_extent = extent;
    const Person& p = frames[f][pick];
    for (int j = 0; j < kNumJoints; ++j) {
      if (map[j] < 0) continue;
      const double x = p.k[3 * map[j]], y = p.k[3 * map[j] + 1], c2 = p.k[3 * map[j] + 2];
      if (c2 <= 0 || (x == 0 && y == 0)) continue;
      t.points[f][j] = {x, y, std::min(1.0, c2)};
    }
  }
  if (nobody == frames.size()) return InvalidArgument(path + ": no frame has a person with leg keypoints");
  if (nobody && warnings) {
    warnings->push_back(path + ": " + std::to_string(nobody) + " of " + std::to_string(frames.size()) +
                        " frames have no person with leg keypoints; their joints are missing");
  }
  if (switched && warnings) {
    warnings->push_back(path + ": the subject moved more than its own size between frames " + std::to_string(switched) +
                        " times; check that one person was followed");
  }
  FillTimes(&t, o.fps);
  GAITLIFT_RETURN_IF_ERROR(t.Validate().WithPrefix(path));
  return t;
}

StatusOr<Tracks2d> ReadDeepLabCut(const std::string& path, const TrackImportOptions& o, std::vector<std::string>* warnings) {
  GAITLIFT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  if (HasUtf8Bom(text)) text = text.substr(3);
  const std::vector<std::string_view> lines = SplitLines(text);
  if (lines.size() < 4) return InvalidArgument(path + ": a DeepLabCut CSV needs the scorer, bodyparts and coords header rows and data");
  std::vector<std::vector<std::string_view>> head;
  size_t r = 0;
  for (; r < lines.size() && r < 4; ++r) {
    auto cells = SplitFields(lines[r], ',');
    const std::string first = ToLower(Trim(cells[0]));
    if (first != "scorer" && first != "individuals" && first != "bodyparts" && first != "coords") break;
    head.push_back(cells);
  }
  int row_parts = -1, row_coords = -1;
  for (size_t i = 0; i < head.size(); ++i) {
    const std::string first = ToLower(Trim(head[i][0]));
    if (first == "bodyparts") row_parts = static_cast<int>(i);
    if (first == "coords") row_coords = static_cast<int>(i);
  }
  if (row_parts < 0 || row_coords < 0) return InvalidArgument(path + ": line 1: expected DeepLabCut header rows 'scorer', 'bodyparts', 'coords'");
  const size_t width = head[row_parts].size();
  for (const auto& h : head) {
    if (h.size() != width) return InvalidArgument(path + ": header rows have different numbers of cells");
  }
  GAITLIFT_ASSIGN_OR_RETURN(auto explicit_map, ParseJointMap(o.joint_map));
  // Body part -> joint.
  std::map<std::string, Joint> part_joint;
  std::set<std::string> parts;
  for (size_t c = 1; c < width; ++c) parts.insert(std::string(Trim(head[row_parts][c])));
  for (const auto& [joint, name] : explicit_map) {
    if (!parts.count(name)) return InvalidArgument("--joint-map: body part '" + name + "' is not in " + path);
    part_joint[name] = joint;
  }
  if (explicit_map.empty()) {
    for (const std::string& p : parts) {
      if (auto j = GuessJoint(p)) part_joint[p] = *j;
    }
  }
  std::array<int, kNumJoints> cx{}, cy{}, cl{};
  cx.fill(-1);
  cy.fill(-1);
  cl.fill(-1);
  for (size_t c = 1; c < width; ++c) {
    const std::string part(Trim(head[row_parts][c]));
    const auto it = part_joint.find(part);
    if (it == part_joint.end()) continue;
    const int j = JointIndex(it->second);
    const std::string coord = ToLower(Trim(head[row_coords][c]));
    int* slot = coord == "x" ? &cx[j] : coord == "y" ? &cy[j] : coord == "likelihood" ? &cl[j] : nullptr;
    if (!slot) continue;
    if (*slot >= 0) {
      return InvalidArgument(path + ": joint " + std::string(kJointNames[j]) + " comes from two columns (" + part +
                             "); several individuals? give --joint-map");
    }
    *slot = static_cast<int>(c);
  }
  Tracks2d t;
  bool any = false;
  for (int j = 0; j < kNumJoints; ++j) {
    t.has_joint[j] = cx[j] >= 0 && cy[j] >= 0;
    any = any || t.has_joint[j];
  }
  if (!any) {
    std::string names;
    for (const std::string& p : parts) names += (names.empty() ? "" : ", ") + p;
    return InvalidArgument(path + ": no body part looks like a leg joint (found: " + names +
                           "); map them with --joint-map LHip=NAME,LKnee=NAME,...");
  }
  std::vector<std::string_view> rows;
  for (size_t i = r; i < lines.size(); ++i) {
    if (!Trim(lines[i]).empty()) rows.push_back(lines[i]);
  }
  if (rows.size() > kMaxFrames) return InvalidArgument(path + ": more than " + std::to_string(kMaxFrames) + " rows");
  t.Resize(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const size_t line = r + k + 1;
    const auto cells = SplitFields(rows[k], ',');
    if (cells.size() != width) {
      return InvalidArgument(path + ": line " + std::to_string(line) + ": has " + std::to_string(cells.size()) +
                             " cells, expected " + std::to_string(width));
    }
    const std::optional<long long> fr = ParseInt(cells[0]);
    t.frames[k] = fr ? *fr : static_cast<long long>(k);  // Labelled data: an image path.
    if (k > 0 && t.frames[k] <= t.frames[k - 1]) t.frames[k] = t.frames[k - 1] + 1;
    for (int j = 0; j < kNumJoints; ++j) {
      if (!t.has_joint[j]) continue;
      auto num = [&](int c) -> StatusOr<std::optional<double>> {
        const std::string_view s = Trim(cells[c]);
        if (s.empty() || IEquals(s, "nan")) return std::optional<double>();
        const auto v = ParseDouble(s);
        if (!v || !std::isfinite(*v)) {
          return InvalidArgument(path + ": line " + std::to_string(line) + ", column " + std::to_string(c + 1) + ": '" +
                                 std::string(s) + "' is not a finite number");
        }
        return std::optional<double>(*v);
      };
      GAITLIFT_ASSIGN_OR_RETURN(std::optional<double> x, num(cx[j]));
      GAITLIFT_ASSIGN_OR_RETURN(std::optional<double> y, num(cy[j]));
      double conf = 1.0;
      if (cl[j] >= 0) {
        GAITLIFT_ASSIGN_OR_RETURN(std::optional<double> l, num(cl[j]));
        conf = l ? std::clamp(*l, 0.0, 1.0) : 0.0;
      }
      if (x && y && conf > 0) t.points[k][j] = {*x, *y, conf};
    }
  }
  if (warnings) {
    std::string m;
    for (const auto& [part, joint] : part_joint) m += (m.empty() ? "" : ", ") + std::string(JointName(joint)) + "=" + part;
    warnings->push_back(path + ": DeepLabCut body parts used: " + m);
  }
  FillTimes(&t, o.fps);
  GAITLIFT_RETURN_IF_ERROR(t.Validate().WithPrefix(path));
  return t;
}

// One NormalizedLandmarkList text proto: `landmark { x: .. y: .. z: .. visibility: .. }` blocks.
StatusOr<std::vector<std::array<double, 3>>> ParseLandmarks(const std::string& text, const std::string& name) {
  std::vector<std::array<double, 3>> out;
  size_t pos = 0;
  while ((pos = text.find("landmark", pos)) != std::string::npos) {
    // `landmark {` blocks, not the enclosing `landmarks {` list.
    size_t after = pos + 8;
    while (after < text.size() && (text[after] == ' ' || text[after] == '\t')) ++after;
    if (after >= text.size() || text[after] != '{') {
      pos = after;
      continue;
    }
    const size_t open = after, close = text.find('}', pos);
    if (open == std::string::npos || close == std::string::npos || close < open) {
      return InvalidArgument(name + ": landmark " + std::to_string(out.size()) + ": expected '{ x: .. y: .. }'");
    }
    std::array<double, 3> l = {kNaN, kNaN, 1.0};
    const std::string block = text.substr(open + 1, close - open - 1);  // Outlives the views into it.
    for (std::string_view tok : SplitLines(block)) {
      const std::string line(Trim(tok));
      const size_t colon = line.find(':');
      if (colon == std::string::npos) continue;
      const std::string key(Trim(line.substr(0, colon)));
      const auto v = ParseDouble(Trim(line.substr(colon + 1)));
      if (!v || !std::isfinite(*v)) return InvalidArgument(name + ": landmark " + std::to_string(out.size()) + ", field " + key + ": expected a number");
      if (key == "x") l[0] = *v;
      else if (key == "y") l[1] = *v;
      else if (key == "visibility") l[2] = std::clamp(*v, 0.0, 1.0);
    }
    if (std::isnan(l[0]) || std::isnan(l[1])) return InvalidArgument(name + ": landmark " + std::to_string(out.size()) + ": x and y are required");
    out.push_back(l);
    pos = close + 1;
  }
  if (out.size() != 33) {
    return InvalidArgument(name + ": has " + std::to_string(out.size()) + " landmarks; expected the 33 of MediaPipe Pose");
  }
  return out;
}

StatusOr<Tracks2d> ReadMediaPipe(const std::string& path, const TrackImportOptions& o, std::vector<std::string>* warnings) {
  if (o.image_width_px <= 0 || o.image_height_px <= 0) {
    return InvalidArgument(path + ": MediaPipe landmarks are normalised; the image size is needed (from the camera file)");
  }
  GAITLIFT_ASSIGN_OR_RETURN(std::vector<fs::path> files, FilesOf(path, {".pbtxt", ".txt"}));
  Tracks2d t;
  t.Resize(files.size());
  for (int j = 0; j < kNumJoints; ++j) t.has_joint[j] = kMediaPipe[j] >= 0;
  std::vector<long long> numbers;
  size_t undetected = 0;
  for (size_t f = 0; f < files.size(); ++f) {
    GAITLIFT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(files[f].string(), 16u << 20));
    numbers.push_back(TrailingNumber(files[f]));
    if (Trim(text).empty() || text.find("landmark") == std::string::npos) {
      ++undetected;  // No person found: MediaPipe writes an empty list.
      continue;
    }
    GAITLIFT_ASSIGN_OR_RETURN(auto lm, ParseLandmarks(text, files[f].string()));
    for (int j = 0; j < kNumJoints; ++j) {
      if (kMediaPipe[j] < 0) continue;
      const auto& l = lm[kMediaPipe[j]];
      if (l[2] > 0) t.points[f][j] = {l[0] * o.image_width_px, l[1] * o.image_height_px, l[2]};
    }
  }
  if (undetected == files.size()) return InvalidArgument(path + ": no frame has a detection (every landmark list is empty)");
  if (undetected && warnings) {
    warnings->push_back(path + ": " + std::to_string(undetected) + " of " + std::to_string(files.size()) +
                        " frames have no detection (no person found); their joints are missing");
  }
  bool increasing = numbers[0] >= 0;
  for (size_t i = 1; i < numbers.size() && increasing; ++i) increasing = numbers[i] > numbers[i - 1];
  for (size_t f = 0; f < files.size(); ++f) t.frames[f] = increasing ? numbers[f] : static_cast<long long>(f);
  FillTimes(&t, o.fps);
  GAITLIFT_RETURN_IF_ERROR(t.Validate().WithPrefix(path));
  return t;
}

long long FirstGapStart(const Tracks2d& t) {
  for (size_t f = 1; f < t.num_frames(); ++f) {
    if (t.frames[f] != t.frames[f - 1] + 1) return t.frames[f - 1];
  }
  return t.frames.empty() ? 0 : t.frames.back();
}

TrackFormat Detect(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    for (const auto& e : fs::directory_iterator(path, ec)) {
      const std::string ext = ToLower(e.path().extension().string());
      if (ext == ".json") return TrackFormat::kOpenPose;
      if (ext == ".pbtxt") return TrackFormat::kMediaPipe;
    }
    return TrackFormat::kOpenPose;
  }
  const std::string l = ToLower(path);
  if (EndsWith(l, ".json")) return TrackFormat::kOpenPose;
  if (EndsWith(l, ".pbtxt")) return TrackFormat::kMediaPipe;
  std::ifstream in(path, std::ios::binary);
  char buf[64] = {};
  in.read(buf, sizeof buf);
  std::string_view head(buf, static_cast<size_t>(in.gcount()));
  if (HasUtf8Bom(head)) head.remove_prefix(3);
  if (ToLower(Trim(head.substr(0, 8))).rfind("scorer", 0) == 0) return TrackFormat::kDeepLabCut;
  return TrackFormat::kCsv;
}

}  // namespace

StatusOr<TrackFormat> ParseTrackFormat(const std::string& name) {
  const std::string n = ToLower(name);
  if (n == "auto") return TrackFormat::kAuto;
  if (n == "csv") return TrackFormat::kCsv;
  if (n == "openpose") return TrackFormat::kOpenPose;
  if (n == "deeplabcut" || n == "dlc") return TrackFormat::kDeepLabCut;
  if (n == "mediapipe") return TrackFormat::kMediaPipe;
  return InvalidArgument("--format: '" + name + "' is not auto, csv, openpose, deeplabcut or mediapipe");
}

const char* TrackFormatName(TrackFormat f) {
  switch (f) {
    case TrackFormat::kCsv: return "tracks CSV";
    case TrackFormat::kOpenPose: return "OpenPose JSON";
    case TrackFormat::kDeepLabCut: return "DeepLabCut CSV";
    case TrackFormat::kMediaPipe: return "MediaPipe landmarks";
    default: return "auto";
  }
}

StatusOr<Tracks2d> ReadTracks(const std::string& path, const TrackImportOptions& o, std::vector<std::string>* warnings,
                              TrackFormat* detected) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) return InvalidArgument("--fps: must be > 0");
  std::error_code ec;
  if (!fs::exists(path, ec)) return IoError(path + ": cannot open (no such file or folder)");
  const TrackFormat f = o.format == TrackFormat::kAuto ? Detect(path) : o.format;
  if (detected) *detected = f;
  StatusOr<Tracks2d> read = Status::Ok();
  switch (f) {
    case TrackFormat::kOpenPose: read = ReadOpenPose(path, o, warnings); break;
    case TrackFormat::kDeepLabCut: read = ReadDeepLabCut(path, o, warnings); break;
    case TrackFormat::kMediaPipe: read = ReadMediaPipe(path, o, warnings); break;
    default: {
      if (fs::is_directory(path, ec)) return InvalidArgument(path + ": is a folder; expected a tracks CSV (or --format openpose|mediapipe)");
      read = ReadTracksCsv(path, warnings);
      if (!read.ok()) return read.status();
      for (size_t k = 0; k < read->num_frames(); ++k) {
        if (std::isnan(read->times_s[k])) read->times_s[k] = static_cast<double>(read->frames[k]) / o.fps;
      }
    }
  }
  if (!read.ok()) return read.status();
  GAITLIFT_RETURN_IF_ERROR(FillFrameGaps(&*read, warnings).WithPrefix(path));
  return read;
}

Status FillFrameGaps(Tracks2d* tracks, std::vector<std::string>* warnings) {
  const size_t n = tracks->num_frames();
  if (n < 2) return Status::Ok();
  const long long span = tracks->frames.back() - tracks->frames.front() + 1;
  if (span == static_cast<long long>(n)) return Status::Ok();
  if (span > static_cast<long long>(kMaxFrames) || span > 100 * static_cast<long long>(n)) {
    return InvalidArgument("frame numbers " + std::to_string(tracks->frames.front()) + " to " +
                           std::to_string(tracks->frames.back()) + " in only " + std::to_string(n) +
                           " rows; expected one row per frame (missing frames are filled, but not " +
                           std::to_string(span - static_cast<long long>(n)) + " of them)");
  }
  Tracks2d out;
  out.has_joint = tracks->has_joint;
  out.Resize(static_cast<size_t>(span));
  size_t k = 0, gaps = 0, missing = 0;
  for (size_t i = 0; i < static_cast<size_t>(span); ++i) {
    const long long frame = tracks->frames.front() + static_cast<long long>(i);
    out.frames[i] = frame;
    if (tracks->frames[k] == frame) {
      out.times_s[i] = tracks->times_s[k];
      out.points[i] = tracks->points[k];
      ++k;
      continue;
    }
    // A frame the tracker did not write: its time between its neighbours'.
    ++missing;
    if (i == 0 || out.frames[i - 1] != frame - 1 || tracks->frames[k - 1] == frame - 1) ++gaps;
    const long long a = tracks->frames[k - 1], b = tracks->frames[k];
    const double w = static_cast<double>(frame - a) / static_cast<double>(b - a);
    out.times_s[i] = (1 - w) * tracks->times_s[k - 1] + w * tracks->times_s[k];
  }
  if (warnings) {
    warnings->push_back(std::to_string(missing) + " missing frame numbers (" + std::to_string(gaps) +
                        " gaps, e.g. after frame " + std::to_string(FirstGapStart(*tracks)) +
                        ") filled as frames with nothing detected");
  }
  *tracks = std::move(out);
  return tracks->Validate();
}

}  // namespace gaitlift::io
