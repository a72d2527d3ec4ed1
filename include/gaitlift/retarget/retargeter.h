// From 3D joint trajectories to an animated avatar skeleton.
//
// The default avatar is a full biped (hips, spine chain, neck, head, arms,
// legs, feet, toes) in a T-pose rest, facing +Z with its left at +X, +Y up,
// sized to the subject: the leg bones take the reconstructed limb lengths,
// so its hip, knee, ankle and toe joints land on the reconstructed points.
// Bone axes in the rest pose are the world axes; every bone points from its
// joint to its child. Retargeting gives per frame: root translation = mid-hip,
// pelvis orientation from the hip line and gravity, hip rotations, a pure
// knee hinge about the leg plane's normal, and the ankle aiming the toe. The
// upper body keeps a natural rest (arms down), optionally swinging the arms
// counter to the legs.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "gaitlift/anim/skeleton.h"
#include "gaitlift/core/types.h"

namespace gaitlift::retarget {

enum class NamePreset { kMixamo, kMixamoRig, kCmu };
StatusOr<NamePreset> ParseNamePreset(const std::string& name);

// Measured from the trajectories (medians over frames).
struct BodyDimensions {
  double thigh_m = 0.44, shank_m = 0.43;
  double half_pelvis_m = 0.09;
  double toe_m = 0.15;  // Ankle to toe joint.
  bool has_toe = false;
  // Height of the toe joint (or, without toes, the ankle) above the floor
  // when the foot is down: the toe tip (End Site) reaches down by this much,
  // so the avatar's sole meets the floor in stance.
  double stance_toe_height_m = 0.03;
};
StatusOr<BodyDimensions> MeasureBody(const JointTrajectories3d& joints);

// The default skeleton and the indices of the joints retargeting drives.
struct Avatar {
  anim::Skeleton skeleton;
  int hips = 0;
  int up_leg[2] = {-1, -1}, leg[2] = {-1, -1}, foot[2] = {-1, -1}, toe[2] = {-1, -1};
  int arm[2] = {-1, -1};
};
Avatar MakeDefaultAvatar(const BodyDimensions& body, NamePreset names);

struct RetargetOptions {
  bool arm_swing = false;        // Swing the arms counter to the legs.
  double arm_swing_gain = 0.6;   // Arm swing per radian of the opposite hip's flexion.
};

struct RetargetReport {
  size_t frames = 0;
  double max_joint_error_m = 0.0;  // Largest distance of a skeleton joint from its input point.
  std::vector<std::array<bool, 2>> contact;  // Per frame: left, right foot planted (DetectFootContacts).
  size_t locked_runs = 0;                    // Stance phases whose foot a rig holds still.
  std::vector<std::string> warnings;
};

// Feet planted, per frame (left, right): the ankle within 6 % of the leg
// length of its low (the 5th percentile of its height) and moving across
// the floor slower than 0.6 leg lengths per second; runs and gaps shorter
// than 0.08 s are dropped and closed. A foot on a treadmill's belt moves,
// so it is never planted. Missing ankles are not planted.
std::vector<std::array<bool, 2>> DetectFootContacts(const JointTrajectories3d& joints, double frame_time_s);

// Frame time of a clip made from `joints`: the median time step per frame,
// or 1/30 s (with a warning) when the joints have no times.
double ClipFrameTime(const JointTrajectories3d& joints, std::vector<std::string>* warnings);

// Needs both legs' hip, knee and ankle in every frame (the reconstruction fills them).
StatusOr<anim::AnimationClip> RetargetToAvatar(const JointTrajectories3d& joints, const Avatar& avatar,
                                               const RetargetOptions& options, RetargetReport* report);

// The world positions of the avatar's leg joints (and mid-hip) per frame, as
// a joints CSV with the frames and times of `like`.
JointTrajectories3d AvatarJoints(const Avatar& avatar, const anim::AnimationClip& clip, const JointTrajectories3d& like);

}  // namespace gaitlift::retarget

namespace gaitlift::retarget {

// The joints of a loaded rig that retargeting drives, found by name: the
// thigh, shank and foot (or, where the rig's foot is no child of the shank
// as in IK rigs, the shank's tip) and toe of each side; the pelvis is the
// thighs' common parent. An IK rig's foot target (a foot bone that is not
// below the shank, or an *IK* foot) and its knee's pole target are found
// too. Names of Mixamo (with or without "mixamorig:"), CMU BVH and ASF,
// Reallusion CC, Bandai-Namco, Rigify, RobotExpressive and CesiumMan are
// known; `joint_map` ("LHip=thigh_l,LKnee=calf_l,LAnkle=foot_l,...")
// overrides them.
struct RigMap {
  int pelvis = -1;
  int up_leg[2] = {-1, -1}, leg[2] = {-1, -1};
  int foot[2] = {-1, -1};     // -1: the shank's tip is the ankle.
  int toe[2] = {-1, -1};      // Optional.
  int ik_foot[2] = {-1, -1};  // Optional: a foot target moved to the ankle.
  int pole[2] = {-1, -1};     // Optional: a knee's pole target, kept in front of the knee.
};
StatusOr<RigMap> MapRig(const anim::Skeleton& rig, const std::string& joint_map);

// Drives the rig's legs by two-bone IK on its own chains: its root moves
// with the subject's mid-hip scaled by leg length (rig's over subject's),
// its pelvis turns with the subject's, each ankle lands where the subject's
// is (the step from the hip, scaled), the knee bending in the plane and to
// the side the subject's does, and the foot aims at the toe when both are
// tracked (else it stays flat and turns with the pelvis). IK foot targets
// follow the ankle and pole targets the knee (as per-frame offsets of the
// clip); every other joint keeps its rest pose relative to its parent.
StatusOr<anim::AnimationClip> RetargetToRig(const JointTrajectories3d& joints, const anim::Skeleton& rig,
                                            const RigMap& map, RetargetReport* report);

}  // namespace gaitlift::retarget
