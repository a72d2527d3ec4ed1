// Rotation conventions, written once. World: right-handed, +Y up, metres.
// Quaternions are stored xyzw in glTF and as Eigen::Quaterniond here. BVH
// Euler channels apply in the order written: R = R1 * R2 * R3, each an
// intrinsic rotation about the named axis, angles in degrees.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>

namespace gaitlift::anim {

// Axis indices of a three-channel Euler order, e.g. ZXY = {2, 0, 1}.
struct EulerOrder {
  std::array<int, 3> axes{2, 0, 1};
  std::string Name() const;                        // "ZXY".
  static bool Parse(const std::string& name, EulerOrder* out);
};

Eigen::Matrix3d MatrixFromEulerDeg(const EulerOrder& order, const Eigen::Vector3d& angles_deg);
// Angles in the order's channel order, degrees; the solution nearest to
// `previous_deg` (adding multiples of 360 and taking the twin solution) so
// curves stay continuous from frame to frame.
Eigen::Vector3d EulerDegFromMatrix(const EulerOrder& order, const Eigen::Matrix3d& R,
                                   const Eigen::Vector3d& previous_deg);

// Angle between two rotations, radians (robust form 2*atan2).
double RotationAngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace gaitlift::anim
