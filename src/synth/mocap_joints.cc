#include "gaitlift/synth/mocap_joints.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "gaitlift/core/text.h"

namespace gaitlift::synth {
namespace {

using io::bvh::PositionReading;

// Joint names of the common rigs, per role, left side; the right side is
// made by swapping the side marks.
const std::vector<std::string> kHipNames = {"UpperLeg_L", "CC_Base_L_Thigh", "LeftHip", "LeftUpLeg",
                                            "LeftThigh", "lfemur", "L_Thigh", "Thigh_L", "UpperLegL", "LeftUpperLeg"};
const std::vector<std::string> kKneeNames = {"LowerLeg_L", "CC_Base_L_Calf", "LeftKnee", "LeftLeg", "LeftShin",
                                             "ltibia", "L_Calf", "Calf_L", "LowerLegL", "LeftLowerLeg"};
const std::vector<std::string> kAnkleNames = {"Foot_L", "CC_Base_L_Foot", "LeftAnkle", "LeftFoot",
                                              "lfoot", "L_Foot", "FootL"};
const std::vector<std::string> kToeNames = {"Toes_L", "CC_Base_L_ToeBase", "LeftToe", "LeftToeBase",
                                            "ltoes", "L_Toe", "ToeBase_L", "ToesL", "LeftToes"};

std::string ToRight(const std::string& left) {
  std::string r = left;
  auto replace = [&](const std::string& a, const std::string& b) {
    const size_t p = r.find(a);
    if (p != std::string::npos) {
      r.replace(p, a.size(), b);
      return true;
    }
    return false;
  };
  if (replace("Left", "Right")) return r;
  if (replace("_L_", "_R_")) return r;
  if (replace("_L", "_R")) return r;
  if (replace("L_", "R_")) return r;
  if (!r.empty() && r.back() == 'L') {
    r.back() = 'R';
    return r;
  }
  if (!r.empty() && r.front() == 'l') r.front() = 'r';
  return r;
}

std::string StripPrefix(const std::string& name) {
  const size_t colon = name.rfind(':');
  return colon == std::string::npos ? name : name.substr(colon + 1);
}

int FindRole(const io::bvh::Document& doc, const std::vector<std::string>& left_names, bool right) {
  for (const std::string& l : left_names) {
    const std::string want = right ? ToRight(l) : l;
    for (size_t i = 0; i < doc.joints.size(); ++i) {
      if (IEquals(StripPrefix(doc.joints[i].name), want)) return static_cast<int>(i);
    }
  }
  return -1;
}

bool IsAncestor(const io::bvh::Document& doc, int ancestor, int j) {
  for (int p = doc.joints[j].parent; p >= 0; p = doc.joints[p].parent) {
    if (p == ancestor) return true;
  }
  return false;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

double Median(std::vector<double> v) { return Percentile(std::move(v), 0.5); }

// Positions of the leg joints (file units, file axes) for every frame.
struct RawLegs {
  // [frame][side][hip,knee,ankle,toe]
  std::vector<std::array<std::array<Eigen::Vector3d, 4>, 2>> p;
};

RawLegs EvaluateLegs(const io::bvh::Document& doc, const std::array<MocapLeg, 2>& legs, PositionReading reading) {
  RawLegs raw;
  raw.p.resize(static_cast<size_t>(doc.num_frames));
  std::vector<Eigen::Isometry3d> world;
  for (long long f = 0; f < doc.num_frames; ++f) {
    io::bvh::GlobalTransforms(doc, f, reading, &world);
    for (int s = 0; s < 2; ++s) {
      const int idx[4] = {legs[s].hip, legs[s].knee, legs[s].ankle, legs[s].toe};
      for (int k = 0; k < 4; ++k) {
        raw.p[f][s][k] = idx[k] >= 0 ? Eigen::Vector3d(world[idx[k]].translation()) : Eigen::Vector3d::Constant(kNaN);
      }
    }
  }
  return raw;
}

// Rest length of the chain from `from` down to `to` (sum of offsets).
double RestChainLength(const io::bvh::Document& doc, int from, int to) {
  double len = 0.0;
  for (int j = to; j >= 0 && j != from; j = doc.joints[j].parent) len += doc.joints[j].offset.norm();
  return len;
}

// Relative mismatch between FK bone lengths and rest lengths (median over frames).
double BoneLengthMismatch(const io::bvh::Document& doc, const std::array<MocapLeg, 2>& legs, const RawLegs& raw) {
  double worst = 0.0;
  for (int s = 0; s < 2; ++s) {
    const double rest[2] = {RestChainLength(doc, legs[s].hip, legs[s].knee),
                            RestChainLength(doc, legs[s].knee, legs[s].ankle)};
    for (int b = 0; b < 2; ++b) {
      std::vector<double> lengths;
      for (const auto& fr : raw.p) lengths.push_back((fr[s][b + 1] - fr[s][b]).norm());
      if (rest[b] <= 0) continue;
      worst = std::max(worst, std::abs(Median(lengths) - rest[b]) / rest[b]);
    }
  }
  return worst;
}

Eigen::Matrix3d AxesToYUp(int axis, bool negative, std::string* name) {
  Eigen::Matrix3d A;
  const char* names[3] = {"X", "Y", "Z"};
  *name = std::string(negative ? "-" : "+") + names[axis];
  if (axis == 1) {
    A = negative ? Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())) : Eigen::Matrix3d::Identity();
  } else if (axis == 2) {
    // +Z up: (x, y, z) -> (x, z, -y); -Z up: (x, y, z) -> (x, -z, y).
    A = Eigen::AngleAxisd(negative ? M_PI / 2 : -M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  } else {
    A = Eigen::AngleAxisd(negative ? -M_PI / 2 : M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  return A;
}

struct UnitChoice {
  double metres;
  const char* name;
};
constexpr UnitChoice kUnits[] = {{1.0, "metres"},
                                 {0.01, "centimetres"},
                                 {0.0254, "inches"},
                                 {0.0254 / 0.45, "CMU units (1/0.45 inch)"}};

}  // namespace

StatusOr<std::array<MocapLeg, 2>> FindMocapLegs(const io::bvh::Document& doc) {
  std::array<MocapLeg, 2> legs;
  for (int s = 0; s < 2; ++s) {
    const bool right = s == 1;
    MocapLeg& leg = legs[s];
    leg.hip = FindRole(doc, kHipNames, right);
    leg.knee = FindRole(doc, kKneeNames, right);
    leg.ankle = FindRole(doc, kAnkleNames, right);
    leg.toe = FindRole(doc, kToeNames, right);
    const char* side = right ? "right" : "left";
    if (leg.hip < 0 || leg.knee < 0 || leg.ankle < 0) {
      return InvalidArgument(std::string("cannot find the ") + side +
                             " leg's thigh, shank and foot joints by name (known rigs: Bandai-Namco UpperLeg_L, "
                             "Reallusion CC_Base_L_Thigh, CMU LeftHip/LeftUpLeg, Mixamo, CMU ASF lfemur)");
    }
    if (!IsAncestor(doc, leg.hip, leg.knee) || !IsAncestor(doc, leg.knee, leg.ankle) ||
        (leg.toe >= 0 && !IsAncestor(doc, leg.ankle, leg.toe))) {
      return InvalidArgument(std::string("the ") + side + " leg's joints " + doc.joints[leg.hip].name + ", " +
                             doc.joints[leg.knee].name + ", " + doc.joints[leg.ankle].name +
                             " are not one chain in the hierarchy");
    }
  }
  return legs;
}

StatusOr<JointTrajectories3d> MocapToJoints(const io::bvh::Document& doc, const MocapOptions& options,
                                            MocapReport* report, MocapFrame* frame_out) {
  GAITLIFT_ASSIGN_OR_RETURN(report->legs, FindMocapLegs(doc));
  const auto& legs = report->legs;
  report->notes.clear();

  // 1. How position channels read.
  bool any_non_root_position = false;
  bool any_position = false;
  for (const io::bvh::Joint& j : doc.joints) {
    for (io::bvh::Channel c : j.channels) {
      if (!io::bvh::IsRotation(c)) {
        any_position = true;
        any_non_root_position = any_non_root_position || j.parent >= 0;
      }
    }
  }
  RawLegs raw_add = EvaluateLegs(doc, legs, PositionReading::kAddToOffset);
  RawLegs raw_replace;
  PositionReading reading = PositionReading::kAddToOffset;
  std::string why = "the default";
  if (options.position_reading) {
    reading = *options.position_reading;
    why = "as asked";
  } else if (any_position) {
    raw_replace = EvaluateLegs(doc, legs, PositionReading::kReplaceOffset);
    const double mis_add = BoneLengthMismatch(doc, legs, raw_add);
    const double mis_rep = BoneLengthMismatch(doc, legs, raw_replace);
    if (any_non_root_position && std::abs(mis_add - mis_rep) > 0.02) {
      reading = mis_rep < mis_add ? PositionReading::kReplaceOffset : PositionReading::kAddToOffset;
      why = "it keeps the leg bones at their OFFSET lengths";
    } else {
      // Only the root moves: decided by the floor once the up axis is known.
      why = "floor";
    }
  }

  // 2. Up axis, from the add reading (rotations only decide it).
  const RawLegs& probe = raw_add;
  Eigen::Vector3d up_sum = Eigen::Vector3d::Zero();
  for (const auto& fr : probe.p) {
    up_sum += 0.5 * (fr[0][0] + fr[1][0]) - 0.5 * (fr[0][2] + fr[1][2]);
  }
  int axis = 0;
  up_sum.cwiseAbs().maxCoeff(&axis);
  std::string up_name;
  const Eigen::Matrix3d axes = AxesToYUp(axis, up_sum[axis] < 0, &up_name);
  report->up_axis = up_name;

  if (why == "floor") {
    raw_replace = raw_replace.p.empty() ? EvaluateLegs(doc, legs, PositionReading::kReplaceOffset) : raw_replace;
    auto floor_distance = [&](const RawLegs& raw) {
      std::vector<double> lows;
      for (const auto& fr : raw.p) {
        double low = INFINITY;
        for (int s = 0; s < 2; ++s) {
          for (int k = 2; k < 4; ++k) {
            if (!fr[s][k].array().isNaN().any()) low = std::min(low, (axes * fr[s][k]).y());
          }
        }
        lows.push_back(low);
      }
      const double leg = std::max(1e-9, (axes * (probe.p[0][0][0] - probe.p[0][0][2])).norm());
      return std::abs(Percentile(lows, 0.05)) / leg;
    };
    const double d_add = floor_distance(raw_add), d_rep = floor_distance(raw_replace);
    reading = d_rep < d_add ? PositionReading::kReplaceOffset : PositionReading::kAddToOffset;
    why = "it puts the feet nearest the file's floor";
  }
  report->position_reading = reading;
  const RawLegs& raw = reading == PositionReading::kAddToOffset ? raw_add
                       : raw_replace.p.empty() ? (raw_replace = EvaluateLegs(doc, legs, reading))
                                               : raw_replace;
  if (any_position) report->notes.push_back(std::string(io::bvh::PositionReadingName(reading)) + " (" + why + ")");

  // 3. Units, from the leg length.
  std::vector<double> leg_lengths;
  for (const auto& fr : raw.p) {
    for (int s = 0; s < 2; ++s) leg_lengths.push_back((fr[s][1] - fr[s][0]).norm() + (fr[s][2] - fr[s][1]).norm());
  }
  const double leg_units = Median(leg_lengths);
  if (!(leg_units > 0)) return InvalidArgument("the legs have zero length in every frame");
  double metres = 1.0;
  report->unit_name = "metres (as asked)";
  if (options.metres_per_unit) {
    metres = *options.metres_per_unit;
    report->unit_name = FormatDouble(metres) + " m per unit (as asked)";
  } else {
    double best = INFINITY;
    for (const UnitChoice& u : kUnits) {
      const double score = std::abs(std::log(leg_units * u.metres / 0.85));
      if (score < best) {
        best = score;
        metres = u.metres;
        report->unit_name = u.name;
      }
    }
  }
  report->metres_per_unit = metres;
  report->notes.push_back("units: " + report->unit_name + " (leg length " + FormatFixed(leg_units * metres, 3) +
                          " m); up axis " + up_name + " -> +Y");

  // 4. A T-pose first frame far from the rest of the clip.
  long long first = 0;
  if (!options.keep_first_frame && doc.num_frames >= 3) {
    auto mid = [&](size_t f) { return 0.5 * (raw.p[f][0][0] + raw.p[f][1][0]) * metres; };
    auto pose_change = [&](size_t a, size_t b) {
      double m = 0.0;
      for (int s = 0; s < 2; ++s) {
        for (int k = 1; k < 3; ++k) {
          m = std::max(m, ((raw.p[a][s][k] * metres - mid(a)) - (raw.p[b][s][k] * metres - mid(b))).norm());
        }
      }
      return m;
    };
    std::vector<double> steps;
    for (size_t f = 1; f + 1 < raw.p.size(); ++f) steps.push_back(pose_change(f, f + 1) + (mid(f + 1) - mid(f)).norm());
    const double typical = Median(steps);
    const double jump = pose_change(0, 1) + (mid(1) - mid(0)).norm();
    if (jump > 0.25 && jump > 10.0 * typical) {
      first = 1;
      report->dropped_first_frame = true;
      report->notes.push_back("dropped frame 0: it is a pose " + FormatFixed(jump, 2) +
                              " m away from frame 1 (a T-pose or reference frame)");
    }
  }

  // 5. Floor.
  MocapFrame fr;
  fr.axes = axes;
  fr.metres_per_unit = metres;
  std::vector<double> lows;
  for (size_t f = static_cast<size_t>(first); f < raw.p.size(); ++f) {
    double low = INFINITY;
    for (int s = 0; s < 2; ++s) {
      for (int k = 2; k < 4; ++k) {
        if (!raw.p[f][s][k].array().isNaN().any()) low = std::min(low, fr.Apply(raw.p[f][s][k]).y());
      }
    }
    lows.push_back(low);
  }
  const double lowest = Percentile(lows, 0.02);
  if (lowest >= -0.05 && lowest <= 0.25) {
    report->floor_shift_m = 0.0;
    report->notes.push_back("floor: the file's own (lowest foot joint " + FormatFixed(lowest, 3) + " m above it)");
  } else {
    report->floor_shift_m = -lowest;
    report->notes.push_back("floor: moved to the lowest foot joint (the file's feet are " + FormatFixed(lowest, 3) +
                            " m from its y = 0)");
  }
  fr.shift_m = Eigen::Vector3d(0, report->floor_shift_m, 0);
  if (frame_out) *frame_out = fr;

  // 6. The trajectories.
  JointTrajectories3d out;
  const bool toes = legs[0].toe >= 0 && legs[1].toe >= 0;
  for (Joint j : {Joint::kLHip, Joint::kLKnee, Joint::kLAnkle, Joint::kRHip, Joint::kRKnee, Joint::kRAnkle,
                  Joint::kMidHip}) {
    out.has_joint[JointIndex(j)] = true;
  }
  if (toes) out.has_joint[JointIndex(Joint::kLToe)] = out.has_joint[JointIndex(Joint::kRToe)] = true;
  out.Resize(static_cast<size_t>(doc.num_frames - first));
  for (size_t i = 0; i < out.num_frames(); ++i) {
    const size_t f = i + static_cast<size_t>(first);
    out.frames[i] = static_cast<long long>(f);
    out.times_s[i] = static_cast<double>(f) * doc.frame_time_s;
    for (int s = 0; s < 2; ++s) {
      const LegJoints lj = LegOf(static_cast<Side>(s));
      out.at(i, lj.hip) = fr.Apply(raw.p[f][s][0]);
      out.at(i, lj.knee) = fr.Apply(raw.p[f][s][1]);
      out.at(i, lj.ankle) = fr.Apply(raw.p[f][s][2]);
      if (toes) out.at(i, lj.toe) = fr.Apply(raw.p[f][s][3]);
    }
    out.at(i, Joint::kMidHip) = 0.5 * (out.at(i, Joint::kLHip) + out.at(i, Joint::kRHip));
  }
  GAITLIFT_RETURN_IF_ERROR(out.Validate());
  return out;
}

}  // namespace gaitlift::synth
