#include <cmath>
#include <numbers>

#include "gaitlift/core/units.h"
#include "gaitlift/io/bvh_document.h"

namespace gaitlift::io::bvh {

const char* PositionReadingName(PositionReading r) {
  return r == PositionReading::kReplaceOffset ? "position channels replace OFFSET" : "position channels add to OFFSET";
}

Eigen::Matrix3d ChannelRotation(const Document& doc, int j, long long frame) {
  const Joint& joint = doc.joints[j];
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (size_t k = 0; k < joint.channels.size(); ++k) {
    const Channel c = joint.channels[k];
    if (!IsRotation(c)) continue;
    const double a = DegToRad(doc.value(frame, joint.first_channel + static_cast<int>(k)));
    const Eigen::Vector3d axis = c == Channel::kXrotation   ? Eigen::Vector3d::UnitX()
                                 : c == Channel::kYrotation ? Eigen::Vector3d::UnitY()
                                                            : Eigen::Vector3d::UnitZ();
    R = R * Eigen::AngleAxisd(a, axis).toRotationMatrix();
  }
  return R;
}

Eigen::Isometry3d LocalTransform(const Document& doc, int j, long long frame, PositionReading reading) {
  const Joint& joint = doc.joints[j];
  Eigen::Vector3d t = joint.offset;
  bool replaced[3] = {false, false, false};
  for (size_t k = 0; k < joint.channels.size(); ++k) {
    const Channel c = joint.channels[k];
    if (IsRotation(c)) continue;
    const int axis = static_cast<int>(c);
    const double v = doc.value(frame, joint.first_channel + static_cast<int>(k));
    if (reading == PositionReading::kReplaceOffset) {
      if (!replaced[axis]) t[axis] = 0.0;
      replaced[axis] = true;
    }
    t[axis] += v;
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ChannelRotation(doc, j, frame);
  T.translation() = t;
  return T;
}

void GlobalTransforms(const Document& doc, long long frame, PositionReading reading,
                      std::vector<Eigen::Isometry3d>* out) {
  out->resize(doc.joints.size());
  for (size_t j = 0; j < doc.joints.size(); ++j) {
    const Eigen::Isometry3d local = LocalTransform(doc, static_cast<int>(j), frame, reading);
    const int p = doc.joints[j].parent;
    (*out)[j] = p < 0 ? local : (*out)[p] * local;
  }
}

}  // namespace gaitlift::io::bvh
