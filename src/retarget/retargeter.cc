#include "gaitlift/retarget/retargeter.h"

#include <algorithm>
#include <cmath>

#include "gaitlift/core/units.h"
#include "knee_hinge.h"

namespace gaitlift::retarget {
namespace {

double MedianDistance(const JointTrajectories3d& t, Joint a, Joint b) {
  std::vector<double> d;
  for (size_t f = 0; f < t.num_frames(); ++f) {
    const Eigen::Vector3d& p = t.at(f, a);
    const Eigen::Vector3d& q = t.at(f, b);
    if (p.allFinite() && q.allFinite()) d.push_back((p - q).norm());
  }
  if (d.empty()) return kNaN;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

bool Present(const JointTrajectories3d& t, Joint j) { return t.has_joint[JointIndex(j)]; }

// Rotation whose columns are the given orthonormal axes.
Eigen::Matrix3d FromAxes(const Eigen::Vector3d& x, const Eigen::Vector3d& y, const Eigen::Vector3d& z) {
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return R;
}

// A world rotation taking the bone's rest direction (local -Y) to `dir`,
// with its local X as close as possible to `hinge`.
Eigen::Matrix3d AimDown(const Eigen::Vector3d& dir, const Eigen::Vector3d& hinge) {
  const Eigen::Vector3d y = -dir.normalized();
  Eigen::Vector3d x = hinge - hinge.dot(y) * y;
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX() - y.x() * y;
  x.normalize();
  return FromAxes(x, y, x.cross(y));
}

}  // namespace

double ClipFrameTime(const JointTrajectories3d& t, std::vector<std::string>* warnings) {
  std::vector<double> dts;
  for (size_t f = 1; f < t.num_frames(); ++f) {
    if (std::isfinite(t.times_s[f]) && std::isfinite(t.times_s[f - 1])) {
      dts.push_back((t.times_s[f] - t.times_s[f - 1]) / static_cast<double>(t.frames[f] - t.frames[f - 1]));
    }
  }
  if (dts.empty()) {
    if (warnings) warnings->push_back("joints have no times: 30 frames/s assumed");
    return 1.0 / 30.0;
  }
  std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
  return dts[dts.size() / 2];
}

std::vector<std::array<bool, 2>> DetectFootContacts(const JointTrajectories3d& t, double frame_time_s) {
  const size_t n = t.num_frames();
  std::vector<std::array<bool, 2>> out(n, {false, false});
  auto body = MeasureBody(t);
  if (!body.ok() || n < 3 || !(frame_time_s > 0)) return out;
  const double leg = body->thigh_m + body->shank_m;
  const int shortest = std::max(1, static_cast<int>(std::lround(0.08 / frame_time_s)));
  for (int s = 0; s < 2; ++s) {
    const Joint ankle = LegOf(static_cast<Side>(s)).ankle;
    std::vector<double> heights;
    for (size_t f = 0; f < n; ++f) {
      if (t.at(f, ankle).allFinite()) heights.push_back(t.at(f, ankle).y());
    }
    if (heights.size() < 3) continue;
    std::nth_element(heights.begin(), heights.begin() + heights.size() / 20, heights.end());
    const double low = heights[heights.size() / 20];
    std::vector<bool> down(n, false);
    for (size_t f = 0; f < n; ++f) {
      const size_t a = f > 0 ? f - 1 : f, b = f + 1 < n ? f + 1 : f;
      const Eigen::Vector3d pa = t.at(a, ankle), pb = t.at(b, ankle), p = t.at(f, ankle);
      if (!p.allFinite() || !pa.allFinite() || !pb.allFinite()) continue;
      const double speed = std::hypot(pb.x() - pa.x(), pb.z() - pa.z()) / (static_cast<double>(b - a) * frame_time_s);
      down[f] = p.y() < low + 0.06 * leg && speed < 0.6 * leg;
    }
    // Close short gaps, then drop short runs.
    for (bool value : {true, false}) {
      size_t f = 0;
      while (f < n) {
        size_t e = f;
        while (e < n && down[e] == down[f]) ++e;
        const bool inner = f > 0 && e < n;
        if (down[f] != value && inner && static_cast<int>(e - f) < shortest) {
          for (size_t k = f; k < e; ++k) down[k] = value;
        }
        f = e;
      }
    }
    for (size_t f = 0; f < n; ++f) out[f][s] = down[f];
  }
  return out;
}

StatusOr<BodyDimensions> MeasureBody(const JointTrajectories3d& t) {
  for (Joint j : {Joint::kLHip, Joint::kLKnee, Joint::kLAnkle, Joint::kRHip, Joint::kRKnee, Joint::kRAnkle}) {
    if (!Present(t, j)) {
      return InvalidArgument("joints: retargeting needs hip, knee and ankle of both legs; column " +
                             std::string(JointName(j)) + " is missing");
    }
  }
  BodyDimensions b;
  b.thigh_m = 0.5 * (MedianDistance(t, Joint::kLHip, Joint::kLKnee) + MedianDistance(t, Joint::kRHip, Joint::kRKnee));
  b.shank_m = 0.5 * (MedianDistance(t, Joint::kLKnee, Joint::kLAnkle) + MedianDistance(t, Joint::kRKnee, Joint::kRAnkle));
  b.half_pelvis_m = 0.5 * MedianDistance(t, Joint::kLHip, Joint::kRHip);
  b.has_toe = Present(t, Joint::kLToe) && Present(t, Joint::kRToe);
  if (b.has_toe) {
    b.toe_m = 0.5 * (MedianDistance(t, Joint::kLAnkle, Joint::kLToe) + MedianDistance(t, Joint::kRAnkle, Joint::kRToe));
  } else {
    b.toe_m = 0.17 * (b.thigh_m + b.shank_m);
  }
  std::vector<double> lows;
  const Joint foot_l = b.has_toe ? Joint::kLToe : Joint::kLAnkle, foot_r = b.has_toe ? Joint::kRToe : Joint::kRAnkle;
  for (size_t f = 0; f < t.num_frames(); ++f) {
    const double low = std::min(t.at(f, foot_l).y(), t.at(f, foot_r).y());
    if (std::isfinite(low)) lows.push_back(low);
  }
  if (!lows.empty()) {
    std::nth_element(lows.begin(), lows.begin() + static_cast<long>(lows.size() / 20), lows.end());
    b.stance_toe_height_m = std::clamp(lows[lows.size() / 20], 0.0, 0.5 * (b.thigh_m + b.shank_m));
  }
  if (!(b.thigh_m > 0) || !(b.shank_m > 0) || !(b.half_pelvis_m > 0) || !std::isfinite(b.toe_m)) {
    return InvalidArgument("joints: the legs have no length (hip, knee and ankle coincide or are missing in every frame)");
  }
  return b;
}

StatusOr<anim::AnimationClip> RetargetToAvatar(const JointTrajectories3d& t, const Avatar& a,
                                               const RetargetOptions& options, RetargetReport* report) {
  GAITLIFT_RETURN_IF_ERROR(t.Validate());
  GAITLIFT_RETURN_IF_ERROR(a.skeleton.Validate());
  *report = RetargetReport();
  const size_t n = t.num_frames();
  if (n == 0) return InvalidArgument("joints: no frames");
  anim::AnimationClip clip;
  clip.frame_time_s = ClipFrameTime(t, &report->warnings);
  const size_t J = a.skeleton.joints.size();
  clip.root_translation_m.resize(n);
  clip.local_rotation.assign(n, std::vector<Eigen::Quaterniond>(J, Eigen::Quaterniond::Identity()));
  const bool toes = Present(t, Joint::kLToe) && Present(t, Joint::kRToe);
  const Eigen::Vector3d toe_rest = a.skeleton.joints[a.toe[0]].rest_offset_m.normalized();
  std::vector<Eigen::Isometry3d> world;

  for (size_t f = 0; f < n; ++f) {
    for (Joint j : {Joint::kLHip, Joint::kLKnee, Joint::kLAnkle, Joint::kRHip, Joint::kRKnee, Joint::kRAnkle}) {
      if (!t.at(f, j).allFinite()) {
        return InvalidArgument("joints: frame " + std::to_string(t.frames[f]) + ": " + std::string(JointName(j)) +
                               " is missing; retargeting needs every leg joint in every frame");
      }
    }
    const Eigen::Vector3d lhip = t.at(f, Joint::kLHip), rhip = t.at(f, Joint::kRHip);
    // Pelvis: x along the hip line (to the left), y up as far as the hips allow, z forward.
    Eigen::Vector3d x = (lhip - rhip).normalized();
    Eigen::Vector3d y = Eigen::Vector3d::UnitY() - x.y() * x;
    y.normalize();
    const Eigen::Matrix3d pelvis = FromAxes(x, y, x.cross(y));
    clip.root_translation_m[f] = 0.5 * (lhip + rhip) - a.skeleton.joints[a.hips].rest_offset_m;
    std::vector<Eigen::Matrix3d> rot_world(J, Eigen::Matrix3d::Identity());
    rot_world[a.hips] = pelvis;
    double hip_flexion[2] = {0, 0};
    for (int s = 0; s < 2; ++s) {
      const LegJoints lj = LegOf(static_cast<Side>(s));
      const Eigen::Vector3d hip = t.at(f, lj.hip), knee = t.at(f, lj.knee), ankle = t.at(f, lj.ankle);
      const Eigen::Vector3d hinge = KneeHinge(hip, knee, ankle, x);
      const Eigen::Matrix3d thigh = AimDown(knee - hip, hinge);
      const Eigen::Matrix3d shank = AimDown(ankle - knee, hinge);
      Eigen::Matrix3d foot;
      if (toes && t.at(f, lj.toe).allFinite()) {
        // Aim the rest toe offset at the toe, keeping the foot's x near the hinge.
        const Eigen::Vector3d d = (t.at(f, lj.toe) - ankle).normalized();
        Eigen::Vector3d fx = hinge - hinge.dot(d) * d;
        fx.normalize();
        const Eigen::Matrix3d world_axes = FromAxes(fx, d, fx.cross(d));
        const Eigen::Vector3d rx = Eigen::Vector3d::UnitX();
        const Eigen::Matrix3d rest_axes = FromAxes(rx, toe_rest, rx.cross(toe_rest));
        foot = world_axes * rest_axes.transpose();
      } else {
        foot = pelvis;  // Flat foot facing the way the pelvis faces.
      }
      rot_world[a.up_leg[s]] = thigh;
      rot_world[a.leg[s]] = shank;
      rot_world[a.foot[s]] = foot;
      rot_world[a.toe[s]] = foot;
      const Eigen::Vector3d d = pelvis.transpose() * (knee - hip).normalized();
      hip_flexion[s] = std::atan2(d.z(), -d.y());
    }
    // Upper body: the spine follows the pelvis; arms hang down, optionally swinging.
    for (size_t j = 1; j < J; ++j) {
      const int p = a.skeleton.joints[j].parent;
      const bool leg_joint = std::find(std::begin(a.up_leg), std::end(a.up_leg), static_cast<int>(j)) != std::end(a.up_leg) ||
                             std::find(std::begin(a.leg), std::end(a.leg), static_cast<int>(j)) != std::end(a.leg) ||
                             std::find(std::begin(a.foot), std::end(a.foot), static_cast<int>(j)) != std::end(a.foot) ||
                             std::find(std::begin(a.toe), std::end(a.toe), static_cast<int>(j)) != std::end(a.toe);
      if (leg_joint) continue;
      Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
      for (int s = 0; s < 2; ++s) {
        if (static_cast<int>(j) != a.arm[s]) continue;
        const double down = DegToRad((s == 0 ? -1.0 : 1.0) * 80.0);
        const double swing = options.arm_swing ? -options.arm_swing_gain * hip_flexion[1 - s] : 0.0;
        local = (Eigen::AngleAxisd(swing, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(down, Eigen::Vector3d::UnitZ()))
                    .toRotationMatrix();
      }
      rot_world[j] = rot_world[p] * local;
    }
    for (size_t j = 0; j < J; ++j) {
      const int p = a.skeleton.joints[j].parent;
      const Eigen::Matrix3d local = p < 0 ? rot_world[j] : Eigen::Matrix3d(rot_world[p].transpose() * rot_world[j]);
      clip.local_rotation[f][j] = Eigen::Quaterniond(local).normalized();
    }
    // How far the sized skeleton is from the input points.
    anim::WorldTransforms(a.skeleton, clip, f, &world);
    for (int s = 0; s < 2; ++s) {
      const LegJoints lj = LegOf(static_cast<Side>(s));
      report->max_joint_error_m = std::max({report->max_joint_error_m,
                                            (world[a.up_leg[s]].translation() - t.at(f, lj.hip)).norm(),
                                            (world[a.leg[s]].translation() - t.at(f, lj.knee)).norm(),
                                            (world[a.foot[s]].translation() - t.at(f, lj.ankle)).norm()});
    }
  }
  // Quaternions in one hemisphere from frame to frame.
  for (size_t f = 1; f < n; ++f) {
    for (size_t j = 0; j < J; ++j) {
      if (clip.local_rotation[f][j].coeffs().dot(clip.local_rotation[f - 1][j].coeffs()) < 0) {
        clip.local_rotation[f][j].coeffs() *= -1.0;
      }
    }
  }
  report->frames = n;
  report->contact = DetectFootContacts(t, clip.frame_time_s);
  GAITLIFT_RETURN_IF_ERROR(clip.Validate(a.skeleton));
  return clip;
}

JointTrajectories3d AvatarJoints(const Avatar& a, const anim::AnimationClip& clip, const JointTrajectories3d& like) {
  JointTrajectories3d out;
  out.Resize(clip.num_frames());
  for (Joint j : {Joint::kLHip, Joint::kLKnee, Joint::kLAnkle, Joint::kLToe, Joint::kRHip, Joint::kRKnee,
                  Joint::kRAnkle, Joint::kRToe, Joint::kMidHip}) {
    out.has_joint[JointIndex(j)] = true;
  }
  std::vector<Eigen::Isometry3d> world;
  for (size_t f = 0; f < clip.num_frames(); ++f) {
    out.frames[f] = f < like.num_frames() ? like.frames[f] : static_cast<long long>(f);
    out.times_s[f] = f < like.num_frames() ? like.times_s[f] : static_cast<double>(f) * clip.frame_time_s;
    anim::WorldTransforms(a.skeleton, clip, f, &world);
    for (int s = 0; s < 2; ++s) {
      const LegJoints lj = LegOf(static_cast<Side>(s));
      out.at(f, lj.hip) = world[a.up_leg[s]].translation();
      out.at(f, lj.knee) = world[a.leg[s]].translation();
      out.at(f, lj.ankle) = world[a.foot[s]].translation();
      out.at(f, lj.toe) = world[a.toe[s]].translation();
    }
    out.at(f, Joint::kMidHip) = world[a.hips].translation();
  }
  out.normalised = like.normalised;
  return out;
}

}  // namespace gaitlift::retarget
