#include <algorithm>
#include <cmath>
#include <map>

#include "gaitlift/retarget/retargeter.h"

namespace gaitlift::retarget {
namespace {

std::string Key(const std::string& name) {
  std::string n = name;
  const size_t colon = n.rfind(':');
  if (colon != std::string::npos) n = n.substr(colon + 1);
  std::string out;
  for (char c : n) out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Patterns per role; {side} = left/right, {s} = l/r.
const std::vector<std::string> kThigh = {"{side}upleg", "{side}hip", "{side}thigh", "{side}upperleg", "upperleg{s}",
                                         "upperleg_{s}", "cc_base_{s}_thigh", "{s}femur", "leg_joint_{s}_1", "thigh_{s}",
                                         "{s}_thigh", "thigh.{s}", "{s}_upperleg"};
const std::vector<std::string> kShank = {"{side}leg", "{side}knee", "{side}shin", "{side}lowerleg", "lowerleg{s}",
                                         "lowerleg_{s}", "cc_base_{s}_calf", "{s}tibia", "leg_joint_{s}_2", "calf_{s}",
                                         "{s}_calf", "shin.{s}", "{s}_lowerleg", "shin_{s}"};
const std::vector<std::string> kFoot = {"{side}foot", "{side}ankle", "foot{s}", "foot_{s}", "cc_base_{s}_foot",
                                        "{s}foot", "leg_joint_{s}_3", "{s}_foot", "foot.{s}"};
const std::vector<std::string> kToe = {"{side}toebase", "{side}toe", "{side}toes", "toes_{s}", "toe_{s}", "toes{s}",
                                       "cc_base_{s}_toebase", "{s}toes", "leg_joint_{s}_5", "{s}_toe", "toe.{s}"};

std::string Fill(std::string p, int side) {
  auto rep = [&](const std::string& a, const std::string& b) {
    const size_t at = p.find(a);
    if (at != std::string::npos) p.replace(at, a.size(), b);
  };
  rep("{side}", side == 0 ? "left" : "right");
  rep("{s}", side == 0 ? "l" : "r");
  return p;
}

bool IsAncestor(const anim::Skeleton& sk, int a, int j) {
  for (int p = sk.joints[j].parent; p >= 0; p = sk.joints[p].parent) {
    if (p == a) return true;
  }
  return false;
}

int FindRole(const anim::Skeleton& sk, const std::vector<std::string>& patterns, int side, int below) {
  for (const std::string& p : patterns) {
    const std::string want = Fill(p, side);
    for (size_t j = 0; j < sk.joints.size(); ++j) {
      if (Key(sk.joints[j].name) != want) continue;
      if (below >= 0 && !IsAncestor(sk, below, static_cast<int>(j))) continue;
      return static_cast<int>(j);
    }
  }
  return -1;
}

Eigen::Matrix3d Axes(const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = x.cross(y);
  return R;
}

// The rotation taking direction `from` to `to` whose hinge axis `from_hinge` goes to `to_hinge`.
Eigen::Matrix3d Aim(const Eigen::Vector3d& from, const Eigen::Vector3d& from_hinge, const Eigen::Vector3d& to,
                    const Eigen::Vector3d& to_hinge) {
  auto frame = [](const Eigen::Vector3d& d, const Eigen::Vector3d& h) {
    const Eigen::Vector3d y = d.normalized();
    Eigen::Vector3d x = h - h.dot(y) * y;
    if (x.norm() < 1e-9) x = y.unitOrthogonal();
    return Axes(x.normalized(), y);
  };
  return frame(to, to_hinge) * frame(from, from_hinge).transpose();
}

}  // namespace

StatusOr<RigMap> MapRig(const anim::Skeleton& sk, const std::string& joint_map) {
  RigMap m;
  std::map<std::string, std::string> given;
  if (!joint_map.empty()) {
    size_t start = 0;
    while (start <= joint_map.size()) {
      const size_t comma = std::min(joint_map.find(',', start), joint_map.size());
      const std::string item = joint_map.substr(start, comma - start);
      const size_t eq = item.find('=');
      if (eq == std::string::npos) return InvalidArgument("--skeleton-map: '" + item + "' is not JOINT=BONE");
      given[item.substr(0, eq)] = item.substr(eq + 1);
      start = comma + 1;
    }
  }
  for (int side = 0; side < 2; ++side) {
    const char* s = side == 0 ? "L" : "R";
    auto pick = [&](const std::string& joint, const std::vector<std::string>& pats, int below) -> StatusOr<int> {
      const auto it = given.find(std::string(s) + joint);
      if (it != given.end()) {
        const int j = sk.Find(it->second);
        if (j < 0) return InvalidArgument("--skeleton-map: the rig has no joint '" + it->second + "'");
        return j;
      }
      return FindRole(sk, pats, side, below);
    };
    GAITLIFT_ASSIGN_OR_RETURN(m.up_leg[side], pick("Hip", kThigh, -1));
    if (m.up_leg[side] < 0) {
      return InvalidArgument(std::string("the rig's ") + (side ? "right" : "left") +
                             " thigh joint is not known by name; give --skeleton-map LHip=...,LKnee=...,LAnkle=...");
    }
    GAITLIFT_ASSIGN_OR_RETURN(m.leg[side], pick("Knee", kShank, m.up_leg[side]));
    if (m.leg[side] < 0) {
      return InvalidArgument(std::string("the rig's ") + (side ? "right" : "left") + " shank joint (below " +
                             sk.joints[m.up_leg[side]].name + ") is not known by name; give --skeleton-map");
    }
    GAITLIFT_ASSIGN_OR_RETURN(m.foot[side], pick("Ankle", kFoot, m.leg[side]));
    if (m.foot[side] < 0 && !sk.IsLeaf(m.leg[side])) {
      // No foot below the shank: its first child is the ankle.
      m.foot[side] = sk.Children(m.leg[side]).front();
    }
    if (m.foot[side] >= 0) {
      GAITLIFT_ASSIGN_OR_RETURN(m.toe[side], pick("Toe", kToe, m.foot[side]));
    }
  }
  // The pelvis: the thighs' common ancestor.
  for (int p = sk.joints[m.up_leg[0]].parent; p >= 0; p = sk.joints[p].parent) {
    if (p == m.up_leg[1] || IsAncestor(sk, p, m.up_leg[1])) {
      m.pelvis = p;
      break;
    }
  }
  if (m.pelvis < 0) return InvalidArgument("the rig's thighs have no common parent (pelvis)");
  return m;
}

StatusOr<anim::AnimationClip> RetargetToRig(const JointTrajectories3d& t, const anim::Skeleton& sk, const RigMap& m,
                                            RetargetReport* report) {
  GAITLIFT_RETURN_IF_ERROR(sk.Validate());
  GAITLIFT_ASSIGN_OR_RETURN(BodyDimensions body, MeasureBody(t));
  *report = RetargetReport();
  const size_t n = t.num_frames(), J = sk.joints.size();
  std::vector<Eigen::Isometry3d> rest;
  anim::RestWorldTransforms(sk, &rest);
  auto ankle_rest = [&](int side) -> Eigen::Vector3d {
    return m.foot[side] >= 0 ? Eigen::Vector3d(rest[m.foot[side]].translation())
                             : Eigen::Vector3d(rest[m.leg[side]] * sk.joints[m.leg[side]].end_offset_m);
  };
  // Rest pelvis frame of the rig: x from right to left thigh, y up.
  const Eigen::Vector3d rig_left = (rest[m.up_leg[0]].translation() - rest[m.up_leg[1]].translation()).normalized();
  Eigen::Vector3d rig_up = Eigen::Vector3d::UnitY() - rig_left.y() * rig_left;
  rig_up.normalize();
  const Eigen::Matrix3d rig_pelvis = Axes(rig_left, rig_up);
  double rig_leg = 0;
  for (int s = 0; s < 2; ++s) {
    rig_leg += 0.5 * ((rest[m.leg[s]].translation() - rest[m.up_leg[s]].translation()).norm() +
                      (ankle_rest(s) - rest[m.leg[s]].translation()).norm());
  }
  const double scale = rig_leg / (body.thigh_m + body.shank_m);
  anim::AnimationClip clip;
  clip.frame_time_s = ClipFrameTime(t, &report->warnings);
  clip.root_translation_m.assign(n, Eigen::Vector3d::Zero());
  clip.local_rotation.assign(n, std::vector<Eigen::Quaterniond>(J));
  std::vector<Eigen::Matrix3d> world(J);
  std::vector<Eigen::Isometry3d> fk;
  for (size_t f = 0; f < n; ++f) {
    const Eigen::Vector3d lhip = t.at(f, Joint::kLHip), rhip = t.at(f, Joint::kRHip);
    if (!lhip.allFinite() || !rhip.allFinite()) return InvalidArgument("joints: frame " + std::to_string(t.frames[f]) + ": a hip is missing");
    const Eigen::Vector3d x = (lhip - rhip).normalized();
    Eigen::Vector3d y = Eigen::Vector3d::UnitY() - x.y() * x;
    y.normalize();
    const Eigen::Matrix3d turn = Axes(x, y) * rig_pelvis.transpose();
    // World rotations, parents first: driven joints aim, the rest keep their rest pose.
    for (size_t j = 0; j < J; ++j) {
      const int p = sk.joints[j].parent;
      const Eigen::Matrix3d rest_local = sk.joints[j].rest_rotation.toRotationMatrix();
      world[j] = p < 0 ? Eigen::Matrix3d(turn * rest[j].linear()) : Eigen::Matrix3d(world[p] * rest_local);
      if (static_cast<int>(j) == m.pelvis) world[j] = turn * rest[j].linear();
      for (int s = 0; s < 2; ++s) {
        const LegJoints lj = LegOf(static_cast<Side>(s));
        const Eigen::Vector3d hip = t.at(f, lj.hip), knee = t.at(f, lj.knee), ankle = t.at(f, lj.ankle);
        Eigen::Vector3d hinge = (knee - hip).cross(ankle - knee);
        if (hinge.norm() < 1e-6 * (knee - hip).norm() * (ankle - knee).norm()) hinge = x;
        if (hinge.dot(x) < 0) hinge = -hinge;
        if (static_cast<int>(j) == m.up_leg[s]) {
          const Eigen::Vector3d d = rest[m.leg[s]].translation() - rest[j].translation();
          world[j] = Aim(d, rig_left, knee - hip, hinge) * rest[j].linear();
        } else if (static_cast<int>(j) == m.leg[s]) {
          const Eigen::Vector3d d = ankle_rest(s) - rest[j].translation();
          world[j] = Aim(d, rig_left, ankle - knee, hinge) * rest[j].linear();
        } else if (static_cast<int>(j) == m.foot[s] && m.toe[s] >= 0 && t.has_joint[JointIndex(lj.toe)] &&
                   t.at(f, lj.toe).allFinite()) {
          const Eigen::Vector3d d = rest[m.toe[s]].translation() - rest[j].translation();
          world[j] = Aim(d, rig_left, t.at(f, lj.toe) - ankle, hinge) * rest[j].linear();
        } else if (static_cast<int>(j) == m.foot[s]) {
          world[j] = turn * rest[j].linear();  // A flat foot that turns with the pelvis.
        }
      }
    }
    for (size_t j = 0; j < J; ++j) {
      const int p = sk.joints[j].parent;
      const Eigen::Matrix3d local = p < 0 ? world[j] : Eigen::Matrix3d(world[p].transpose() * world[j]);
      clip.local_rotation[f][j] = Eigen::Quaterniond(local).normalized();
      if (f > 0 && clip.local_rotation[f][j].coeffs().dot(clip.local_rotation[f - 1][j].coeffs()) < 0) {
        clip.local_rotation[f][j].coeffs() *= -1.0;
      }
    }
    // Root: put the rig's mid-thigh where the subject's mid-hip is, scaled by leg length.
    anim::WorldTransforms(sk, clip, f, &fk);
    const Eigen::Vector3d mid = 0.5 * (fk[m.up_leg[0]].translation() + fk[m.up_leg[1]].translation());
    clip.root_translation_m[f] = scale * 0.5 * (lhip + rhip) - mid;
  }
  report->frames = n;
  GAITLIFT_RETURN_IF_ERROR(clip.Validate(sk));
  return clip;
}

}  // namespace gaitlift::retarget
