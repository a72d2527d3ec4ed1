// Keyframe comparison of two clips (BVH with BVH, glTF with glTF), by the
// rules of docs/formats.md "Comparing keyframes": hierarchy and names
// must match exactly; rotations are compared as rotations (BVH Euler
// channels rebuilt into matrices in each file's own channel order; glTF
// quaternions with q == -q, angle 4 atan2(|q1 - s q2|, |q1 + s q2|));
// positions in the file's units; and world joint positions by forward
// kinematics. Different frame counts or frame times are differences.
#pragma once

#include <string>
#include <vector>

#include "gaitlift/core/status.h"

namespace gaitlift::exporters {

struct DiffOptions {
  // Defaults fit the formats' precision: BVH text at 6 decimals and float32
  // glTF are both well inside 1e-5 (m or file units) and 1e-3 degrees.
  double tol_pos = 1e-5;     // Positions (file units; metres for glTF and gaitlift's BVH).
  double tol_rot_deg = 1e-3; // Rotations, degrees.
};

struct KeyDifference {
  long long frame = -1;   // 0-based frame index.
  std::string joint;
  std::string channel;    // e.g. "Zrotation", "rotation", "Xposition", "translation", "world position".
  double a = 0, b = 0;    // The two values (channel values, or 0 and the deviation).
  double deviation = 0;   // Degrees for rotations, file units for positions.
};

struct DiffResult {
  bool equal = true;
  std::string format;             // "bvh" or "gltf".
  std::vector<std::string> structural;  // Hierarchy, name, count and frame-time differences.
  size_t keys_compared = 0, keys_different = 0;
  KeyDifference first;            // First offending key (frame order, then joint order).
  KeyDifference largest_rotation, largest_position;
  double max_world_deviation = 0; // Largest FK joint position difference (file units).
  KeyDifference largest_world;
  std::string Summary(const std::string& a, const std::string& b) const;
  std::string Json(const std::string& a, const std::string& b) const;
};

StatusOr<DiffResult> DiffClips(const std::string& path_a, const std::string& path_b, const DiffOptions& options);

}  // namespace gaitlift::exporters
