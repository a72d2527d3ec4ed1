// --solver ga: the paper's segmentation (section 4.2) over a sequence, one
// leg at a time as a coplanar hip-knee-ankle chain (or, as the paper does,
// each link on its own), each plane solved by the genetic algorithm.
#include <cmath>

#include "ga_sequence.h"
#include "gaitlift/reconstruct/paper_ga.h"

namespace gaitlift::reconstruct {
namespace {

bool Has(const Eigen::Vector2d& p) { return !std::isnan(p.x()); }

}  // namespace

StatusOr<JointTrajectories3d> SolvePaperGa(const SolverInput& in, const LegReconstructorOptions& options,
                                           ReconstructionReport* report) {
  const camera::CameraModel& cam = in.camera;
  const int n = static_cast<int>(in.tracks->num_frames());
  const bool known = in.thigh_m > 0;
  const double leg = known ? in.thigh_m + in.shank_m : 1.0;
  JointTrajectories3d out;
  out.Resize(n);
  out.quality.resize(n);
  const Eigen::Matrix3d Rt = cam.cam_from_world_rotation.transpose();
  const Eigen::Vector3d t = cam.cam_from_world_translation_m;
  GaOptions go;
  go.seed = options.seed;
  go.stop_error = options.ga_stop_error;
  go.max_generations = options.ga_generations;
  size_t planes = 0;
  int plane_counter = 0;
  for (int side = 0; side < 2; ++side) {
    if (!in.legs[side]) continue;
    const LegJoints lj = LegOf(static_cast<Side>(side));
    const Joint chain[3] = {lj.hip, lj.knee, lj.ankle};
    for (Joint j : chain) out.has_joint[JointIndex(j)] = true;
    auto ray = [&](int f, Joint j) -> Eigen::Vector3d {
      const Eigen::Vector2d& p = in.pixels[f][JointIndex(j)];
      if (!Has(p)) return Eigen::Vector3d::Constant(kNaN);
      return Eigen::Vector3d((p.x() - cam.cx_px) / cam.fx_px, (p.y() - cam.cy_px) / cam.fy_px, 1.0).normalized();
    };
    // Depth interval from the apparent leg length (range of a leg of length `leg`).
    double max_angle = 0;
    for (int f = 0; f < n; ++f) {
      const Eigen::Vector3d a = ray(f, lj.hip), b = ray(f, lj.ankle);
      if (Has(in.pixels[f][JointIndex(lj.hip)]) && Has(in.pixels[f][JointIndex(lj.ankle)])) {
        max_angle = std::max(max_angle, std::acos(std::clamp(a.dot(b), -1.0, 1.0)));
      }
    }
    const double range = max_angle > 1e-6 ? leg / max_angle : 5.0;
    go.k_min = 0.7 * range;
    go.k_max = 1.3 * range;
    auto problem = [&](int a, int b) {
      GaProblem p;
      for (int f = a; f < b; ++f) p.rays.push_back({ray(f, chain[0]), ray(f, chain[1]), ray(f, chain[2])});
      if (known) p.known_first_link = in.thigh_m;
      return p;
    };
    // Segmentation: start with 4 frames, grow one frame at a time while the
    // refitted error stays under the threshold, else start a new plane.
    int start = 0;
    while (start < n) {
      int end = std::min(n, start + 4);
      GaOptions first = go;
      first.seed = go.seed + static_cast<std::uint64_t>(start) * 7919u + static_cast<std::uint64_t>(side);
      GaResult res = SolveGa(problem(start, end), first);
      const double base = std::max(res.error, 1e-3);
      while (end < n) {
        GaOptions grow = first;
        grow.max_generations = std::max(5, go.max_generations / 10);
        GaResult next = SolveGa(problem(start, end + 1), grow);
        if (next.error > std::max(options.ga_split_error, 3.0 * base)) break;
        res = next;
        ++end;
      }
      ++planes;
      const int plane_id = plane_counter++;
      for (int f = start; f < end; ++f) {
        for (int i = 0; i < 3; ++i) {
          const double K = res.depths[f - start][i];
          if (std::isnan(K)) continue;
          const Eigen::Vector3d p_cam = K * ray(f, chain[i]);
          out.at(f, chain[i]) = known ? Eigen::Vector3d(Rt * (p_cam - t)) : Eigen::Vector3d(Rt * p_cam / range);
        }
        if (side == 0 || out.quality[f].plane_id < 0) out.quality[f].plane_id = plane_id;
      }
      report->generations_total += static_cast<size_t>(res.generations);
      start = end;
    }
    // Unseen joints: linear in time between their neighbours, flagged.
    for (Joint j : chain) {
      std::vector<int> seen;
      for (int f = 0; f < n; ++f) {
        if (out.at(f, j).allFinite()) seen.push_back(f);
      }
      if (seen.empty()) continue;
      for (int f = 0; f < n; ++f) {
        if (out.at(f, j).allFinite()) continue;
        auto hi = std::lower_bound(seen.begin(), seen.end(), f);
        const int b = hi == seen.end() ? seen.back() : *hi;
        const int a = hi == seen.begin() ? seen.front() : *(hi - 1);
        const double w = b == a ? 0.0 : static_cast<double>(f - a) / (b - a);
        out.at(f, j) = (1 - w) * out.at(a, j) + w * out.at(b, j);
        out.quality[f].filled_mask |= 1u << JointIndex(j);
        ++report->filled;
      }
    }
  }
  for (int f = 0; f < n; ++f) {
    out.frames[f] = in.tracks->frames[f];
    out.times_s[f] = in.tracks->times_s[f];
    if (in.legs[0] && in.legs[1]) out.at(f, Joint::kMidHip) = 0.5 * (out.at(f, Joint::kLHip) + out.at(f, Joint::kRHip));
    // Points lie on their rays: the reprojection error is 0 by construction.
    out.quality[f].reprojection_error_px = 0.0;
  }
  out.has_joint[JointIndex(Joint::kMidHip)] = in.legs[0] && in.legs[1];
  for (const auto& row : in.pixels) {
    for (const auto& p : row) report->observations += Has(p) ? 1 : 0;
  }
  report->windows = planes;
  report->thigh_m = known ? in.thigh_m : in.thigh_m;
  report->shank_m = in.shank_m;
  report->termination = ReconstructionReport::Termination::kConverged;
  report->message = "GA: " + std::to_string(planes) + " planes, " + std::to_string(report->generations_total) +
                    " generations in all";
  report->needs_floor = !known;
  return out;
}

}  // namespace gaitlift::reconstruct
