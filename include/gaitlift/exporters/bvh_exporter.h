// BVH writer following docs/formats.md: Y-up; one ROOT with OFFSET 0 0 0
// and 6 channels (Xposition Yposition Zposition + 3 rotations); 3 rotation
// channels on every other joint, one rotation order everywhere (ZXY by
// default, the Biovision/CMU habit), Euler angles continuous from frame to
// frame; non-zero End Site offsets on every leaf; frame time with 10
// decimals; '.' decimals, LF, no BOM; names of [A-Za-z0-9_] (':' becomes '_').
// Rotations apply in the order written: R = R1 * R2 * R3 (degrees).
#pragma once

#include <string>

#include "gaitlift/anim/skeleton.h"

namespace gaitlift::exporters {

struct BvhExportOptions {
  std::string rotation_order = "ZXY";
  double units_per_metre = 1.0;  // 1 = metres (Blender's default scale), 100 = centimetres.
  int decimals = 6;              // Digits after the point for every value.
  int threads = 1;               // Threads formatting the motion rows; the text does not depend on it.
  Status Validate() const;
};

StatusOr<std::string> FormatBvh(const anim::Skeleton& skeleton, const anim::AnimationClip& clip,
                                const BvhExportOptions& options);

// A BVH name for a skeleton joint name (':' -> '_').
std::string BvhJointName(const std::string& name);

}  // namespace gaitlift::exporters
