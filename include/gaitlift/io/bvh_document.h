// A BVH file as data: the joint hierarchy with its channels, and the motion
// table. Read by ReadBvh (tolerant of what real files do: tabs, CRLF/CR,
// lowercase keywords, `ROOT X {` on one line, any rotation order per joint,
// position channels on any joint), strict about what breaks importers
// (short rows, missing rows, non-finite values, frame time <= 0, duplicate
// names, cycles, absurd sizes).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "gaitlift/core/status.h"

namespace gaitlift::io::bvh {

enum class Channel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };
const char* ChannelName(Channel c);
inline bool IsRotation(Channel c) { return c >= Channel::kXrotation; }

inline constexpr int kMaxJoints = 1024;
inline constexpr int kMaxDepth = 256;
inline constexpr long long kMaxFrames = 10'000'000;

struct Joint {
  std::string name;
  int parent = -1;                                   // Index into joints; -1 for a ROOT.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // File units.
  std::vector<Channel> channels;
  int first_channel = 0;                    // Column of channels[0] in a motion row.
  std::optional<Eigen::Vector3d> end_site;  // End Site offset, file units.
};

// Rules (Validate): at least one joint; parents precede children; names
// unique; at least one frame; frame_time_s > 0 and finite; motion has
// num_frames * num_channels finite values.
struct Document {
  std::vector<Joint> joints;
  int num_channels = 0;
  long long num_frames = 0;
  double frame_time_s = 0.0;
  std::vector<double> motion;  // Row-major [frame][channel].

  double value(long long frame, int channel) const {
    return motion[static_cast<size_t>(frame) * num_channels + channel];
  }
  int Find(const std::string& name) const;  // -1 when absent.
  std::vector<int> Children(int joint) const;
  Status Validate() const;
};

StatusOr<Document> ParseBvh(const std::string& text, const std::string& name);
StatusOr<Document> ReadBvh(const std::string& path);

// How position channels on a joint are read: as the joint's translation in
// place of OFFSET (Bandai-Namco), or added to OFFSET (most exporters).
enum class PositionReading { kReplaceOffset, kAddToOffset };
const char* PositionReadingName(PositionReading r);

// Rotation of a joint's rotation channels at a frame: R = R1 * R2 * R3 in
// the order the channels are written (angles in degrees).
Eigen::Matrix3d ChannelRotation(const Document& doc, int joint, long long frame);
// Local transform of a joint at a frame.
Eigen::Isometry3d LocalTransform(const Document& doc, int joint, long long frame, PositionReading reading);
// World transforms of all joints at a frame (file units and axes).
void GlobalTransforms(const Document& doc, long long frame, PositionReading reading,
                      std::vector<Eigen::Isometry3d>* world_from_joint);

}  // namespace gaitlift::io::bvh
