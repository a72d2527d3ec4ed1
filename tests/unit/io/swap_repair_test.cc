// Left/right swap repair on real walking seen from the side: the swaps a
// tracker makes at leg crossings are found and undone exactly, and clean
// tracks are left alone.
#include "gaitlift/io/swap_repair.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "gaitlift/camera/camera_model.h"
#include "gaitlift/synth/mocap_joints.h"
#include "gaitlift/synth/synth.h"
#include "test_data.h"

namespace gaitlift::io {
namespace {

const char* const kWalks[] = {"bandai_1_walk_normal_001", "bandai_2_walk-turn-left_normal_001", "cmu_ccrig_002_01",
                              "cmu_ccrig_007_04", "cmu_cgspeedmax_131_01", "sfu_nus_0005_Walking001"};

// The walks of kWalks the test data holds (the CMU ones are always there).
std::vector<const char*> Walks() {
  std::vector<const char*> out;
  for (const char* clip : kWalks) {
    if (!test::DataFile("mocap/" + std::string(clip) + ".bvh").empty()) out.push_back(clip);
  }
  return out;
}

Tracks2d Synth(const std::string& clip, double yaw_deg, double noise_px, double dropout) {
  const std::string path = test::DataFile("mocap/" + clip + ".bvh");
  auto doc = bvh::ReadBvh(path);
  EXPECT_TRUE(doc.ok()) << doc.status().message();
  synth::MocapReport mr;
  auto truth = synth::MocapToJoints(*doc, synth::MocapOptions(), &mr);
  EXPECT_TRUE(truth.ok());
  synth::CameraPlacement place;
  place.yaw_deg = yaw_deg;
  const camera::CameraModel cam = synth::PlaceCamera(camera::PaperCamera(), *truth, place);
  synth::SynthOptions so;
  so.noise_px = noise_px;
  so.dropout = dropout;
  so.seed = 3;
  so.keep_offscreen = true;
  synth::SynthReport sr;
  return *synth::SynthesiseTracks(*truth, cam, so, &sr);
}

bool Same(const Observation2d& a, const Observation2d& b) {
  return a.valid() == b.valid() && (!a.valid() || (a.x_px == b.x_px && a.y_px == b.y_px));
}

// Frames where the ankles cross in the image (their x order changes).
std::vector<size_t> Crossings(const Tracks2d& t) {
  std::vector<size_t> out;
  double prev = kNaN;
  for (size_t f = 0; f < t.num_frames(); ++f) {
    const Observation2d& l = t.at(f, Joint::kLAnkle);
    const Observation2d& r = t.at(f, Joint::kRAnkle);
    if (!l.valid() || !r.valid()) continue;
    const double d = l.x_px - r.x_px;
    if (!std::isnan(prev) && (d > 0) != (prev > 0)) out.push_back(f);
    prev = d;
  }
  return out;
}

TEST(SwapRepair, CleanTracksAreLeftAlone) {
  for (const char* clip : Walks()) {
    for (double yaw : {90.0, 60.0}) {
      Tracks2d t = Synth(clip, yaw, 1.0, 0.05);
      const Tracks2d before = t;
      SwapRepairReport report;
      RepairLeftRightSwaps(&t, SwapRepairOptions(), &report);
      EXPECT_TRUE(report.runs.empty()) << clip << " yaw " << yaw << ": " << report.Summary(t);
      for (size_t f = 0; f < t.num_frames(); ++f) {
        for (int j = 0; j < kNumJoints; ++j) ASSERT_TRUE(Same(t.points[f][j], before.points[f][j]));
      }
    }
  }
}

// Hips seen exactly from the side project to the same point: 10,000 frames
// of the two hips on one smooth path with independent 1 px noise must give
// no "repair" (before the separation test, about one a thousand frames).
TEST(SwapRepair, CoincidentHipsAreNotSwapped) {
  Tracks2d t;
  const size_t n = 10000;
  t.Resize(n);
  t.has_joint[JointIndex(Joint::kLHip)] = t.has_joint[JointIndex(Joint::kRHip)] = true;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (size_t f = 0; f < n; ++f) {
    t.frames[f] = static_cast<long long>(f);
    t.times_s[f] = static_cast<double>(f) / 30.0;
    const double x = 320 + 100 * std::sin(f / 300.0), y = 200 + 4 * std::sin(f * 2 * M_PI / 17.0);
    for (Joint j : {Joint::kLHip, Joint::kRHip}) t.at(f, j) = {x + noise(rng), y + noise(rng), 1.0};
  }
  SwapRepairReport report;
  RepairLeftRightSwaps(&t, SwapRepairOptions(), &report);
  EXPECT_TRUE(report.runs.empty()) << report.Summary(t);
}

struct SwapCase {
  double noise_px;
  size_t min_len, max_len;  // Frames a swap lasts (cut at the next crossing).
  bool hips;                // Whole legs swapped, or the lower legs only.
};

TEST(SwapRepair, SwapsAtLegCrossingsAreUndone) {
  std::mt19937 rng(11);
  for (const SwapCase& sc : {SwapCase{1.0, 3, 25, false}, SwapCase{1.0, 3, 25, true}, SwapCase{2.0, 3, 25, false}}) {
    for (const char* clip : Walks()) {
      const Tracks2d truth = Synth(clip, 90.0, sc.noise_px, 0.02);
      const std::vector<size_t> cross = Crossings(truth);
      ASSERT_GE(cross.size(), 3u) << clip;
      // The tracker swaps the legs at every other crossing, and gets them
      // right again a few frames later as they part. (A swap that lasts
      // exactly from one crossing to the next is the mirror labelling but
      // for velocity cues: not required here.)
      Tracks2d t = truth;
      size_t swapped_runs = 0, injected = 0;
      for (size_t c = 1; c + 1 < cross.size(); c += 2) {
        const size_t len = std::uniform_int_distribution<size_t>(sc.min_len, sc.max_len)(rng);
        const size_t end = std::min({cross[c] + len, cross[c + 1], t.num_frames()});
        for (size_t f = cross[c]; f < end; ++f) {
          for (Joint j : {Joint::kLHip, Joint::kLKnee, Joint::kLAnkle, Joint::kLHeel, Joint::kLToe}) {
            if (j == Joint::kLHip && !sc.hips) continue;
            std::swap(t.points[f][JointIndex(j)], t.points[f][JointIndex(j) + 5]);
            injected += 2;
          }
        }
        ++swapped_runs;
      }
      SwapRepairReport report;
      RepairLeftRightSwaps(&t, SwapRepairOptions(), &report);
      size_t wrong = 0;
      for (size_t f = 0; f < t.num_frames(); ++f) {
        for (int j = 0; j < kNumJoints; ++j) {
          // Hips seen from the side overlap: a swap of theirs cannot be seen.
          if (sc.hips && (j == JointIndex(Joint::kLHip) || j == JointIndex(Joint::kRHip))) continue;
          if (Same(t.points[f][j], truth.points[f][j])) continue;
          // Where the two legs' points meet (a crossing) a frame either way
          // is the same: only a point that moved by more than the noise is wrong.
          const Observation2d& a = t.points[f][j];
          const Observation2d& b = truth.points[f][j];
          const double d = a.valid() && b.valid() ? std::hypot(a.x_px - b.x_px, a.y_px - b.y_px) : 1e9;
          wrong += d > 4 * sc.noise_px ? 1 : 0;
        }
      }
      // At 1 px every swap is undone; at 2 px all but 5 % of the swapped points.
      EXPECT_LE(wrong, sc.noise_px > 1 ? injected / 20 : 0u) << injected << " swapped points, " << clip << " noise " << sc.noise_px << " len " << sc.max_len << ": "
                           << report.Summary(t);
      EXPECT_GE(report.runs.size(), swapped_runs) << clip;
    }
  }
}

TEST(SwapRepair, WholeSequenceMirrorIsNotASwap) {
  // Labels swapped from start to end cannot be told from 2D: left as they are.
  Tracks2d t = Synth("cmu_ccrig_007_04", 90.0, 1.0, 0.0);
  for (auto& row : t.points) {
    for (int i = 0; i < 5; ++i) std::swap(row[i], row[i + 5]);
  }
  SwapRepairReport report;
  RepairLeftRightSwaps(&t, SwapRepairOptions(), &report);
  EXPECT_TRUE(report.runs.empty());
}

}  // namespace
}  // namespace gaitlift::io
