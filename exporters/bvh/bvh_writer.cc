#include <cmath>
#include <functional>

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
    out += pad + "  OFFSET " + (j == 0 ? std::string("0 0 0") : vec(joint.rest_offset_m)) + "\n";
    out += pad + "  CHANNELS " + (j == 0 ? "6 Xposition Yposition Zposition" : "3") + rot_channels + "\n";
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
  std::vector<Eigen::Vector3d> previous(sk.joints.size(), Eigen::Vector3d::Zero());
  out.reserve(out.size() + clip.num_frames() * (3 + 3 * dfs.size()) * static_cast<size_t>(dec + 5));
  for (size_t f = 0; f < clip.num_frames(); ++f) {
    // The root's OFFSET is written as 0: its rest offset goes into the position channels.
    append3(&out, (clip.root_translation_m[f] + sk.joints[0].rest_offset_m) * u);
    for (int j : dfs) {
      previous[j] = anim::EulerDegFromMatrix(order, clip.local_rotation[f][j].toRotationMatrix(), previous[j]);
      out += ' ';
      append3(&out, previous[j]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace gaitlift::exporters
