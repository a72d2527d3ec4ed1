// Long sequences for the robust solver: overlapping segments solved in
// parallel and stitched (see robust_solver.h).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gaitlift/core/heap.h"
#include "gaitlift/core/text.h"
#include "robust_solver.h"

namespace gaitlift::reconstruct {
namespace {

// Long sequences are solved in overlapping segments (bounded memory, time
// linear in length, segments in parallel); each overlap is cut where its
// two segments agree best. Segment boundaries depend only on the frame count, so the
// result does not depend on the number of threads.
struct Segment {
  int begin = 0, end = 0;  // [begin, end) frames.
};

// As few segments of at most `length` frames as cover the sequence, all of
// one length (the last may be a frame or so shorter), so that threads
// finish together: 10,000 frames at 30 fps make twelve of 861 frames.
std::vector<Segment> Segments(int n, int length, int overlap) {
  if (n <= length) return {{0, n}};
  const int count = (n - overlap + (length - overlap) - 1) / (length - overlap);
  const int step = (n - overlap + count - 1) / count;
  std::vector<Segment> segs;
  for (int k = 0; k < count; ++k) {
    const int b = k * step;
    segs.push_back({b, k + 1 == count ? n : std::min(n, b + step + overlap)});
  }
  return segs;
}

}  // namespace

Tracks2d SliceTracks(const Tracks2d& tracks, size_t begin, size_t end) {
  Tracks2d t;
  t.has_joint = tracks.has_joint;
  t.frames.assign(tracks.frames.begin() + static_cast<long>(begin), tracks.frames.begin() + static_cast<long>(end));
  t.times_s.assign(tracks.times_s.begin() + static_cast<long>(begin), tracks.times_s.begin() + static_cast<long>(end));
  t.points.assign(tracks.points.begin() + static_cast<long>(begin), tracks.points.begin() + static_cast<long>(end));
  return t;
}

StatusOr<JointTrajectories3d> SolveRobust(const SolverInput& in, const LegReconstructorOptions& options,
                                          ReconstructionReport* report, const ProgressCallback& progress) {
  const int n = static_cast<int>(in.tracks->num_frames());
  const int length = std::max(60, static_cast<int>(std::lround(options.segment_s * in.fps)));
  const int overlap = std::max(8, static_cast<int>(std::lround(1.0 * in.fps)));
  const std::vector<Segment> segs = Segments(n, length, overlap);
  if (segs.size() == 1) {  // No pool of segments: the segment's solve may use the threads.
    return SolveRobustSegment(in, options, report, options.num_threads);
  }
  // Each segment gets its own slice of the pixels, made by the worker that
  // solves it and freed after (slices of all of them at once would hold the
  // tracks twice over: 800 MB at 1M frames). A copy of `in` with all the
  // pixels would make memory quadratic in the length: assign keeps capacity.
  SolverInput base = in;
  base.segment_of_many = true;
  std::vector<std::array<Eigen::Vector2d, kNumJoints>>().swap(base.pixels);
  std::vector<StatusOr<JointTrajectories3d>> results(segs.size(), Status(Internal("segment not solved")));
  std::vector<ReconstructionReport> reports(segs.size());
  // One subject, one set of limb lengths: with the lengths free, a first
  // pass finds the lengths of some segments (all of them, or eight spread
  // evenly over a long input: a median needs no more, and the first pass
  // would otherwise double the time), and every segment is solved again
  // holding their observation-weighted median.
  // (Given lengths held loosely share the thigh's share of the leg alike.)
  const bool given_lengths = in.thigh_m > 0 && in.shank_m > 0;
  const bool free_lengths = !given_lengths || options.thigh_ratio_sigma > 0;
  const int passes = free_lengths ? 2 : 1;
  constexpr size_t kProbes = 8;
  std::vector<size_t> probe;
  for (size_t k = 0; k < std::min(kProbes, segs.size()); ++k) {
    probe.push_back(segs.size() <= kProbes ? k : (k * (segs.size() - 1) + (kProbes - 1) / 2) / (kProbes - 1));
  }
  const size_t total_work = free_lengths ? probe.size() + segs.size() : segs.size();
  const int threads = std::max(1, std::min<int>(options.num_threads, static_cast<int>(segs.size())));
  // With the scale from the floor, where each probe's first solve ended: its
  // second starts there, with the shared lengths, and runs only the last
  // stage. Not where only the thigh's share is shared (given lengths held
  // loosely, or no floor): there a second solve from the start found other,
  // better optima on two of four walks (docs/benchmarks.md, "The second pass
  // from the first").
  const bool floor_scale = !given_lengths && in.world_from_extrinsics && !options.normalise;
  std::vector<std::shared_ptr<SegmentEnd>> ends(segs.size());
  size_t done = 0;
  std::mutex progress_mutex;
  std::string shared_lengths;  // The warning that says what was shared; empty when nothing was.
  for (int pass = 0; pass < passes; ++pass) {
    if (pass == 1) {
      std::vector<std::pair<double, double>> legs, ratios;  // (value, weight)
      for (size_t k : probe) {
        const double leg = reports[k].thigh_m + reports[k].shank_m, w = static_cast<double>(reports[k].observations);
        if (!(leg > 0) || !(w > 0)) continue;
        legs.push_back({leg, w});
        ratios.push_back({reports[k].thigh_m / leg, w});
      }
      if (!legs.empty()) {  // Else (no segment found lengths) each is solved alone again.
        auto weighted_median = [](std::vector<std::pair<double, double>> v) {
          std::sort(v.begin(), v.end());
          double total = 0, sum = 0;
          for (const auto& [x, w] : v) total += w;
          for (const auto& [x, w] : v) {
            sum += w;
            if (sum >= 0.5 * total) return x;
          }
          return v.back().first;
        };
        const double leg = weighted_median(legs), ratio = weighted_median(ratios);
        if (floor_scale) base.shared_scale = leg;
        base.shared_thigh_ratio = ratio;
        const auto range = [](const std::vector<std::pair<double, double>>& v) {
          const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
          return FormatFixed(lo->first, 4) + " to " + FormatFixed(hi->first, 4);
        };
        shared_lengths =
            "one subject, one set of limb lengths: the " + std::to_string(segs.size()) +
            " segments share the median of " +
            (probe.size() == segs.size() ? std::string("theirs")
                                         : std::to_string(probe.size()) + " spread over the input") +
            " (" +
            (base.shared_scale > 0 ? "leg " + FormatFixed(leg, 4) + " m; each alone found " + range(legs) + " m, "
                                   : std::string()) +
            "thigh " + FormatFixed(ratio, 4) + " of the leg; each alone " + range(ratios) + ")";
      }
    }
    std::atomic<size_t> next{0};
    // The jobs' segments: the probes (first pass), or all, the probes last
    // (their second solve is short, so the threads finish together).
    std::vector<size_t> order = probe;
    if (!(pass == 0 && free_lengths)) {
      order.clear();
      for (size_t k = 0; k < segs.size(); ++k) {
        if (!ends[k]) order.push_back(k);
      }
      for (size_t k = 0; k < segs.size(); ++k) {
        if (ends[k]) order.push_back(k);
      }
    }
    const size_t jobs = order.size();
    auto work = [&] {
      for (size_t i = next++; i < jobs; i = next++) {
        const size_t k = order[i];
        const Segment& g = segs[k];
        // A probe is solved again from where its first solve stopped (its
        // coarse pass, when it has one), even with nothing shared.
        const Tracks2d sub_tracks = SliceTracks(*in.tracks, static_cast<size_t>(g.begin), static_cast<size_t>(g.end));
        SolverInput sub_in = base;
        sub_in.tracks = &sub_tracks;
        sub_in.pixels.assign(in.pixels.begin() + g.begin, in.pixels.begin() + g.end);
        results[k] = SolveRobustSegment(sub_in, options, &reports[k], 1, pass == 0 && floor_scale ? &ends[k] : nullptr,
                                        pass == 1 ? ends[k].get() : nullptr);
        if (pass == 1) ends[k].reset();
        if (progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress(++done, total_work);
        }
      }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < std::min<int>(threads, static_cast<int>(jobs)); ++i) {
      pool.emplace_back([&] {
        // A worker's own malloc arena in huge pages too (a glibc arena heap
        // is at most 64 MiB; one segment's solve uses ~25 MiB).
        AdviseHugePagesForThreadHeap(48u << 20);
        work();
      });
    }
    work();
    for (std::thread& th : pool) th.join();
    std::sort(order.begin(), order.end());  // The first failure in time, whatever the threads.
    for (size_t k : order) {
      if (!results[k].ok()) return results[k].status();
    }
  }
  // Stitch: in an overlap the weight moves linearly from one segment to the next.
  JointTrajectories3d out = *results[0];
  out.Resize(n);
  out.quality.assign(n, FrameQuality());
  out.has_joint = results[0]->has_joint;
  double sum2 = 0, count = 0;
  // The caller's fields (frames, where scale and world come from, warnings)
  // stay; the solver's come from the segments.
  ReconstructionReport caller = std::move(*report);
  *report = reports[0];
  report->frames = caller.frames;
  report->scale_source = std::move(caller.scale_source);
  report->world_source = std::move(caller.world_source);
  report->warnings = std::move(caller.warnings);
  report->observations = report->filled = report->outliers = report->windows = 0;
  report->final_cost = 0.0;
  if (!shared_lengths.empty()) report->warnings.push_back(shared_lengths);
  // Stitch: each overlap is cut at the frame where its two segments' joints
  // agree best, so every frame is one segment's rigid pose (a blend of two
  // poses that disagree shortens the limbs between them).
  int plane_base = 0;
  for (size_t k = 0; k < segs.size(); ++k) {
    const JointTrajectories3d& r = *results[k];
    const Segment& g = segs[k];
    int from = g.begin;
    if (k > 0) {
      const JointTrajectories3d& prev = *results[k - 1];
      double best = INFINITY;
      for (int f = g.begin; f < std::min(segs[k - 1].end, g.end); ++f) {
        double worst = 0;
        for (int j = 0; j < kNumJoints; ++j) {
          if (!out.has_joint[j]) continue;
          worst = std::max(worst, (prev.positions[f - segs[k - 1].begin][j] - r.positions[f - g.begin][j]).norm());
        }
        if (worst < best) {
          best = worst;
          from = f;
        }
      }
    }
    for (int f = from; f < g.end; ++f) {
      const size_t i = static_cast<size_t>(f - g.begin);
      out.positions[f] = r.positions[i];
      out.quality[f] = r.quality[i];
      out.quality[f].plane_id = r.quality[i].plane_id + plane_base;
      out.frames[f] = in.tracks->frames[f];
      out.times_s[f] = in.tracks->times_s[f];
    }
    const ReconstructionReport& rep = reports[k];
    report->windows += rep.windows;
    report->final_cost += rep.final_cost;
    if (rep.termination == ReconstructionReport::Termination::kNoConvergence) report->termination = rep.termination;
    plane_base += static_cast<int>(rep.windows);
  }
  for (const FrameQuality& q : out.quality) report->filled += static_cast<size_t>(__builtin_popcount(q.filled_mask));
  // Observations, outliers and the RMS of the stitched whole, each frame once
  // (the segments' own reports count their overlaps twice).
  const double outlier_px = std::max(5.0 * options.noise_px, options.robust_loss_px);
  const Eigen::Matrix3d& R = in.camera.cam_from_world_rotation;
  const Eigen::Vector3d& t = in.camera.cam_from_world_translation_m;
  for (int f = 0; f < n; ++f) {
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Vector2d& p = in.pixels[f][j];
      if (!out.has_joint[j] || j == JointIndex(Joint::kMidHip) || std::isnan(p.x())) continue;
      ++report->observations;
      const Eigen::Vector3d c = R * out.positions[f][j] + t;
      const Eigen::Vector2d q(in.camera.fx_px * c.x() / c.z() + in.camera.cx_px, in.camera.fy_px * c.y() / c.z() + in.camera.cy_px);
      const double e2 = (q - p).squaredNorm();
      if (!(std::sqrt(e2) <= outlier_px)) {
        ++report->outliers;
        continue;
      }
      sum2 += e2;
      ++count;
    }
  }
  report->rms_reprojection_error_px = count > 0 ? std::sqrt(sum2 / count) : kNaN;
  // The lengths of the whole: shared, or (given) the same in every segment.
  report->thigh_m = reports[0].thigh_m;
  report->shank_m = reports[0].shank_m;
  std::vector<double> pelvis;
  for (const ReconstructionReport& r : reports) pelvis.push_back(r.pelvis_width_m);
  std::nth_element(pelvis.begin(), pelvis.begin() + static_cast<long>(pelvis.size() / 2), pelvis.end());
  report->pelvis_width_m = pelvis[pelvis.size() / 2];  // The segments' median.
  for (const ReconstructionReport& r : reports) {
    if (std::isfinite(r.floor_rise_m) && !(std::abs(r.floor_rise_m) <= std::abs(report->floor_rise_m))) {
      report->floor_rise_m = r.floor_rise_m;
    }
  }
  report->message = std::to_string(segs.size()) + " segments of up to " + std::to_string(length) + " frames (" +
                    std::to_string(overlap) + " overlapping), solved on " + std::to_string(threads) + " threads; " +
                    reports[0].message;
  return out;
}

}  // namespace gaitlift::reconstruct
