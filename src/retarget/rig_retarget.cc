#include <algorithm>
#include <cmath>
#include <map>

#include "gaitlift/retarget/retargeter.h"
#include "knee_hinge.h"

namespace gaitlift::retarget {
namespace {

std::string Key(const std::string& name) {
  std::string n = name;
  const size_t colon = n.rfind(':');
  if (colon != std::string::npos) n = n.substr(colon + 1);
  std::string out;
  for (char c : n) out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  // Rigify's deform bones (DEF-thigh.L): the name without the prefix.
  if (out.rfind("def-", 0) == 0 || out.rfind("def_", 0) == 0) out = out.substr(4);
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

// IK foot targets and knee pole targets of artists' rigs (Rigify, Blender's and Maya's conventions).
const std::vector<std::string> kFootIk = {"{side}footik", "footik{s}",   "footik_{s}",         "foot_ik_{s}",
                                          "foot_ik.{s}",  "ik_foot_{s}", "ikfoot{s}",          "{s}_foot_ik",
                                          "ik_foot.{s}",  "{side}legik", "legik{s}",           "leg_ik_{s}",
                                          "{s}_leg_ik",   "ik_leg_{s}",  "{side}footik_target"};
const std::vector<std::string> kPole = {
    "poletarget{s}",  "poletarget_{s}",      "{side}poletarget", "{side}pole",    "pole_{s}",         "{s}_pole",
    "knee_pole_{s}",  "{s}_knee_pole",       "pole.{s}",         "kneetarget{s}", "{side}kneetarget", "knee_target_{s}",
    "{side}kneepole", "thigh_ik_target_{s}", "knee_ik_pole_{s}"};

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
    // An IK rig: a foot bone elsewhere (parented to the root), or one named as an IK target.
    const auto not_leg = [&](int j) {
      return j >= 0 && j != m.up_leg[side] && j != m.leg[side] && j != m.foot[side] &&
             !IsAncestor(sk, m.up_leg[side], j);
    };
    int ik = FindRole(sk, kFootIk, side, -1);
    if (!not_leg(ik) && m.foot[side] < 0) ik = FindRole(sk, kFoot, side, -1);
    if (not_leg(ik)) {
      m.ik_foot[side] = ik;
      if (m.toe[side] < 0) m.toe[side] = FindRole(sk, kToe, side, ik);
    }
    const int pole = FindRole(sk, kPole, side, -1);
    if (not_leg(pole) && pole != m.ik_foot[side]) m.pole[side] = pole;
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
  double rig_leg = 0, thigh[2], shank[2];
  for (int s = 0; s < 2; ++s) {
    thigh[s] = (rest[m.leg[s]].translation() - rest[m.up_leg[s]].translation()).norm();
    shank[s] = (ankle_rest(s) - rest[m.leg[s]].translation()).norm();
    rig_leg += 0.5 * (thigh[s] + shank[s]);
  }
  const double scale = rig_leg / (body.thigh_m + body.shank_m);
  anim::AnimationClip clip;
  clip.frame_time_s = ClipFrameTime(t, &report->warnings);
  clip.root_translation_m.assign(n, Eigen::Vector3d::Zero());
  clip.local_rotation.assign(n, std::vector<Eigen::Quaterniond>(J));
  for (int s = 0; s < 2; ++s) {
    for (int j : {m.ik_foot[s], m.pole[s]}) {
      if (j > 0) clip.joint_offset_m[j].assign(n, sk.joints[j].rest_offset_m);
    }
  }
  std::vector<Eigen::Matrix3d> world(J);
  std::vector<Eigen::Isometry3d> fk;
  // World rotations, parents first: the root and pelvis turn with the subject, the legs aim where
  // `aim[s]` says (unset: rest pose), the rest keep their rest pose relative to their parents.
  struct LegAim {
    bool set = false;
    Eigen::Vector3d knee_dir, ankle_dir, hinge;
  };
  // The turn about the vertical of the rig's rest heading to the pelvis's at `turn`.
  const Eigen::Vector3d rig_forward = rig_pelvis.col(2);
  auto heading = [&](const Eigen::Matrix3d& turn) {
    const Eigen::Vector3d fwd = turn * rig_forward;
    return std::atan2(fwd.x(), fwd.z()) - std::atan2(rig_forward.x(), rig_forward.z());
  };
  std::vector<std::array<double, 2>> foot_yaw;  // Per frame and side, once the stance phases are known.
  auto pose = [&](size_t f, const Eigen::Matrix3d& turn, const LegAim* aim) {
    for (size_t j = 0; j < J; ++j) {
      const int p = sk.joints[j].parent;
      const Eigen::Matrix3d rest_local = sk.joints[j].rest_rotation.toRotationMatrix();
      world[j] = p < 0 ? Eigen::Matrix3d(turn * rest[j].linear()) : Eigen::Matrix3d(world[p] * rest_local);
      if (static_cast<int>(j) == m.pelvis) world[j] = turn * rest[j].linear();
      for (int s = 0; s < 2; ++s) {
        const LegJoints lj = LegOf(static_cast<Side>(s));
        const bool toe = m.toe[s] >= 0 && t.has_joint[JointIndex(lj.toe)] && t.at(f, lj.toe).allFinite();
        const int foot = static_cast<int>(j) == m.foot[s]      ? m.foot[s]
                         : static_cast<int>(j) == m.ik_foot[s] ? m.ik_foot[s]
                                                               : -1;
        if (aim[s].set && static_cast<int>(j) == m.up_leg[s]) {
          const Eigen::Vector3d d = rest[m.leg[s]].translation() - rest[j].translation();
          world[j] = Aim(d, rig_left, aim[s].knee_dir, aim[s].hinge) * rest[j].linear();
        } else if (aim[s].set && static_cast<int>(j) == m.leg[s]) {
          world[j] =
              Aim(ankle_rest(s) - rest[j].translation(), rig_left, aim[s].ankle_dir, aim[s].hinge) * rest[j].linear();
        } else if (foot >= 0 && toe) {
          const Eigen::Vector3d d = rest[m.toe[s]].translation() - rest[foot].translation();
          world[j] = Aim(d, rig_left, t.at(f, lj.toe) - t.at(f, lj.ankle), aim[s].hinge) * rest[j].linear();
        } else if (foot >= 0) {
          // A flat foot, level, heading where the pelvis does (held still while planted).
          const double yaw = foot_yaw.empty() ? heading(turn) : foot_yaw[f][s];
          world[j] = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix() * rest[j].linear();
        }
      }
    }
    for (size_t j = 0; j < J; ++j) {
      const int p = sk.joints[j].parent;
      const Eigen::Matrix3d local = p < 0 ? world[j] : Eigen::Matrix3d(world[p].transpose() * world[j]);
      clip.local_rotation[f][j] = Eigen::Quaterniond(local).normalized();
    }
  };
  // First the pose above the legs, which places the root: the rig's mid-thigh where the subject's mid-hip is,
  // scaled; and from it each ankle's target, the subject's step from the hip (scaled).
  std::vector<Eigen::Matrix3d> turns(n);
  std::vector<std::array<Eigen::Vector3d, 2>> hips_w(n), targets(n);
  for (size_t f = 0; f < n; ++f) {
    const Eigen::Vector3d lhip = t.at(f, Joint::kLHip), rhip = t.at(f, Joint::kRHip);
    if (!lhip.allFinite() || !rhip.allFinite())
      return InvalidArgument("joints: frame " + std::to_string(t.frames[f]) + ": a hip is missing");
    const Eigen::Vector3d x = (lhip - rhip).normalized();
    Eigen::Vector3d y = Eigen::Vector3d::UnitY() - x.y() * x;
    y.normalize();
    turns[f] = Axes(x, y) * rig_pelvis.transpose();
    LegAim rest_legs[2];
    pose(f, turns[f], rest_legs);
    anim::WorldTransforms(sk, clip, f, &fk);
    const Eigen::Vector3d mid = 0.5 * (fk[m.up_leg[0]].translation() + fk[m.up_leg[1]].translation());
    clip.root_translation_m[f] = scale * 0.5 * (lhip + rhip) - mid;
    for (int s = 0; s < 2; ++s) {
      const LegJoints lj = LegOf(static_cast<Side>(s));
      hips_w[f][s] = fk[m.up_leg[s]].translation() + clip.root_translation_m[f];
      targets[f][s] = hips_w[f][s] + scale * (t.at(f, lj.ankle) - t.at(f, lj.hip));
    }
  }
  // Feet planted in stance: over each contact run the ankle's target holds one place (the run's mean across
  // the floor, the side's median stance height, which no frame goes below) and the foot one heading, easing in
  // and out over 0.1 s either side.
  report->contact = DetectFootContacts(t, clip.frame_time_s);
  foot_yaw.resize(n);
  for (size_t f = 0; f < n; ++f) foot_yaw[f] = {heading(turns[f]), heading(turns[f])};
  const int ease = std::max(1, static_cast<int>(std::lround(0.1 / clip.frame_time_s)));
  std::vector<std::array<double, 2>> held(n, {0.0, 0.0});  // How much each target is held (0: free).
  double floor_y[2] = {-INFINITY, -INFINITY};              // Each side's planted height.
  for (int s = 0; s < 2; ++s) {
    std::vector<double> stance_y;
    for (size_t f = 0; f < n; ++f) {
      if (report->contact[f][s]) stance_y.push_back(targets[f][s].y());
    }
    if (stance_y.empty()) continue;
    std::nth_element(stance_y.begin(), stance_y.begin() + stance_y.size() / 2, stance_y.end());
    floor_y[s] = stance_y[stance_y.size() / 2];
    std::vector<Eigen::Vector3d> lock(n);
    std::vector<double> weight(n, 0.0), lock_yaw(n, 0.0);
    for (size_t f = 0; f < n;) {
      if (!report->contact[f][s]) {
        ++f;
        continue;
      }
      size_t e = f;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      double cos_sum = 0, sin_sum = 0;  // The foot's heading: the run's mean on the circle.
      for (; e < n && report->contact[e][s]; ++e) {
        mean += targets[e][s];
        cos_sum += std::cos(foot_yaw[e][s]);
        sin_sum += std::sin(foot_yaw[e][s]);
      }
      mean /= static_cast<double>(e - f);
      const double yaw = std::atan2(sin_sum, cos_sum);
      mean.y() = floor_y[s];
      ++report->locked_runs;
      const long long lo = static_cast<long long>(f) - ease, hi = static_cast<long long>(e) - 1 + ease;
      for (long long k = std::max(0LL, lo); k <= std::min(hi, static_cast<long long>(n) - 1); ++k) {
        const long long d = k < static_cast<long long>(f)    ? static_cast<long long>(f) - k
                            : k >= static_cast<long long>(e) ? k - static_cast<long long>(e) + 1
                                                             : 0;
        const double u = 1.0 - static_cast<double>(d) / (ease + 1);
        const double w = u * u * (3 - 2 * u);  // Smoothstep.
        if (w > weight[k]) {
          weight[k] = w;
          lock[k] = mean;
          lock_yaw[k] = yaw;
        }
      }
      f = e;
    }
    for (size_t f = 0; f < n; ++f) {
      if (weight[f] > 0) targets[f][s] += weight[f] * (lock[f] - targets[f][s]);
      held[f][s] = weight[f];
    }
    for (size_t f = 0; f < n; ++f) {
      if (weight[f] > 0) foot_yaw[f][s] += weight[f] * std::remainder(lock_yaw[f] - foot_yaw[f][s], 2 * M_PI);
    }
  }
  // Where a planted foot is out of the leg's reach (late stance: the hip has moved on, the foot has not), the
  // pelvis sinks until it is in reach, eased over 0.1 s either side, rather than the foot sliding.
  std::vector<double> sink(n, 0.0);
  for (size_t f = 0; f < n; ++f) {
    for (int s = 0; s < 2; ++s) {
      const Eigen::Vector3d r = targets[f][s] - hips_w[f][s];
      const double limit = 0.999 * (thigh[s] + shank[s]), across2 = r.x() * r.x() + r.z() * r.z();
      if (r.norm() <= limit || r.y() >= 0 || across2 >= limit * limit) continue;
      sink[f] = std::max(sink[f], -r.y() - std::sqrt(limit * limit - across2));
    }
  }
  std::vector<double> widened(n, 0.0);
  for (size_t f = 0; f < n; ++f) {
    for (size_t k = f > static_cast<size_t>(ease) ? f - ease : 0; k < std::min(n, f + ease + 1); ++k) {
      widened[f] = std::max(widened[f], sink[k]);
    }
  }
  for (size_t f = 0; f < n; ++f) {
    double sum = 0;
    int count = 0;
    for (size_t k = f > static_cast<size_t>(ease) ? f - ease : 0; k < std::min(n, f + ease + 1); ++k, ++count)
      sum += widened[k];
    const double down = std::max(sink[f], sum / count);
    clip.root_translation_m[f].y() -= down;
    for (int s = 0; s < 2; ++s) {
      hips_w[f][s].y() -= down;
      targets[f][s].y() -= down * (1.0 - held[f][s]);  // A swinging foot goes with the pelvis.
      // Never below the planted height: a swinging ankle passes lower than the stance median would allow a
      // rig's own (longer, flat) foot.
      targets[f][s].y() = std::max(targets[f][s].y(), floor_y[s]);
    }
  }
  for (size_t f = 0; f < n; ++f) {
    const Eigen::Matrix3d& turn = turns[f];
    const Eigen::Vector3d x = turn * rig_left;
    // Two-bone IK on the rig's own chain.
    Eigen::Vector3d knee_w[2], ankle_w[2];
    LegAim aim[2];
    for (int s = 0; s < 2; ++s) {
      const LegJoints lj = LegOf(static_cast<Side>(s));
      const Eigen::Vector3d hip = t.at(f, lj.hip), knee = t.at(f, lj.knee), ankle = t.at(f, lj.ankle);
      const Eigen::Vector3d hinge = KneeHinge(hip, knee, ankle, x);
      const Eigen::Vector3d& hip_w = hips_w[f][s];
      const Eigen::Vector3d reach = targets[f][s] - hip_w;
      const Eigen::Vector3d u = reach.normalized();
      const double a = thigh[s], b = shank[s];
      const double d = std::clamp(reach.norm(), std::abs(a - b) * 1.001 + 1e-9, (a + b) * 0.99999);
      // The knee: in the plane of the reach and the subject's knee, on its side of the hip-ankle line.
      Eigen::Vector3d v = (knee - hip) - (knee - hip).dot(u) * u;
      const Eigen::Vector3d forward = turn * rig_pelvis.col(2);
      if (v.norm() < 1e-9 * (knee - hip).norm()) v = forward - forward.dot(u) * u;
      v.normalize();
      const double along = (a * a - b * b + d * d) / (2 * d);
      const double off = std::sqrt(std::max(a * a - along * along, 0.0));
      knee_w[s] = hip_w + along * u + off * v;
      ankle_w[s] = hip_w + d * u;
      aim[s] = {true, knee_w[s] - hip_w, ankle_w[s] - knee_w[s], hinge};
    }
    pose(f, turn, aim);
    for (size_t j = 0; j < J && f > 0; ++j) {
      if (clip.local_rotation[f][j].coeffs().dot(clip.local_rotation[f - 1][j].coeffs()) < 0) {
        clip.local_rotation[f][j].coeffs() *= -1.0;
      }
    }
    // IK targets: the foot target where the ankle is (with its rest offset from the shank's tip, turned as the
    // foot), the pole target in front of the knee (its rest offset turned with the thigh).
    anim::WorldTransforms(sk, clip, f, &fk);
    for (int s = 0; s < 2; ++s) {
      const auto place = [&](int j, const Eigen::Vector3d& at) {
        const int p = sk.joints[j].parent;
        clip.joint_offset_m[j][f] = fk[p].inverse() * at;
      };
      const Eigen::Matrix3d foot_turn = Eigen::AngleAxisd(foot_yaw[f][s], Eigen::Vector3d::UnitY()).toRotationMatrix();
      if (m.ik_foot[s] > 0)
        place(m.ik_foot[s], ankle_w[s] + foot_turn * (rest[m.ik_foot[s]].translation() - ankle_rest(s)));
      if (m.pole[s] > 0) {
        const Eigen::Matrix3d swing = world[m.up_leg[s]] * rest[m.up_leg[s]].linear().transpose();
        place(m.pole[s], knee_w[s] + swing * (rest[m.pole[s]].translation() - rest[m.leg[s]].translation()));
      }
    }
  }
  report->frames = n;
  GAITLIFT_RETURN_IF_ERROR(clip.Validate(sk));
  return clip;
}

}  // namespace gaitlift::retarget
