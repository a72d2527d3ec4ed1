// The default avatar skeleton, sized to the subject.
#include <cmath>

#include "gaitlift/core/anthropometry.h"
#include "gaitlift/retarget/retargeter.h"

namespace gaitlift::retarget {
namespace {

struct Names {
  const char* hips;
  const char* spine[3];
  const char* neck;
  const char* head;
  const char* shoulder[2];
  const char* arm[2];
  const char* forearm[2];
  const char* hand[2];
  const char* up_leg[2];
  const char* leg[2];
  const char* foot[2];
  const char* toe[2];
};

constexpr Names kMixamo = {"Hips",
                           {"Spine", "Spine1", "Spine2"},
                           "Neck",
                           "Head",
                           {"LeftShoulder", "RightShoulder"},
                           {"LeftArm", "RightArm"},
                           {"LeftForeArm", "RightForeArm"},
                           {"LeftHand", "RightHand"},
                           {"LeftUpLeg", "RightUpLeg"},
                           {"LeftLeg", "RightLeg"},
                           {"LeftFoot", "RightFoot"},
                           {"LeftToeBase", "RightToeBase"}};
// CMU's ASF names (as in the CMU BVH conversions and the ASF/AMC files).
constexpr Names kCmu = {"root",
                        {"lowerback", "upperback", "thorax"},
                        "lowerneck",
                        "head",
                        {"lclavicle", "rclavicle"},
                        {"lhumerus", "rhumerus"},
                        {"lradius", "rradius"},
                        {"lhand", "rhand"},
                        {"lfemur", "rfemur"},
                        {"ltibia", "rtibia"},
                        {"lfoot", "rfoot"},
                        {"ltoes", "rtoes"}};

}  // namespace

StatusOr<NamePreset> ParseNamePreset(const std::string& name) {
  if (name == "mixamo") return NamePreset::kMixamo;
  if (name == "mixamorig") return NamePreset::kMixamoRig;
  if (name == "cmu") return NamePreset::kCmu;
  return InvalidArgument("--skeleton: '" + name + "' is not a preset; expected mixamo, mixamorig or cmu");
}

Avatar MakeDefaultAvatar(const BodyDimensions& b, NamePreset preset) {
  const Names& n = preset == NamePreset::kCmu ? kCmu : kMixamo;
  const std::string prefix = preset == NamePreset::kMixamoRig ? "mixamorig:" : "";
  const double leg = b.thigh_m + b.shank_m;
  Avatar a;
  auto add = [&](const char* name, int parent, Eigen::Vector3d offset, Eigen::Vector3d end = Eigen::Vector3d::Zero()) {
    a.skeleton.joints.push_back({prefix + name, parent, offset, end});
    return static_cast<int>(a.skeleton.joints.size()) - 1;
  };
  // The upper body in proportion to the leg (gaitlift/core/anthropometry.h).
  namespace body = anthropometry;
  const double H = leg / body::kLegPerHeight;
  a.hips = add(n.hips, -1, Eigen::Vector3d::Zero());
  const int spine0 = add(n.spine[0], a.hips, {0, body::kPelvisToLowerSpinePerHeight * H, 0});
  const int spine1 = add(n.spine[1], spine0, {0, body::kSpineSegmentPerHeight * H, 0});
  const int spine2 = add(n.spine[2], spine1, {0, body::kSpineSegmentPerHeight * H, 0});
  const int neck = add(n.neck, spine2, {0, body::kSpineToNeckPerHeight * H, 0});
  add(n.head, neck, {0, body::kNeckToHeadPerHeight * H, 0}, {0, body::kHeadPerHeight * H, 0});
  for (int s = 0; s < 2; ++s) {
    const double x = s == 0 ? 1.0 : -1.0;
    const int shoulder =
        add(n.shoulder[s], spine2, {x * body::kShoulderOutPerHeight * H, body::kShoulderUpPerHeight * H, 0});
    a.arm[s] = add(n.arm[s], shoulder, {x * body::kClavicleToArmPerHeight * H, 0, 0});
    const int fore = add(n.forearm[s], a.arm[s], {x * body::kUpperArmPerHeight * H, 0, 0});
    add(n.hand[s], fore, {x * body::kForearmPerHeight * H, 0, 0}, {x * body::kHandPerHeight * H, 0, 0});
  }
  for (int s = 0; s < 2; ++s) {
    const double x = s == 0 ? 1.0 : -1.0;
    a.up_leg[s] = add(n.up_leg[s], a.hips, {x * b.half_pelvis_m, 0, 0});
    a.leg[s] = add(n.leg[s], a.up_leg[s], {0, -b.thigh_m, 0});
    a.foot[s] = add(n.foot[s], a.leg[s], {0, -b.shank_m, 0});
    // The toe joint in front of and below the ankle (foot flat in the rest pose).
    const Eigen::Vector3d toe_dir = Eigen::Vector3d(0, -0.35, 0.94).normalized();
    a.toe[s] = add(n.toe[s], a.foot[s], b.toe_m * toe_dir, {0, -b.stance_toe_height_m, 0.04 * H});
  }
  return a;
}

}  // namespace gaitlift::retarget
