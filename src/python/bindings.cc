// gaitlift's Python bindings (the `_gaitlift` extension of the `gaitlift`
// package): numpy arrays in and out, the command line's own code paths
// (cli::SolveTracks, cli::BuildExports, the readers and the diff) so that the
// numbers are the command line's bit for bit, the GIL released while
// solving, and errors raised as Python exceptions with the command line's
// messages.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "export_options.h"
#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/atomic_file.h"
#include "gaitlift/exporters/clip_diff.h"
#include "gaitlift/io/track_importers.h"
#include "gaitlift/io/tracks_csv.h"
#include "gaitlift/reconstruct/reference_minimiser.h"
#include "skeleton_plugin.h"
#include "solve_options.h"

namespace py = pybind11;

namespace gaitlift::python {
namespace {

// Exceptions: the classes are made in __init__.py's sight (module attributes).
PyObject* g_error = nullptr;         // gaitlift.Error (base).
PyObject* g_input_error = nullptr;   // gaitlift.InputError: the CLI's exit code 2.
PyObject* g_quality_error = nullptr; // gaitlift.QualityGateError: the CLI's exit code 4.

[[noreturn]] void Raise(const Status& s) {
  PyObject* type = s.code() == StatusCode::kQualityGate ? g_quality_error
                   : s.code() == StatusCode::kInternal  ? g_error
                                                        : g_input_error;
  PyErr_SetString(type, s.message().c_str());
  throw py::error_already_set();
}

template <typename T>
T Take(StatusOr<T> v) {
  if (!v.ok()) Raise(v.status());
  return std::move(v).value();
}

void Check(const Status& s) {
  if (!s.ok()) Raise(s);
}

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A camera from a file path or a dict in the OpenCV FileStorage JSON form
// (image_width, image_height, camera_matrix, distortion_coefficients,
// optional rotation_matrix or rvec and translation or tvec).
camera::CameraModel CameraFrom(const py::object& camera) {
  if (camera.is_none()) Check(InvalidArgument("camera: give a camera file's path or a dict"));
  if (py::isinstance<py::str>(camera) || py::hasattr(camera, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(camera));
    return Take(cli::LoadCamera(path));
  }
  if (!py::isinstance<py::dict>(camera)) Check(InvalidArgument("camera: expected a path or a dict"));
  const std::string text = py::str(py::module_::import("json").attr("dumps")(camera));
  return Take(camera::ParseCamera(text, "camera dict", true));
}

// Joint name -> (F, 2) pixels (NaN = missing), optional times (s), fps.
Tracks2d TracksFrom(const py::dict& tracks, const py::object& times, double fps, const py::object& frames) {
  Tracks2d t;
  long long n = -1;
  std::vector<std::pair<int, Array>> columns;
  for (const auto& [key, value] : tracks) {
    const std::string name = py::str(key);
    const std::optional<Joint> joint = JointFromName(name);
    if (!joint) {
      Check(InvalidArgument("tracks: '" + name + "' is not a joint name (LHip LKnee LAnkle LHeel LToe RHip RKnee "
                            "RAnkle RHeel RToe MidHip)"));
    }
    Array a = py::cast<Array>(value);
    if (a.ndim() != 2 || a.shape(1) != 2) {
      Check(InvalidArgument("tracks['" + name + "']: expected an (F, 2) array of pixels, got shape " +
                            std::string(py::str(py::tuple(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())))))));
    }
    if (n >= 0 && a.shape(0) != n) {
      Check(InvalidArgument("tracks['" + name + "']: " + std::to_string(a.shape(0)) + " frames, the others " +
                            std::to_string(n)));
    }
    n = a.shape(0);
    columns.push_back({JointIndex(*joint), std::move(a)});
  }
  if (n <= 0) Check(InvalidArgument("tracks: no joints, or no frames"));
  t.Resize(static_cast<size_t>(n));
  for (auto& [j, a] : columns) {
    t.has_joint[j] = true;
    auto v = a.unchecked<2>();
    for (long long f = 0; f < n; ++f) {
      const double x = v(f, 0), y = v(f, 1);
      if (std::isfinite(x) && std::isfinite(y)) t.points[f][j] = {x, y, 1.0};
    }
  }
  std::vector<long long> numbers;
  if (!frames.is_none()) numbers = py::cast<std::vector<long long>>(frames);
  if (!numbers.empty() && numbers.size() != static_cast<size_t>(n)) {
    Check(InvalidArgument("frames: " + std::to_string(numbers.size()) + " numbers for " + std::to_string(n) + " frames"));
  }
  std::vector<double> ts;
  if (!times.is_none()) {
    Array a = py::cast<Array>(times);
    if (a.ndim() != 1 || a.shape(0) != n) Check(InvalidArgument("times: expected one time (s) per frame"));
    ts.assign(a.data(), a.data() + n);
  }
  for (long long f = 0; f < n; ++f) {
    t.frames[f] = numbers.empty() ? f : numbers[f];
    t.times_s[f] = ts.empty() ? static_cast<double>(t.frames[f]) / fps : ts[f];
  }
  Check(t.Validate().WithPrefix("tracks"));
  return t;
}

py::dict JointsDict(const JointTrajectories3d& j) {
  py::dict out;
  const size_t n = j.num_frames();
  for (int k = 0; k < kNumJoints; ++k) {
    if (!j.has_joint[k]) continue;
    Array a({static_cast<py::ssize_t>(n), py::ssize_t{3}});
    auto v = a.mutable_unchecked<2>();
    for (size_t f = 0; f < n; ++f) {
      for (int c = 0; c < 3; ++c) v(f, c) = j.positions[f][k][c];
    }
    out[py::str(std::string(kJointNames[k]))] = a;
  }
  return out;
}

JointTrajectories3d JointsFrom(const py::dict& joints, const py::object& times, const py::object& frames) {
  JointTrajectories3d t;
  long long n = -1;
  for (const auto& [key, value] : joints) {
    const std::string name = py::str(key);
    const std::optional<Joint> joint = JointFromName(name);
    if (!joint) Check(InvalidArgument("joints: '" + name + "' is not a joint name"));
    Array a = py::cast<Array>(value);
    if (a.ndim() != 2 || a.shape(1) != 3) Check(InvalidArgument("joints['" + name + "']: expected an (F, 3) array (metres)"));
    if (n < 0) {
      n = a.shape(0);
      t.Resize(static_cast<size_t>(n));
    } else if (a.shape(0) != n) {
      Check(InvalidArgument("joints['" + name + "']: " + std::to_string(a.shape(0)) + " frames, the others " + std::to_string(n)));
    }
    const int k = JointIndex(*joint);
    t.has_joint[k] = true;
    auto v = a.unchecked<2>();
    for (long long f = 0; f < n; ++f) t.positions[f][k] = Eigen::Vector3d(v(f, 0), v(f, 1), v(f, 2));
  }
  if (n <= 0) Check(InvalidArgument("joints: no joints, or no frames"));
  const std::vector<long long> numbers = frames.is_none() ? std::vector<long long>() : py::cast<std::vector<long long>>(frames);
  const std::vector<double> ts = times.is_none() ? std::vector<double>() : py::cast<std::vector<double>>(times);
  for (long long f = 0; f < n; ++f) {
    t.frames[f] = static_cast<size_t>(f) < numbers.size() ? numbers[f] : f;
    t.times_s[f] = static_cast<size_t>(f) < ts.size() ? ts[f] : static_cast<double>(t.frames[f]) / 30.0;
  }
  Check(t.Validate().WithPrefix("joints"));
  return t;
}

py::dict ReportDict(const reconstruct::ReconstructionReport& r, const cli::SolveOutcome& o) {
  py::dict d;
  d["solver"] = r.solver;
  d["frames"] = r.frames;
  d["input_frames"] = r.input_frames;
  d["observations"] = r.observations;
  d["outliers"] = r.outliers;
  d["filled"] = r.filled;
  d["rms_reprojection_error_px"] = r.rms_reprojection_error_px;
  d["thigh_m"] = r.thigh_m;
  d["shank_m"] = r.shank_m;
  d["pelvis_width_m"] = r.pelvis_width_m;
  d["floor_rise_m"] = r.floor_rise_m;
  d["metric"] = r.metric;
  d["scale_source"] = r.scale_source;
  d["world_source"] = r.world_source;
  d["seconds"] = r.seconds;
  d["message"] = r.message;
  d["warnings"] = r.warnings;
  d["swaps"] = o.swaps;
  py::dict q;
  q["passed"] = r.quality.passed();
  q["points"] = r.quality.points;
  q["outliers"] = r.quality.outliers;
  q["expected"] = r.quality.expected;
  q["knee_forward_fraction"] = r.quality.knee_forward_fraction;
  q["thigh_correlation"] = r.quality.thigh_correlation;
  q["outlier_px"] = r.quality.outlier_px;
  q["rms_all_px"] = r.quality.rms_all_px;
  q["thigh_ratio"] = r.quality.thigh_ratio;
  q["shank_ratio"] = r.quality.shank_ratio;
  q["iteration_limit"] = r.quality.iteration_limit;
  q["frames"] = r.quality.frames;
  q["frames_ankle_unseen"] = r.quality.frames_ankle_unseen;
  q["frames_ankle_outside"] = r.quality.frames_ankle_outside;
  q["failures"] = r.quality.failures;
  q["summary"] = r.quality.Summary();
  d["quality"] = q;
  d["forced"] = o.forced;
  return d;
}

// The solve options a keyword may set: the command line's long names with
// '_' for '-' (noise_px, prior_splay_deg, ...).
void SetOption(cli::SolveArgs* a, const std::string& key, const py::handle& v) {
  reconstruct::LegReconstructorOptions& o = a->options;
  const std::map<std::string, double*> numbers = {
      {"noise_px", &o.noise_px},
      {"robust_loss_px", &o.robust_loss_px},
      {"window", &o.window_s},
      {"segment", &o.segment_s},
      {"prior_tilt_deg", &o.max_tilt_deg},
      {"prior_tilt_mean_deg", &o.tilt_mean_deg},
      {"prior_stance_width_deg", &o.stance_width_deg},
      {"prior_walk_stance_deg", &o.walk_stance_deg},
      {"prior_stance_tilt_deg", &o.stance_tilt_deg},
      {"prior_leg_yaw_deg", &o.leg_yaw_deg},
      {"prior_splay_deg", &o.splay_deg},
      {"prior_pelvis_yaw_deg", &o.pelvis_yaw_deg},
      {"prior_travel_deg", &o.travel_heading_deg},
      {"prior_pelvis_roll_deg", &o.pelvis_roll_deg},
      {"prior_hip_accel", &o.hip_accel_m_s2},
      {"prior_pendulum", &o.pendulum_legs},
      {"prior_joint_accel", &o.joint_accel_rad_s2},
      {"prior_pelvis_accel", &o.pelvis_accel_rad_s2},
      {"prior_floor_m", &o.floor_sigma_m},
      {"prior_floor_below_m", &o.floor_below_sigma_m},
      {"prior_toe_floor_m", &o.toe_floor_sigma_m},
      {"prior_cycle_deg", &o.cycle_sigma_deg},
      {"prior_thigh_sum_deg", &o.thigh_sum_sigma_deg},
      {"prior_foot_deg", &o.foot_angle_sigma_deg},
      {"prior_stance_slip", &o.stance_slip_m_s},
      {"prior_floor_change_m", &o.floor_change_m},
      {"fps", &a->fps},
  };
  if (const auto it = numbers.find(key); it != numbers.end()) {
    *it->second = py::cast<double>(v);
  } else if (key == "solver") {
    a->solver = py::cast<std::string>(v);
    if (a->solver != "robust" && a->solver != "ga") Check(InvalidArgument("solver: expected 'robust' or 'ga'"));
  } else if (key == "minimiser" || key == "minimizer") {
    a->minimiser = py::cast<std::string>(v);
  } else if (key == "max_iterations") {
    o.max_iterations = py::cast<int>(v);
  } else if (key == "threads") {
    a->threads = py::cast<int>(v);
  } else if (key == "seed") {
    o.seed = py::cast<std::uint64_t>(v);
  } else if (key == "normalise" || key == "normalize") {
    a->normalise = py::cast<bool>(v);
  } else if (key == "keep_swaps") {
    a->keep_swaps = py::cast<bool>(v);
  } else if (key == "force") {
    a->force = py::cast<bool>(v);
  } else if (key == "frames") {
    a->frames = py::cast<std::string>(v);
  } else {
    Check(InvalidArgument("reconstruct: unknown option '" + key + "' (the command line's solve options, '-' as '_')"));
  }
}

py::tuple Reconstruct(const py::dict& tracks, const py::object& times, const py::object& camera, const py::object& thigh,
                      const py::object& shank, const py::object& height, const py::object& frames, const py::kwargs& kw) {
  cli::SolveArgs args;
  for (const auto& [k, v] : kw) SetOption(&args, py::str(k), v);
  if (!thigh.is_none()) args.thigh_m = py::cast<double>(thigh);
  if (!shank.is_none()) args.shank_m = py::cast<double>(shank);
  if (!height.is_none()) args.height_m = py::cast<double>(height);
  Check(cli::PrepareSolveOptions(args));
  const camera::CameraModel cam = CameraFrom(camera);
  Tracks2d t = TracksFrom(tracks, times, args.fps, frames);
  cli::SolveOutcome outcome;
  StatusOr<JointTrajectories3d> joints = Status::Ok();
  {
    py::gil_scoped_release release;
    joints = cli::SolveTracks(std::move(t), cam, args, "tracks", &outcome);
  }
  const JointTrajectories3d j = Take(std::move(joints));
  return py::make_tuple(JointsDict(j), ReportDict(outcome.report, outcome), j.frames, j.times_s);
}

py::tuple ReadTracks(const std::string& path, const std::string& format, const std::string& keypoints,
                     const std::string& joint_map, double fps, const py::object& camera, const py::object& image_size) {
  int w = 0, h = 0;
  if (!camera.is_none()) {
    const camera::CameraModel cam = CameraFrom(camera);
    w = cam.image_width_px;
    h = cam.image_height_px;
  }
  if (!image_size.is_none()) {
    const auto wh = py::cast<std::pair<int, int>>(image_size);
    w = wh.first;
    h = wh.second;
  }
  std::vector<std::string> warnings;
  Tracks2d t = Take(cli::LoadTracks(path, format, keypoints, joint_map, fps, w, h, &warnings, nullptr));
  py::dict out;
  const size_t n = t.num_frames();
  for (int k = 0; k < kNumJoints; ++k) {
    if (!t.has_joint[k]) continue;
    Array a({static_cast<py::ssize_t>(n), py::ssize_t{2}});
    auto v = a.mutable_unchecked<2>();
    for (size_t f = 0; f < n; ++f) {
      const Observation2d& o = t.points[f][k];
      v(f, 0) = o.valid() ? o.x_px : kNaN;
      v(f, 1) = o.valid() ? o.y_px : kNaN;
    }
    out[py::str(std::string(kJointNames[k]))] = a;
  }
  return py::make_tuple(out, t.frames, t.times_s, warnings);
}

cli::ExportArgs ExportArgsFrom(const std::string& skeleton, const std::string& skeleton_map, bool arm_swing) {
  cli::ExportArgs e;
  e.skeleton = skeleton;
  e.skeleton_map = skeleton_map;
  e.arm_swing = arm_swing;
  e.threads = cli::CoreCount();
  return e;
}

// Retargets and returns the joints of the driven skeleton (its hips, knees,
// ankles, toes), as the command line's --joints-out writes them.
py::dict Retarget(const py::dict& joints, const py::object& times, const py::object& frames, const std::string& skeleton,
                  const std::string& skeleton_map, bool arm_swing) {
  const JointTrajectories3d j = JointsFrom(joints, times, frames);
  cli::ExportArgs e = ExportArgsFrom(skeleton, skeleton_map, arm_swing);
  e.joints_out = "skeleton_joints.csv";
  std::ostringstream quiet;
  std::vector<PendingFile> files;
  {
    py::gil_scoped_release release;
    auto built = cli::BuildExports(j, e, quiet, true);
    if (!built.ok()) {
      py::gil_scoped_acquire acquire;
      Raise(built.status());
    }
    files = std::move(built).value();
  }
  const JointTrajectories3d driven = Take(io::ParseJointsCsv(files.back().content, "skeleton joints", nullptr));
  return JointsDict(driven);
}

void Write(const std::string& path, const py::dict& joints, const py::object& times, const py::object& frames,
           const std::string& skeleton, const std::string& skeleton_map, bool arm_swing, const std::string& bvh_units,
           const std::string& bvh_order, bool mesh) {
  const JointTrajectories3d j = JointsFrom(joints, times, frames);
  cli::ExportArgs e = ExportArgsFrom(skeleton, skeleton_map, arm_swing);
  e.outputs = {path};
  e.bvh_units = bvh_units;
  e.bvh_order = bvh_order;
  e.no_mesh = !mesh;
  Check(cli::CheckExportPaths(e, {}));
  std::ostringstream quiet;
  py::gil_scoped_release release;
  Status s = Status::Ok();
  auto files = cli::BuildExports(j, e, quiet, true);
  s = files.ok() ? WriteFilesAtomically(*files) : files.status();
  if (!s.ok()) {
    py::gil_scoped_acquire acquire;
    Raise(s);
  }
}

py::tuple Diff(const std::string& a, const std::string& b, double tol_pos, double tol_rot_deg) {
  exporters::DiffOptions o;
  o.tol_pos = tol_pos;
  o.tol_rot_deg = tol_rot_deg;
  const exporters::DiffResult r = Take(exporters::DiffClips(a, b, o));
  return py::make_tuple(r.equal, r.Summary(a, b), r.Json(a, b));
}

}  // namespace
}  // namespace gaitlift::python

PYBIND11_MODULE(_gaitlift, m) {
  using namespace gaitlift::python;
  m.doc() = "gaitlift's C++ core (use the gaitlift package, not this module).";
  // Skeleton files through the loader linked here, not the CLI's plugin (which is found beside the gaitlift binary).
  gaitlift::cli::UseSkeletonLoader(&gaitlift::io::LoadSkeleton);
  // And the reference minimiser (minimiser="ceres"), linked here too.
  gaitlift::reconstruct::UseReferenceMinimiser(gaitlift::reconstruct::CeresMinimiser());
  m.def("set_exceptions", [](py::object error, py::object input_error, py::object quality_error) {
    g_error = error.release().ptr();
    g_input_error = input_error.release().ptr();
    g_quality_error = quality_error.release().ptr();
  });
  m.def("reconstruct", &Reconstruct, py::arg("tracks"), py::arg("times"), py::arg("camera"), py::arg("thigh"),
        py::arg("shank"), py::arg("height"), py::arg("frames"));
  m.def("read_tracks", &ReadTracks, py::arg("path"), py::arg("format"), py::arg("keypoints"), py::arg("joint_map"),
        py::arg("fps"), py::arg("camera"), py::arg("image_size"));
  m.def("retarget", &Retarget, py::arg("joints"), py::arg("times"), py::arg("frames"), py::arg("skeleton"),
        py::arg("skeleton_map"), py::arg("arm_swing"));
  m.def("write", &Write, py::arg("path"), py::arg("joints"), py::arg("times"), py::arg("frames"), py::arg("skeleton"),
        py::arg("skeleton_map"), py::arg("arm_swing"), py::arg("bvh_units"), py::arg("bvh_order"), py::arg("mesh"));
  m.def("diff", &Diff, py::arg("a"), py::arg("b"), py::arg("tol_pos"), py::arg("tol_rot_deg"));
}
