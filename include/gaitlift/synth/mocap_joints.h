// From a motion-capture BVH to the joint centres gaitlift works with: hip,
// knee, ankle and toe of each leg, in metres, world +Y up, floor at y = 0.
//
// What real files need, each decided per file and reported:
// - position channels read as "replace OFFSET" or "add to OFFSET": the
//   reading under which the leg bones keep the lengths of the hierarchy's
//   offsets wins; when both do (position channels only at the root), the
//   one that puts the feet nearest the file's floor;
// - units: the file unit (m, cm, inch, CMU's 1/0.45 inch) that makes the
//   leg (thigh + shank) closest to 0.85 m;
// - up axis: the file axis along which the hips are above the ankles is
//   turned to +Y (Z-up rigs);
// - a first frame in a T-pose far from the rest of the clip is dropped;
// - the floor: the file's own y = 0 when the feet reach it (lowest foot
//   joint within -5..+25 cm of it), else the lowest foot joint.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "gaitlift/core/types.h"
#include "gaitlift/io/bvh_document.h"

namespace gaitlift::synth {

// BVH joint indices of one leg; toe may be -1.
struct MocapLeg {
  int hip = -1, knee = -1, ankle = -1, toe = -1;
};

// Finds the legs by the joint names of the common rigs (Bandai-Namco,
// Reallusion CC, CMU/cgspeed, SFU, Mixamo, CMU ASF names).
StatusOr<std::array<MocapLeg, 2>> FindMocapLegs(const io::bvh::Document& doc);

struct MocapOptions {
  std::optional<double> metres_per_unit;               // Overrides the unit guess.
  std::optional<io::bvh::PositionReading> position_reading;  // Overrides the reading guess.
  bool keep_first_frame = false;                       // Never drop a T-pose first frame.
};

struct MocapReport {
  io::bvh::PositionReading position_reading = io::bvh::PositionReading::kAddToOffset;
  double metres_per_unit = 1.0;
  std::string unit_name;
  std::string up_axis;           // The file axis that became +Y, e.g. "+Y" or "+Z".
  bool dropped_first_frame = false;
  double floor_shift_m = 0.0;    // Added to y so the floor is at 0.
  std::array<MocapLeg, 2> legs;
  std::vector<std::string> notes;  // One line each, for the command's summary.
};

// World transform from file coordinates: p_world = axes * p_file * scale + shift.
struct MocapFrame {
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  double metres_per_unit = 1.0;
  Eigen::Vector3d shift_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d Apply(const Eigen::Vector3d& p_file) const { return axes * p_file * metres_per_unit + shift_m; }
};

// Joint trajectories (LHip LKnee LAnkle [LToe] RHip ... and MidHip) of every
// frame; frame numbers are the BVH frame indices, times index * frame time.
StatusOr<JointTrajectories3d> MocapToJoints(const io::bvh::Document& doc, const MocapOptions& options,
                                            MocapReport* report, MocapFrame* frame = nullptr);

}  // namespace gaitlift::synth
