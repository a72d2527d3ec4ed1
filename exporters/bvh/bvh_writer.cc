#include <algorithm>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

#include "gaitlift/anim/rotation.h"
#include "gaitlift/core/text.h"
#include "gaitlift/exporters/bvh_exporter.h"

namespace gaitlift::exporters {

Status BvhExportOptions::Validate() const {
  anim::EulerOrder o;
  if (!anim::EulerOrder::Parse(rotation_order, &o)) {
    return InvalidArgument("--bvh-order: '" + rotation_order + "' is not a rotation order such as ZXY or XYZ");
  }
  if (!(units_per_metre > 0) || !std::isfinite(units_per_metre)) return InvalidArgument("BVH units must be > 0");
  if (decimals < 3 || decimals > 12) return InvalidArgument("BVH decimals must be 3..12");
  if (threads < 1) return InvalidArgument("BVH writer threads must be >= 1");
  return Status::Ok();
}

std::string BvhJointName(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (c == ':') c = '_';
  }
  return out;
}

StatusOr<std::string> FormatBvh(const anim::Skeleton& sk, const anim::AnimationClip& clip,
                                const BvhExportOptions& options) {
  GAITLIFT_RETURN_IF_ERROR(options.Validate());
  GAITLIFT_RETURN_IF_ERROR(sk.Validate());
  GAITLIFT_RETURN_IF_ERROR(clip.Validate(sk));
  anim::EulerOrder order;
  anim::EulerOrder::Parse(options.rotation_order, &order);
  std::string rot_channels;
  for (int a : order.axes) rot_channels += std::string(" ") + static_cast<char>('X' + a) + "rotation";
  const double u = options.units_per_metre;
  const int dec = options.decimals;
  // Three values, space-separated, appended to s.
  auto append3 = [&](std::string* s, const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) {
      if (k > 0) *s += ' ';
      AppendFixed(s, v[k], dec);
    }
  };
  auto vec = [&](const Eigen::Vector3d& v) {
    std::string s;
    append3(&s, v * u);
    return s;
  };
  std::string out = "HIERARCHY\n";
  // Depth-first writing; the skeleton lists parents before children.
  std::function<void(int, int)> write = [&](int j, int depth) {
    const std::string pad(static_cast<size_t>(2 * depth), ' ');
    const anim::SkeletonJoint& joint = sk.joints[j];
    out += pad + (j == 0 ? "ROOT " : "JOINT ") + BvhJointName(joint.name) + "\n" + pad + "{\n";
    // The root and a rig's IK targets move: their OFFSET is 0 and the position channels hold the whole
    // translation, which reads the same whether a reader adds them to OFFSET or puts them in its place.
    const bool moves = j == 0 || clip.joint_offset_m.count(j);
    out += pad + "  OFFSET " + (moves ? std::string("0 0 0") : vec(joint.rest_offset_m)) + "\n";
    out += pad + "  CHANNELS " + (moves ? "6 Xposition Yposition Zposition" : "3") + rot_channels + "\n";
    const std::vector<int> children = sk.Children(j);
    for (int c : children) write(c, depth + 1);
    if (children.empty()) {
      out += pad + "  End Site\n" + pad + "  {\n" + pad + "    OFFSET " + vec(joint.end_offset_m) + "\n" + pad +
             "  }\n";
    }
    out += pad + "}\n";
  };
  write(0, 0);
  // Channel order of the motion rows: the same depth-first order.
  std::vector<int> dfs;
  std::function<void(int)> visit = [&](int j) {
    dfs.push_back(j);
    for (int c : sk.Children(j)) visit(c);
  };
  visit(0);
  out += "MOTION\nFrames: " + std::to_string(clip.num_frames()) + "\nFrame Time: " + FormatFixed(clip.frame_time_s, 10) + "\n";
  // Each frame's Euler angles continue the frame before's, so a first pass
  // runs that chain alone and keeps its state where each part of the rows
  // begins; the parts are then formatted in parallel, each chain resumed
  // from its state (the same values: formatting is most of the writer's
  // time, and a 1M-frame clip is 650 MB of text).
  const size_t n = clip.num_frames();
  // Threads only for long clips (a thread costs ~50 us; 1,000 frames format in ~3 ms).
  const size_t parts = std::clamp<size_t>(n / 1000, 1, static_cast<size_t>(options.threads));
  using Angles = std::vector<Eigen::Vector3d>;  // Per joint: the last frame's angles.
  auto advance = [&](size_t f, Angles* previous) {
    for (int j : dfs) {
      (*previous)[j] = anim::EulerDegFromMatrix(order, clip.local_rotation[f][j].toRotationMatrix(), (*previous)[j]);
    }
  };
  std::vector<Angles> start(parts, Angles(sk.joints.size(), Eigen::Vector3d::Zero()));
  for (size_t t = 1; t < parts; ++t) {
    start[t] = start[t - 1];
    for (size_t f = n * (t - 1) / parts; f < n * t / parts; ++f) advance(f, &start[t]);
  }
  const size_t row_bytes = (3 + 3 * dfs.size()) * static_cast<size_t>(dec + 5);  // About: values of up to 3 + dec digits.
  auto format_rows = [&](size_t t, std::string* text) {
    const size_t begin = n * t / parts, end = n * (t + 1) / parts;
    text->reserve(text->size() + (end - begin) * row_bytes);
    Angles previous = start[t];
    for (size_t f = begin; f < end; ++f) {
      // The root's OFFSET is written as 0: its rest offset goes into the position channels.
      append3(text, (clip.root_translation_m[f] + sk.joints[0].rest_offset_m) * u);
      advance(f, &previous);
      for (int j : dfs) {
        *text += ' ';
        if (j != 0 && !clip.joint_offset_m.empty()) {
          const auto moved = clip.joint_offset_m.find(j);
          if (moved != clip.joint_offset_m.end()) {
            append3(text, moved->second[f] * u);
            *text += ' ';
          }
        }
        append3(text, previous[j]);
      }
      *text += '\n';
    }
  };
  std::vector<std::string> tails(parts - 1);
  std::vector<std::thread> pool;
  for (size_t t = 1; t < parts; ++t) pool.emplace_back(format_rows, t, &tails[t - 1]);
  out.reserve(out.size() + n * row_bytes);  // All of it: the other parts are appended.
  format_rows(0, &out);
  for (std::thread& th : pool) th.join();
  for (const std::string& tail : tails) out += tail;
  return out;
}

}  // namespace gaitlift::exporters
