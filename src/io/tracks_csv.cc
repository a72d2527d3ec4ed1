#include "gaitlift/io/tracks_csv.h"

#include <cmath>
#include <utility>

#include "csv_table.h"
#include "gaitlift/core/text.h"

namespace gaitlift::io {
namespace {

// Column indices of a joint's fields in a table (-1 when absent).
struct JointColumns {
  int x = -1, y = -1, z_or_conf = -1;
};

struct CommonColumns {
  int frame = -1;
  int time = -1;
  std::array<JointColumns, kNumJoints> joints;
  std::array<bool, kNumJoints> has{};
};

// Finds frame/time and the per-joint columns with suffixes _x, _y and `third`
// ("_conf" for tracks, "_z" for joints). `extra` are other known columns.
StatusOr<CommonColumns> FindColumns(const CsvTable& t, const std::string& third, bool third_required,
                                    const std::vector<std::string>& extra, std::vector<std::string>* warnings) {
  CommonColumns cc;
  cc.frame = t.Column("frame");
  cc.time = t.Column("time");
  if (cc.frame < 0) {
    return InvalidArgument(t.name() + ": line 1: no 'frame' column; the header must start like frame,time," +
                           std::string(third == "_z" ? "LHip_x,LHip_y,LHip_z" : "LHip_x,LHip_y,LHip_conf") + ",...");
  }
  std::vector<bool> used(t.header().size(), false);
  used[cc.frame] = true;
  if (cc.time >= 0) used[cc.time] = true;
  for (const std::string& e : extra) {
    const int c = t.Column(e);
    if (c >= 0) used[c] = true;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const std::string n(kJointNames[j]);
    JointColumns& jc = cc.joints[j];
    jc.x = t.Column(n + "_x");
    jc.y = t.Column(n + "_y");
    jc.z_or_conf = t.Column(n + third);
    if (jc.x < 0 && jc.y < 0 && jc.z_or_conf < 0) continue;
    if (jc.x < 0 || jc.y < 0 || (third_required && jc.z_or_conf < 0)) {
      const std::string want = n + "_x, " + n + "_y" + (third_required ? ", " + n + third : std::string());
      return InvalidArgument(t.name() + ": line 1: joint " + n + " needs the columns " + want +
                             "; some are missing");
    }
    cc.has[j] = true;
    used[jc.x] = used[jc.y] = true;
    if (jc.z_or_conf >= 0) used[jc.z_or_conf] = true;
  }
  bool any = false;
  for (bool h : cc.has) any = any || h;
  if (!any) {
    return InvalidArgument(t.name() + ": line 1: no joint columns found; expected names like LHip_x, LHip_y (joints: "
                           "LHip LKnee LAnkle LHeel LToe RHip RKnee RAnkle RHeel RToe MidHip)");
  }
  if (warnings) {
    for (size_t c = 0; c < used.size(); ++c) {
      if (!used[c]) warnings->push_back(t.name() + ": column '" + t.header()[c] + "' is not a known column; ignored");
    }
  }
  return cc;
}

// Reads the frame and time cells of row r.
Status ReadFrameAndTime(const CsvTable& t, const CommonColumns& cc, const std::vector<std::string_view>& cells,
                        size_t r, long long* frame, double* time_s) {
  const std::string_view fs = Trim(cells[cc.frame]);
  const std::optional<long long> f = ParseInt(fs);
  if (!f) return t.Error(r, cc.frame, "'" + std::string(fs) + "' is not a whole frame number");
  *frame = *f;
  *time_s = kNaN;
  if (cc.time >= 0) {
    GAITLIFT_ASSIGN_OR_RETURN(std::optional<double> tv, t.Number(cells, r, cc.time));
    if (tv) *time_s = *tv;
  }
  return Status::Ok();
}

Status CheckOrder(const CsvTable& t, const CommonColumns& cc, size_t r, long long frame, long long prev_frame,
                  double time_s, double prev_time_s) {
  if (r > 0 && frame <= prev_frame) {
    return t.Error(r, cc.frame,
                   "frame " + std::to_string(frame) + " does not follow frame " + std::to_string(prev_frame) +
                       "; frames must increase (sort the rows, remove repeats)");
  }
  if (!std::isnan(time_s) && !std::isnan(prev_time_s) && time_s <= prev_time_s) {
    return t.Error(r, cc.time,
                   "time " + FormatDouble(time_s) + " s does not increase after " + FormatDouble(prev_time_s) +
                       " s; times must increase with the frames");
  }
  return Status::Ok();
}

}  // namespace

StatusOr<Tracks2d> ParseTracksCsv(std::string text, const std::string& name,
                                  std::vector<std::string>* warnings) {
  GAITLIFT_ASSIGN_OR_RETURN(CsvTable t, CsvTable::Parse(std::move(text), name));
  GAITLIFT_ASSIGN_OR_RETURN(CommonColumns cc, FindColumns(t, "_conf", false, {}, warnings));
  if (t.num_rows() == 0) return InvalidArgument(name + ": no data rows after the header; expected one row per frame");
  Tracks2d tracks;
  tracks.has_joint = cc.has;
  tracks.Resize(t.num_rows());
  std::vector<std::string_view> cells;
  double prev_time = kNaN;
  for (size_t r = 0; r < t.num_rows(); ++r) {
    GAITLIFT_RETURN_IF_ERROR(t.Cells(r, &cells));
    GAITLIFT_RETURN_IF_ERROR(ReadFrameAndTime(t, cc, cells, r, &tracks.frames[r], &tracks.times_s[r]));
    GAITLIFT_RETURN_IF_ERROR(CheckOrder(t, cc, r, tracks.frames[r], r ? tracks.frames[r - 1] : 0,
                                        tracks.times_s[r], prev_time));
    if (!std::isnan(tracks.times_s[r])) prev_time = tracks.times_s[r];
    for (int j = 0; j < kNumJoints; ++j) {
      if (!cc.has[j]) continue;
      const JointColumns& jc = cc.joints[j];
      GAITLIFT_ASSIGN_OR_RETURN(std::optional<double> x, t.Number(cells, r, jc.x));
      GAITLIFT_ASSIGN_OR_RETURN(std::optional<double> y, t.Number(cells, r, jc.y));
      double conf = 1.0;
      if (jc.z_or_conf >= 0) {
        GAITLIFT_ASSIGN_OR_RETURN(std::optional<double> c, t.Number(cells, r, jc.z_or_conf));
        if (c && (*c < 0.0 || *c > 1.0)) {
          return t.Error(r, jc.z_or_conf, FormatDouble(*c) + " is outside 0..1; confidence must be in 0..1");
        }
        conf = c ? *c : 0.0;
        if (!c && x && y) conf = 1.0;  // An empty confidence with a point: treat as fully confident.
      }
      if (x.has_value() != y.has_value()) {
        return t.Error(r, x ? jc.y : jc.x, "only one coordinate of " + std::string(kJointNames[j]) +
                                               " is given; give both or leave both empty");
      }
      Observation2d& o = tracks.points[r][j];
      if (x && y && conf > 0.0) {
        o.x_px = *x;
        o.y_px = *y;
        o.confidence = conf;
      }
    }
  }
  GAITLIFT_RETURN_IF_ERROR(tracks.Validate().WithPrefix(name));
  return tracks;
}

StatusOr<Tracks2d> ReadTracksCsv(const std::string& path, std::vector<std::string>* warnings) {
  GAITLIFT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  return ParseTracksCsv(std::move(text), path, warnings);
}

std::string FormatTracksCsv(const Tracks2d& tracks) {
  std::string out = "frame,time";
  for (int j = 0; j < kNumJoints; ++j) {
    if (!tracks.has_joint[j]) continue;
    const std::string n(kJointNames[j]);
    out += "," + n + "_x," + n + "_y," + n + "_conf";
  }
  out += '\n';
  for (size_t f = 0; f < tracks.num_frames(); ++f) {
    out += std::to_string(tracks.frames[f]);
    out += ',';
    if (!std::isnan(tracks.times_s[f])) out += FormatDouble(tracks.times_s[f]);
    for (int j = 0; j < kNumJoints; ++j) {
      if (!tracks.has_joint[j]) continue;
      const Observation2d& o = tracks.points[f][j];
      if (o.valid()) {
        out += ',' + FormatDouble(o.x_px) + ',' + FormatDouble(o.y_px) + ',' + FormatDouble(o.confidence);
      } else {
        out += ",,,0";
      }
    }
    out += '\n';
  }
  return out;
}

namespace {
const std::vector<std::string> kQualityColumns = {"reproj_err_px", "plane_id", "filled", "contact_l", "contact_r"};
}

StatusOr<JointTrajectories3d> ParseJointsCsv(std::string text, const std::string& name,
                                             std::vector<std::string>* warnings) {
  GAITLIFT_ASSIGN_OR_RETURN(CsvTable t, CsvTable::Parse(std::move(text), name));
  GAITLIFT_ASSIGN_OR_RETURN(CommonColumns cc, FindColumns(t, "_z", true, kQualityColumns, warnings));
  if (t.num_rows() == 0) return InvalidArgument(name + ": no data rows after the header; expected one row per frame");
  JointTrajectories3d joints;
  joints.has_joint = cc.has;
  joints.Resize(t.num_rows());
  const int c_err = t.Column("reproj_err_px"), c_plane = t.Column("plane_id"), c_filled = t.Column("filled");
  const bool has_quality = c_err >= 0 || c_plane >= 0 || c_filled >= 0;
  if (has_quality) joints.quality.resize(t.num_rows());
  const int c_contact[2] = {t.Column("contact_l"), t.Column("contact_r")};
  if ((c_contact[0] >= 0) != (c_contact[1] >= 0)) {
    return InvalidArgument(name + ": has " + (c_contact[0] >= 0 ? "contact_l" : "contact_r") + " without " +
                           (c_contact[0] >= 0 ? "contact_r" : "contact_l") + "; give both or neither");
  }
  if (c_contact[0] >= 0) joints.contact.resize(t.num_rows());
  std::vector<std::string_view> cells;
  double prev_time = kNaN;
  for (size_t r = 0; r < t.num_rows(); ++r) {
    GAITLIFT_RETURN_IF_ERROR(t.Cells(r, &cells));
    GAITLIFT_RETURN_IF_ERROR(ReadFrameAndTime(t, cc, cells, r, &joints.frames[r], &joints.times_s[r]));
    GAITLIFT_RETURN_IF_ERROR(CheckOrder(t, cc, r, joints.frames[r], r ? joints.frames[r - 1] : 0,
                                        joints.times_s[r], prev_time));
    if (!std::isnan(joints.times_s[r])) prev_time = joints.times_s[r];
    for (int j = 0; j < kNumJoints; ++j) {
      if (!cc.has[j]) continue;
      const JointColumns& jc = cc.joints[j];
      Eigen::Vector3d p;
      int present = 0;
      const int cols[3] = {jc.x, jc.y, jc.z_or_conf};
      for (int k = 0; k < 3; ++k) {
        GAITLIFT_ASSIGN_OR_RETURN(std::optional<double> v, t.Number(cells, r, cols[k]));
        p[k] = v ? *v : kNaN;
        present += v ? 1 : 0;
      }
      if (present != 0 && present != 3) {
        return t.Error(r, jc.x, std::string(kJointNames[j]) + " has " + std::to_string(present) +
                                    " of 3 coordinates; give all three or leave all empty");
      }
      joints.positions[r][j] = p;
    }
    for (int s = 0; s < 2 && !joints.contact.empty(); ++s) {
      const std::string_view v = Trim(cells[c_contact[s]]);
      if (v != "0" && v != "1")
        return t.Error(r, c_contact[s], "'" + std::string(v) + "' is not 0 or 1 (foot planted)");
      joints.contact[r][s] = v == "1";
    }
    if (has_quality) {
      FrameQuality& q = joints.quality[r];
      if (c_err >= 0) {
        GAITLIFT_ASSIGN_OR_RETURN(std::optional<double> v, t.Number(cells, r, c_err));
        q.reprojection_error_px = v ? *v : kNaN;
      }
      if (c_plane >= 0) {
        const std::string_view s = Trim(cells[c_plane]);
        const std::optional<long long> v = ParseInt(s);
        if (!s.empty() && !v) return t.Error(r, c_plane, "'" + std::string(s) + "' is not a whole number");
        q.plane_id = v ? static_cast<int>(*v) : -1;
      }
      if (c_filled >= 0) {
        for (std::string_view n : SplitFields(Trim(cells[c_filled]), '|')) {
          if (Trim(n).empty()) continue;
          const std::optional<Joint> jn = JointFromName(Trim(n));
          if (!jn) return t.Error(r, c_filled, "'" + std::string(n) + "' is not a joint name");
          q.filled_mask |= 1u << JointIndex(*jn);
        }
      }
    }
  }
  GAITLIFT_RETURN_IF_ERROR(joints.Validate().WithPrefix(name));
  return joints;
}

StatusOr<JointTrajectories3d> ReadJointsCsv(const std::string& path, std::vector<std::string>* warnings) {
  GAITLIFT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  return ParseJointsCsv(std::move(text), path, warnings);
}

std::string FormatJointsCsv(const JointTrajectories3d& joints) {
  std::string out = "frame,time";
  for (int j = 0; j < kNumJoints; ++j) {
    if (!joints.has_joint[j]) continue;
    const std::string n(kJointNames[j]);
    out += "," + n + "_x," + n + "_y," + n + "_z";
  }
  const bool q = !joints.quality.empty();
  if (q) out += ",reproj_err_px,plane_id,filled";
  const bool c = !joints.contact.empty();
  if (c) out += ",contact_l,contact_r";
  out += '\n';
  for (size_t f = 0; f < joints.num_frames(); ++f) {
    out += std::to_string(joints.frames[f]);
    out += ',';
    if (!std::isnan(joints.times_s[f])) out += FormatDouble(joints.times_s[f]);
    for (int j = 0; j < kNumJoints; ++j) {
      if (!joints.has_joint[j]) continue;
      const Eigen::Vector3d& p = joints.positions[f][j];
      if (p.array().isNaN().any()) {
        out += ",,,";
      } else {
        out += ',' + FormatDouble(p.x()) + ',' + FormatDouble(p.y()) + ',' + FormatDouble(p.z());
      }
    }
    if (q) {
      const FrameQuality& fq = joints.quality[f];
      out += ',';
      if (!std::isnan(fq.reprojection_error_px)) out += FormatFixed(fq.reprojection_error_px, 4);
      out += ',' + (fq.plane_id >= 0 ? std::to_string(fq.plane_id) : std::string()) + ',';
      bool first = true;
      for (int j = 0; j < kNumJoints; ++j) {
        if (fq.filled_mask & (1u << j)) {
          if (!first) out += '|';
          out += kJointNames[j];
          first = false;
        }
      }
    }
    if (c) {
      out += joints.contact[f][0] ? ",1" : ",0";
      out += joints.contact[f][1] ? ",1" : ",0";
    }
    out += '\n';
  }
  return out;
}

}  // namespace gaitlift::io
