// The canonical tracks CSV (docs/formats.md "Tracks CSV") and the joints CSV
// ("Joints CSV"): readers that name the file, line and column of any problem,
// and writers that produce text for an atomic write.
//
// Tracks CSV: header `frame,time,LHip_x,LHip_y,LHip_conf,...`; `frame` an
// integer, `time` (s) and `_conf` (0..1) optional; pixels. An empty cell,
// `nan`, or confidence 0 is a missing observation. Columns in any order;
// unknown columns are ignored with a warning. A UTF-8 BOM, CRLF and CR are
// accepted.
//
// Joints CSV: header `frame,time,LHip_x,LHip_y,LHip_z,...` in the world frame,
// metres (or normalised units, see JointTrajectories3d::normalised), plus the
// optional per-frame quality columns `reproj_err_px,plane_id,filled` (filled:
// the names of the joints filled from the model, joined by '|').
#pragma once

#include <string>
#include <vector>

#include "gaitlift/core/status.h"
#include "gaitlift/core/types.h"

namespace gaitlift::io {

inline constexpr size_t kMaxFrames = 20'000'000;  // Rows accepted in one file.

// `warnings` (may be null) collects non-fatal notes such as ignored columns.
StatusOr<Tracks2d> ReadTracksCsv(const std::string& path, std::vector<std::string>* warnings);
StatusOr<Tracks2d> ParseTracksCsv(std::string text, const std::string& name,
                                  std::vector<std::string>* warnings);
// Writes only the joints in has_joint; missing observations as empty cells.
std::string FormatTracksCsv(const Tracks2d& tracks);

StatusOr<JointTrajectories3d> ReadJointsCsv(const std::string& path, std::vector<std::string>* warnings);
StatusOr<JointTrajectories3d> ParseJointsCsv(std::string text, const std::string& name,
                                             std::vector<std::string>* warnings);
std::string FormatJointsCsv(const JointTrajectories3d& joints);

}  // namespace gaitlift::io
