#include "gaitlift/core/joints.h"

namespace gaitlift {

std::optional<Joint> JointFromName(std::string_view name) {
  for (int i = 0; i < kNumJoints; ++i) {
    if (kJointNames[i] == name) return static_cast<Joint>(i);
  }
  return std::nullopt;
}

}  // namespace gaitlift
