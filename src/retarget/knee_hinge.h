// The knee's hinge, shared by the avatar's and the rig's retargeting; private to the module.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gaitlift::retarget {

// The unit axis a leg's knee bends about, from its hip, knee and ankle: the
// normal of the leg's plane, turned to the side of `left` (the pelvis's left
// axis, which a straight leg, with no plane of its own, takes instead; straight
// meaning the normal under 1e-4 of the bones' lengths' product: sin of the
// knee's bend below 1e-4).
inline Eigen::Vector3d KneeHinge(const Eigen::Vector3d& hip, const Eigen::Vector3d& knee, const Eigen::Vector3d& ankle,
                                 const Eigen::Vector3d& left) {
  Eigen::Vector3d hinge = (knee - hip).cross(ankle - knee);
  if (hinge.norm() < 1e-4 * (knee - hip).norm() * (ankle - knee).norm()) hinge = left;
  if (hinge.dot(left) < 0) hinge = -hinge;
  return hinge.normalized();
}

}  // namespace gaitlift::retarget
