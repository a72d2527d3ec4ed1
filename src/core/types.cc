#include "gaitlift/core/types.h"

#include <cmath>

namespace gaitlift {
namespace {

Status ValidateFramesAndTimes(const std::vector<long long>& frames, const std::vector<double>& times_s,
                              const char* what) {
  if (times_s.size() != frames.size()) {
    return Internal(std::string(what) + ": times_s has " + std::to_string(times_s.size()) + " entries for " +
                    std::to_string(frames.size()) + " frames");
  }
  for (size_t i = 1; i < frames.size(); ++i) {
    if (frames[i] <= frames[i - 1]) {
      return InvalidArgument(std::string(what) + ": frame " + std::to_string(frames[i]) + " follows frame " +
                             std::to_string(frames[i - 1]) + "; frame numbers must increase");
    }
  }
  bool any_time = false;
  for (size_t i = 0; i < times_s.size(); ++i) {
    if (std::isnan(times_s[i])) continue;
    if (!std::isfinite(times_s[i])) {
      return InvalidArgument(std::string(what) + ": frame " + std::to_string(frames[i]) + ": time is not finite");
    }
    any_time = true;
  }
  if (any_time) {
    double prev = -INFINITY;
    for (size_t i = 0; i < times_s.size(); ++i) {
      if (std::isnan(times_s[i])) continue;
      if (times_s[i] <= prev) {
        return InvalidArgument(std::string(what) + ": frame " + std::to_string(frames[i]) + ": time " +
                               std::to_string(times_s[i]) + " s does not increase (previous " +
                               std::to_string(prev) + " s)");
      }
      prev = times_s[i];
    }
  }
  return Status::Ok();
}

}  // namespace

void Tracks2d::Resize(size_t n) {
  frames.resize(n);
  times_s.resize(n, kNaN);
  points.resize(n);
}

Status Tracks2d::Validate() const {
  if (points.size() != frames.size()) return Internal("Tracks2d: points and frames differ in length");
  GAITLIFT_RETURN_IF_ERROR(ValidateFramesAndTimes(frames, times_s, "tracks"));
  for (size_t f = 0; f < points.size(); ++f) {
    for (int j = 0; j < kNumJoints; ++j) {
      const Observation2d& o = points[f][j];
      if (o.confidence < 0.0 || o.confidence > 1.0 || std::isnan(o.confidence)) {
        return InvalidArgument("tracks: frame " + std::to_string(frames[f]) + ", " + std::string(kJointNames[j]) +
                               ": confidence must be in 0..1");
      }
      if (o.confidence > 0.0 && (!std::isfinite(o.x_px) || !std::isfinite(o.y_px))) {
        return InvalidArgument("tracks: frame " + std::to_string(frames[f]) + ", " + std::string(kJointNames[j]) +
                               ": observed point is not finite");
      }
      if (o.confidence > 0.0 && !has_joint[j]) {
        return Internal("Tracks2d: observation of a joint that has no column");
      }
    }
  }
  return Status::Ok();
}

void JointTrajectories3d::Resize(size_t n) {
  frames.resize(n);
  times_s.resize(n, kNaN);
  positions.resize(n);
  for (auto& row : positions) {
    for (auto& p : row) p.setConstant(kNaN);
  }
}

Status JointTrajectories3d::Validate() const {
  if (positions.size() != frames.size()) return Internal("JointTrajectories3d: positions and frames differ");
  if (!quality.empty() && quality.size() != frames.size()) {
    return Internal("JointTrajectories3d: quality and frames differ in length");
  }
  if (!contact.empty() && contact.size() != frames.size()) {
    return Internal("JointTrajectories3d: contact and frames differ in length");
  }
  GAITLIFT_RETURN_IF_ERROR(ValidateFramesAndTimes(frames, times_s, "joints"));
  for (size_t f = 0; f < positions.size(); ++f) {
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Vector3d& p = positions[f][j];
      const bool any_nan = p.array().isNaN().any();
      if (!any_nan && !p.allFinite()) {
        return InvalidArgument("joints: frame " + std::to_string(frames[f]) + ", " + std::string(kJointNames[j]) +
                               ": position is infinite");
      }
      if (any_nan && !p.array().isNaN().all()) {
        return InvalidArgument("joints: frame " + std::to_string(frames[f]) + ", " + std::string(kJointNames[j]) +
                               ": position has some coordinates missing; give all three or none");
      }
    }
  }
  return Status::Ok();
}

}  // namespace gaitlift
