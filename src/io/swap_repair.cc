#include "gaitlift/io/swap_repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

namespace gaitlift::io {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Squared second difference of three observations; 0 when one is missing.
double Accel2(const Observation2d& a, const Observation2d& b, const Observation2d& c, bool* have) {
  *have = a.valid() && b.valid() && c.valid();
  if (!*have) return 0.0;
  const double x = a.x_px - 2 * b.x_px + c.x_px, y = a.y_px - 2 * b.y_px + c.y_px;
  return x * x + y * y;
}

// The observation labelled `leg` (0 left, 1 right) when the frame's state is `swapped`.
const Observation2d& Pick(const Tracks2d& t, size_t f, int left, int leg, int swapped) {
  return t.points[f][(leg ^ swapped) ? left + 5 : left];
}

// Viterbi over the labelling states shared by the joint pairs `lefts` (their
// left indices); returns the state per frame and sets *scale to the median
// squared acceleration (0 when there is too little to go on).
std::vector<unsigned char> BestLabelling(const Tracks2d& t, const std::vector<int>& lefts, const SwapRepairOptions& o,
                                         double* scale_out) {
  *scale_out = 0.0;
  const size_t n = t.num_frames();
  std::vector<unsigned char> state(n, 0);
  if (n < 3) return state;
  // Scale: median squared acceleration of the labelled trajectories.
  std::vector<double> a2;
  a2.reserve(2 * n);
  for (size_t f = 2; f < n; ++f) {
    for (int left : lefts) {
      for (int leg = 0; leg < 2; ++leg) {
        bool have = false;
        const double v =
            Accel2(Pick(t, f - 2, left, leg, 0), Pick(t, f - 1, left, leg, 0), Pick(t, f, left, leg, 0), &have);
        if (have) a2.push_back(v);
      }
    }
  }
  if (a2.size() < 4) return state;
  std::nth_element(a2.begin(), a2.begin() + static_cast<long>(a2.size() / 2), a2.end());
  const double scale = std::max(a2[a2.size() / 2], 0.25);  // At least (0.5 px)^2: tracker noise.
  *scale_out = scale;
  const double per = static_cast<double>(lefts.size());
  const double lambda = o.switch_cost * scale * per, mu = o.swapped_frame_cost * scale * per;
  const double cap = o.accel_cap * scale;

  // Pair state k = 2 * s[f-1] + s[f]; cost[k] the best total up to frame f.
  std::array<double, 4> cost{};
  for (int k = 0; k < 4; ++k) cost[k] = ((k >> 1) != (k & 1) ? lambda : 0.0) + mu * ((k >> 1) + (k & 1));
  std::vector<std::array<unsigned char, 4>> back(n);
  for (size_t f = 2; f < n; ++f) {
    std::array<double, 4> next;
    next.fill(kInf);
    for (int k = 0; k < 4; ++k) {
      const int s0 = k >> 1, s1 = k & 1;
      for (int s2 = 0; s2 < 2; ++s2) {
        double c = cost[k] + (s2 != s1 ? lambda : 0.0) + (s2 ? mu : 0.0);
        for (int left : lefts) {
          for (int leg = 0; leg < 2; ++leg) {
            // Capped, so one mistrack does not decide; a missing term costs
            // the cap, so moving points next to a gap never pays.
            bool have = false;
            const double a =
                Accel2(Pick(t, f - 2, left, leg, s0), Pick(t, f - 1, left, leg, s1), Pick(t, f, left, leg, s2), &have);
            c += have ? std::min(a, cap) : cap;
          }
        }
        const int k2 = 2 * s1 + s2;
        if (c < next[k2]) {
          next[k2] = c;
          back[f][k2] = static_cast<unsigned char>(k);
        }
      }
    }
    cost = next;
  }
  int k = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  for (size_t f = n - 1; f >= 2; --f) {
    state[f] = static_cast<unsigned char>(k & 1);
    state[f - 1] = static_cast<unsigned char>(k >> 1);
    k = back[f][k];
  }
  state[0] = static_cast<unsigned char>(k >> 1);
  return state;
}

// A run where the two sides stay about as close as the tracking noise
// (hips seen from the side) cannot be told from its mirror and changes
// nothing that matters: it is left alone. For white noise of sigma the
// median squared acceleration is 6 sigma^2 times the median of a
// chi-square with two degrees of freedom (1.386). Two noisy points that
// coincide are 1.77 sigma apart on average (Rayleigh, sd 0.93 sigma): a
// run of k frames must be apart by more than that plus 5 standard errors.
void DropIndistinctRuns(const Tracks2d& t, const std::vector<int>& group, double scale,
                        std::vector<unsigned char>* state) {
  const size_t n = t.num_frames();
  const double sigma_px = std::sqrt(scale / (6.0 * 1.386));
  for (size_t f = 0; f < n;) {
    if (!(*state)[f]) {
      ++f;
      continue;
    }
    size_t e = f;
    while (e + 1 < n && (*state)[e + 1]) ++e;
    double sum = 0;
    int count = 0;
    for (size_t g = f; g <= e; ++g) {
      for (int l : group) {
        const Observation2d &a = t.points[g][l], &b = t.points[g][l + 5];
        if (!a.valid() || !b.valid()) continue;
        sum += std::hypot(a.x_px - b.x_px, a.y_px - b.y_px);
        ++count;
      }
    }
    const double frames = static_cast<double>(count) / static_cast<double>(group.size());
    if (count == 0 || sum / count < sigma_px * (1.77 + 5.0 * 0.93 / std::sqrt(frames))) {
      std::fill(state->begin() + static_cast<long>(f), state->begin() + static_cast<long>(e) + 1, 0);
    }
    f = e + 1;
  }
}

}  // namespace

std::string SwapRepairReport::Summary(const Tracks2d& tracks) const {
  if (runs.empty()) return "";
  std::ostringstream s;
  s << "repaired " << runs.size() << " left/right swap" << (runs.size() == 1 ? "" : "s") << ":";
  const size_t shown = std::min<size_t>(runs.size(), 6);
  for (size_t i = 0; i < shown; ++i) {
    const SwapRun& r = runs[i];
    std::string name(JointName(r.joint));
    s << (i ? ", " : " ") << name.substr(1) << " frames " << tracks.frames[r.first] << "-" << tracks.frames[r.last];
  }
  if (shown < runs.size()) s << ", ... (" << runs.size() - shown << " more)";
  return s.str();
}

void RepairLeftRightSwaps(Tracks2d* tracks, const SwapRepairOptions& options, SwapRepairReport* report) {
  report->runs.clear();
  const LegJoints left = LegOf(Side::kLeft), right = LegOf(Side::kRight);
  const Joint lefts[5] = {left.hip, left.knee, left.ankle, left.heel, left.toe};
  const Joint rights[5] = {right.hip, right.knee, right.ankle, right.heel, right.toe};
  const size_t n = tracks->num_frames();
  std::vector<int> pairs;
  for (int i = 0; i < 5; ++i) {
    const int l = JointIndex(lefts[i]), r = JointIndex(rights[i]);
    if (r == l + 5 && tracks->has_joint[l] && tracks->has_joint[r]) pairs.push_back(l);
  }
  if (pairs.empty()) return;
  // Whole legs first (trackers mostly swap the whole leg: all joints pool
  // their evidence), then each joint on its own for what is left.
  std::vector<std::vector<unsigned char>> swapped(kNumJoints, std::vector<unsigned char>(n, 0));
  auto apply = [&](const std::vector<int>& group) {
    double scale = 0;
    std::vector<unsigned char> state = BestLabelling(*tracks, group, options, &scale);
    DropIndistinctRuns(*tracks, group, scale, &state);
    for (size_t f = 0; f < n; ++f) {
      if (!state[f]) continue;
      for (int l : group) {
        std::swap(tracks->points[f][l], tracks->points[f][l + 5]);
        swapped[l][f] ^= 1;
      }
    }
  };
  // Hips stay out of the whole-leg pass: seen from the side they overlap, so
  // they would follow the lower legs without evidence of their own.
  std::vector<int> lower;
  for (int l : pairs) {
    if (l != JointIndex(left.hip)) lower.push_back(l);
  }
  if (lower.size() > 1) apply(lower);
  for (int l : pairs) apply({l});
  for (int i = 0; i < 5; ++i) {
    const int l = JointIndex(lefts[i]);
    for (size_t f = 0; f < n;) {
      if (!swapped[l][f]) {
        ++f;
        continue;
      }
      size_t e = f;
      while (e + 1 < n && swapped[l][e + 1]) ++e;
      report->runs.push_back({lefts[i], f, e});
      f = e + 1;
    }
  }
  std::sort(report->runs.begin(), report->runs.end(),
            [](const SwapRun& a, const SwapRun& b) { return a.first != b.first ? a.first < b.first : a.joint < b.joint; });
}

}  // namespace gaitlift::io
