// Is the fit a walking person? The quality gate `convert` and `reconstruct`
// apply before they write anything.
//
// The measures are taken over every observation of the frames solved,
// including those the robust loss set aside, so that a fit which explains
// only part of its input does not look good:
// - the RMS reprojection error (pixels) and the fraction of points further
//   than the outlier distance from the fit (the solver's, or three times the
//   median residual where the tracks are noisier than --noise-px says);
// - the left and right legs' apparent lengths (each limb's long end over
//   the sequence, in metres at the subject's depth): a person's legs agree,
//   to within perspective and the pelvis's width;
// - the share of the legs' points seen in the frames solved: where most are
//   out of the image (or not tracked) the fit is mostly the priors' guess;
// - the share of frames in which a fitted knee bends forwards (more than
//   15 degrees, in the plane the hips face): no walker's does; a fit does
//   where it mistook a leg's swing in depth, seen from the front or back;
// - the correlation of the two thighs' swing: a walker's alternate;
// - whether the minimiser stopped at its iteration limit (reported);
// - frames where the tracked person changes (an identity switch: the legs
//   jump further than they can move), found before the solve.
// A measure beyond its threshold is one line in `failures`, naming the
// measure, its value and the threshold.
#pragma once

#include <string>
#include <vector>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/core/types.h"

namespace gaitlift::reconstruct {

struct QualityOptions {
  // Points further than the outlier distance from the fit. Real detectors on
  // real video reach 10-21 % (docs/benchmarks.md); random points 94 %.
  double max_outlier_fraction = 0.30;
  // RMS over all points, in units of max(1 px, the expected noise), for a
  // 640x480 image; larger images allow proportionally more (their diagonal
  // over 800 px): detectors err in parts of the person, not in pixels.
  double max_rms_px = 15.0;
  // The longer leg's apparent length over the shorter's, each limb (a person
  // balancing on one leg with the other raised reaches 1.41).
  double max_leg_ratio = 1.6;
  // The share of the tracked leg points (each frame solved, each joint the
  // output has) that is observed. Below a half, on 400 walks placed at
  // random (scripts/bench --sweep), every fit was more than 100 mm off
  // (median 260 mm); from 0.8 up the median was 32-42 mm.
  double min_seen_fraction = 0.5;
  // Frames with a knee bent forwards by more than 15 degrees. On those 400
  // walks no fit within 50 mm had more than 5 % (the bench's turns and
  // loops at most 3 %); 7 of the 17 over 100 mm that passed otherwise had
  // more than 10 %.
  double max_knee_forward_fraction = 0.10;
  // The correlation of the two thighs' swing (their angles from the
  // vertical, forwards positive) over the frames solved, where they span at
  // least min_swing_s: a walker's swing in turn, -0.77 to -0.93 on the
  // walks of ../shared/data/mocap (the elderly walk's short steps -0.80),
  // -0.75 to -0.93 in the bench's fits of them; a person balancing on one
  // leg, 0.0 (real tracks, docs/benchmarks.md "Walking is the thighs'
  // swing in turn").
  double max_thigh_correlation = -0.2;
  double min_swing_s = 1.5;
  Status Validate() const;
};

struct QualityReport {
  size_t points = 0;           // Observations of the frames solved.
  size_t outliers = 0;         // Of them, further than outlier_px from the fit.
  double outlier_px = 0.0;     // The distance that made an outlier (pixels).
  double rms_all_px = 0.0;     // Over all of them.
  double thigh_ratio = 1.0;    // Longer / shorter apparent thigh (1 when a leg is missing).
  double shank_ratio = 1.0;
  size_t expected = 0;                // Leg points the frames solved could show (frames x joints output).
  double knee_forward_fraction = 0.0;  // Frames with a knee bent forwards by more than 15 degrees.
  double thigh_correlation = kNaN;     // The thighs' swing, left against right (NaN: too short to tell).
  bool iteration_limit = false;       // A solve stopped at its iteration limit.
  // Not a gate measure but a warning's: the frames measured, those in which
  // a tracked leg's ankle is not observed, and of those the frames where
  // the fit puts such an ankle outside the image (the feet below its edge).
  size_t frames = 0;
  size_t frames_ankle_unseen = 0;
  size_t frames_ankle_outside = 0;
  std::vector<std::string> failures;  // One line per measure past its threshold.
  // A failure says the tracks do not fit one person seen by this camera
  // (outliers, RMS, unequal legs, jumps), as against too little of the legs
  // seen or a fit no walker could be.
  bool tracks_misfit = false;
  bool passed() const { return failures.empty(); }
  std::string Summary() const;  // One line: the measures and the verdict.
};

// The measures of a solved sequence: `joints` (world) against the undistorted
// observations `pixels` ([frame][joint], NaN when unseen) of the same frames.
QualityReport MeasureQuality(const JointTrajectories3d& joints,
                             const std::vector<std::array<Eigen::Vector2d, kNumJoints>>& pixels,
                             const camera::CameraModel& camera, double noise_px, double outlier_px,
                             bool iteration_limit, const QualityOptions& options);

// Stretches of frames [begin, end) in which one person is followed: a new
// stretch starts where the legs' centre in the image jumps further than a
// person moves (half the legs' apparent size, plus three leg lengths a
// second for the time since the last frame seen), both measured over the
// leg points seen in both frames (legs leaving the image change which are
// seen). Frames with too little seen (fewer than three leg points, or in
// common with the last) join the stretch they fall in.
struct Stretch {
  size_t begin = 0, end = 0;
};
std::vector<Stretch> SubjectStretches(const std::vector<std::array<Eigen::Vector2d, kNumJoints>>& pixels,
                                      const std::vector<double>& times_s);

// Stretches of frames [begin, end) in which the subject is in view: a gap of
// at least min_gap_s in which no joint is seen (the walker out of the image)
// ends one. Each stretch begins and ends on a frame with a joint seen; a
// sequence with none seen has none.
std::vector<Stretch> SeenStretches(const std::vector<std::array<Eigen::Vector2d, kNumJoints>>& pixels,
                                   const std::vector<double>& times_s, double min_gap_s);

// The stretch without its first and last frames in which fewer than two
// thirds of the tracked legs' hip, knee and ankle points are seen (four of
// six: the walker entering or leaving the image, whose points out of it can
// only be extrapolated); the stretch as it is when no frame of it has that
// many seen.
Stretch MostlySeenPart(const std::vector<std::array<Eigen::Vector2d, kNumJoints>>& pixels, Stretch stretch,
                       const std::array<bool, 2>& legs);

// The tracked legs' hips, knees and ankles seen in no frame of the stretch,
// by name and space-separated ("" when each is seen at least once): a
// stretch without one cannot be solved for that leg, only made up.
std::string UnseenLegJoints(const std::vector<std::array<Eigen::Vector2d, kNumJoints>>& pixels, Stretch stretch,
                            const std::array<bool, 2>& legs);

}  // namespace gaitlift::reconstruct
