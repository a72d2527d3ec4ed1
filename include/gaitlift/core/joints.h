// The joint vocabulary shared by tracks, 3D trajectories and file headers.
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace gaitlift {

// Joints gaitlift tracks and reconstructs. Hip, knee and ankle of a leg are
// required for that leg; heel, toe and MidHip are optional.
enum class Joint : int {
  kLHip = 0,
  kLKnee,
  kLAnkle,
  kLHeel,
  kLToe,
  kRHip,
  kRKnee,
  kRAnkle,
  kRHeel,
  kRToe,
  kMidHip,
};
inline constexpr int kNumJoints = 11;

inline constexpr std::array<std::string_view, kNumJoints> kJointNames = {
    "LHip", "LKnee", "LAnkle", "LHeel", "LToe", "RHip", "RKnee", "RAnkle", "RHeel", "RToe", "MidHip"};

constexpr int JointIndex(Joint j) { return static_cast<int>(j); }
constexpr std::string_view JointName(Joint j) { return kJointNames[JointIndex(j)]; }
std::optional<Joint> JointFromName(std::string_view name);

enum class Side { kLeft = 0, kRight = 1 };
// The joints of one leg, proximal to distal.
struct LegJoints {
  Joint hip, knee, ankle, heel, toe;
};
constexpr LegJoints LegOf(Side side) {
  return side == Side::kLeft
             ? LegJoints{Joint::kLHip, Joint::kLKnee, Joint::kLAnkle, Joint::kLHeel, Joint::kLToe}
             : LegJoints{Joint::kRHip, Joint::kRKnee, Joint::kRAnkle, Joint::kRHeel, Joint::kRToe};
}

}  // namespace gaitlift
