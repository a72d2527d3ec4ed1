// The two-leg stick model, templated for Ceres autodiff.
//
// World: +Y up. A heading window holds (psi, tilt_left, tilt_right): the
// pelvis faces fwd = (sin psi, 0, cos psi), its left is up x fwd =
// (cos psi, 0, -sin psi). Each leg swings in the plane through its hip
// spanned by fwd and its "down" axis, -Y tilted by tilt about fwd. Frame
// parameters: the mid-hip M (3), per leg the thigh angle alpha from down
// towards fwd and the knee flexion beta (shank at alpha - beta), and per
// foot point (toe, heel) its absolute angle phi in the leg plane. Globals:
// (half pelvis width h, scale s, thigh ratio r, toe length, heel length,
// ankle height above the floor in stance, each foot's toe-out, each leg
// plane's splay); thigh = s r, shank = s (1 - r).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace gaitlift::reconstruct::model {

enum GlobalIndex {
  kHalfWidth = 0,
  kScale = 1,
  kThighRatio = 2,
  kToeLength = 3,
  kHeelLength = 4,
  kAnkleHeight = 5,
  kToeOutLeft = 6,  // Foot progression angle: the foot turned outwards from the leg plane.
  kToeOutRight = 7,
  // Each leg plane's mean turn from the pelvis heading over the sequence,
  // positive outwards for either leg: the windows' leg yaws keep near it.
  // Real legs splay (hip rotation, another skeleton's joint axes, walking
  // round a bend), by 10-20 degrees on the turning walks here.
  kSplayLeft = 8,
  kSplayRight = 9,
  // The ground's horizontal velocity under a stance foot (m/s, world x and
  // z): zero walking over ground, the belt's on a treadmill.
  kBeltX = 10,
  kBeltZ = 11,
  // The walk's own stance: its legs' mean tilt less the prior's mean (the
  // tilt priors centre on their sum).
  kStanceTilt = 12,
  // The lower toe's height over the floor (the toes' floor prior; the
  // toe's point differs between skeletons and trackers).
  kToeFloor = 13,
  // Half the legs' parting where one leg stands alone (radians): the stance
  // leg's tilt goes in by it, the swing leg's out (Blend::alone says where).
  kSway = 14,
  kNumGlobals = 15
};
// kFloor: the stance ankle's height offset in the window (uneven or sloping floors).
enum WindowIndex { kHeading = 0, kTiltLeft = 1, kTiltRight = 2, kYawLeft = 3, kYawRight = 4, kFloor = 5, kNumWindow = 6 };
// The mid-hip block: position (3), the pelvis yaw about +Y relative to the
// heading, and its roll (obliquity: positive lifts the left hip).
enum MidIndex { kPelvisYaw = 3, kPelvisRoll = 4, kNumMid = 5 };

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

template <typename T>
struct Frame {
  Vec3<T> fwd, left, down;  // The leg plane's axes.
  Vec3<T> pelvis_left;      // Direction from the mid-hip to the left hip.
};

// Plane axes of leg `side` (0 left, 1 right) from the pelvis heading, the
// leg plane's own heading psi and its tilt.
template <typename T>
Frame<T> FrameFromAngles(const T* mid, const T& heading, const T& psi, const T& tilt, int side) {
  Frame<T> f;
  using std::cos;
  using std::sin;
  f.fwd = Vec3<T>(sin(psi), T(0), cos(psi));
  f.left = Vec3<T>(cos(psi), T(0), -sin(psi));
  const T pelvis = heading + mid[kPelvisYaw];
  const T roll = mid[kPelvisRoll];
  f.pelvis_left = Vec3<T>(cos(pelvis) * cos(roll), sin(roll), -sin(pelvis) * cos(roll));
  // Tilt moves the foot outwards for positive angles on either side.
  const T out = side == 0 ? T(1) : T(-1);
  f.down = Vec3<T>(T(0), -cos(tilt), T(0)) + f.left * (out * sin(tilt));
  return f;
}

// Where a frame lies between its two heading windows a and b: the
// interpolation weight w (0 at a, 1 at b), and whether one leg stands alone
// (+1 the left, -1 the right, between where the pelvis sways from one foot
// to the other; from the previous stage's stance): the legs' tilts then part
// by the sway global, which alternates faster than the windows follow. A
// plain weight has no sway.
struct Blend {
  double w = 0.0;
  double alone = 0.0;
  Blend() = default;
  Blend(double weight) : w(weight) {}  // NOLINT(google-explicit-constructor): a weight is a blend without sway.
  Blend(double weight, double stands_alone) : w(weight), alone(stands_alone) {}
  template <typename T>
  T Mix(const T& a, const T& b) const {
    return (1.0 - w) * a + w * b;
  }
  // The share of window 0 (a) or 1 (b) in Mix.
  double Share(int window) const { return window == 0 ? 1.0 - w : w; }
  // d tilt / d glob[kSway] of leg `side`: the stance leg's goes in.
  double Sway(int side) const { return side == 0 ? -alone : alone; }
  template <typename T>
  T Tilt(const T* win_a, const T* win_b, const T* glob, int side) const {
    return Mix(win_a[kTiltLeft + side], win_b[kTiltLeft + side]) + Sway(side) * glob[kSway];
  }
};

// The angles FrameFromAngles takes, between windows a and b.
template <typename T>
void WindowAngles(const T* win_a, const T* win_b, const Blend& w, const T* glob, int side, T* heading, T* psi,
                  T* tilt) {
  *heading = w.Mix(win_a[kHeading], win_b[kHeading]);
  *psi = *heading + w.Mix(win_a[kYawLeft + side], win_b[kYawLeft + side]);
  *tilt = w.Tilt(win_a, win_b, glob, side);
}

// Plane axes of leg `side` between windows a and b.
template <typename T>
Frame<T> LegFrame(const T* mid, const T* win_a, const T* win_b, const Blend& w, const T* glob, int side) {
  T heading, psi, tilt;
  WindowAngles(win_a, win_b, w, glob, side, &heading, &psi, &tilt);
  return FrameFromAngles(mid, heading, psi, tilt, side);
}

template <typename T>
Vec3<T> Hip(const T* mid, const Frame<T>& fr, const T* glob, int side) {
  const T sign = side == 0 ? T(1) : T(-1);
  return Vec3<T>(mid[0], mid[1], mid[2]) + fr.pelvis_left * (sign * glob[kHalfWidth]);
}

template <typename T>
Vec3<T> Along(const Frame<T>& fr, const T& angle) {
  using std::cos;
  using std::sin;
  return fr.down * cos(angle) + fr.fwd * sin(angle);
}

// Direction from the ankle to a foot point at in-plane angle phi, with the
// foot turned outwards by the side's toe-out angle.
template <typename T>
Vec3<T> FootDirection(const Frame<T>& fr, const T& phi, const T* glob, int side) {
  using std::cos;
  using std::sin;
  const T out_angle = glob[kToeOutLeft + side];
  const Vec3<T> outwards = fr.left * (side == 0 ? T(1) : T(-1));
  return fr.down * cos(phi) + (fr.fwd * cos(out_angle) + outwards * sin(out_angle)) * sin(phi);
}

template <typename T>
Vec3<T> Knee(const Vec3<T>& hip, const Frame<T>& fr, const T* leg, const T* glob) {
  return hip + Along(fr, leg[0]) * (glob[kScale] * glob[kThighRatio]);
}

template <typename T>
Vec3<T> Ankle(const Vec3<T>& knee, const Frame<T>& fr, const T* leg, const T* glob) {
  return knee + Along(fr, T(leg[0] - leg[1])) * (glob[kScale] * (T(1) - glob[kThighRatio]));
}

// Pinhole projection (undistorted pixels) of a world point.
struct Pinhole {
  Eigen::Matrix3d R;  // cam_from_world
  Eigen::Vector3d t;
  double fx, fy, cx, cy;

  template <typename T>
  void Residual(const Vec3<T>& p, double u, double v, double inv_sigma, T* r) const {
    const Vec3<T> c = R.cast<T>() * p + t.cast<T>();
    // Points behind the camera get a large but finite residual.
    const T z = c[2] > T(1e-6) ? c[2] : T(1e-6);
    r[0] = (fx * c[0] / z + cx - u) * inv_sigma;
    r[1] = (fy * c[1] / z + cy - v) * inv_sigma;
  }
};

// Cauchy-robust scaling of one point's 2-vector residual r (in sigmas):
// r * sqrt(rho(s) / s) with s = |r|^2 and rho(s) = c^2 log(1 + s / c^2), so
// that the squared norm of the result is rho(s) (Ceres's CauchyLoss, applied
// per point inside a block that holds several).
template <typename T>
void CauchyScale(double c2, T* r) {
  using std::log;
  using std::sqrt;
  const T s = r[0] * r[0] + r[1] * r[1];
  const T x = s / c2;
  // log(1 + x) / x, by its series where x is tiny.
  const T g = x < 1e-6 ? T(1.0) - x * 0.5 + x * x / 3.0 : log(T(1.0) + x) / x;
  const T k = sqrt(g);
  r[0] *= k;
  r[1] *= k;
}

// The points of one leg observed in one frame: hip, knee, ankle and, with
// kFeet, toe and heel (a missing one gives zero residuals). One block per leg
// and frame: the leg's frame and chain are computed once for all its points.
enum LegPoint { kPointHip = 0, kPointKnee = 1, kPointAnkle = 2, kPointToe = 3, kPointHeel = 4, kNumLegPoints = 5 };

struct LegPoints {
  const Pinhole* cam;
  Blend w;  // Where the frame lies between its windows.
  int side;
  double inv_sigma;
  double cauchy_c2;  // Squared Cauchy scale, in sigmas.
  std::array<double, 2 * kNumLegPoints> uv;
  std::array<bool, kNumLegPoints> seen;
  // The toe's and heel's 1 / sigma relative to the joints' (their positions
  // on the foot differ between skeletons and trackers, and the foot turns
  // out of the leg plane frame by frame where the model holds it fixed).
  double foot_weight = 1.0;
  double InvSigma(int k) const { return k >= kPointToe ? inv_sigma * foot_weight : inv_sigma; }
};

template <bool kFeet>
struct LegObservations : LegPoints {
  static constexpr int kResiduals = 2 * (kFeet ? 5 : 3);
  explicit LegObservations(const LegPoints& points) : LegPoints(points) {}

  template <typename T>
  void Point(const Vec3<T>& p, int k, T* r) const {
    if (!seen[k]) {
      r[2 * k] = r[2 * k + 1] = T(0);
      return;
    }
    cam->Residual(p, uv[2 * k], uv[2 * k + 1], InvSigma(k), r + 2 * k);
    CauchyScale(cauchy_c2, r + 2 * k);
  }

  // All the leg's points from its plane's axes; toe and heel only with kFeet.
  template <typename T>
  void Points(const T* mid, const T* leg, const T* toe, const T* heel, const Frame<T>& fr, const T* glob, T* r) const {
    const Vec3<T> hip = Hip(mid, fr, glob, side);
    const Vec3<T> knee = Knee(hip, fr, leg, glob);
    const Vec3<T> ankle = Ankle(knee, fr, leg, glob);
    Point(hip, kPointHip, r);
    Point(knee, kPointKnee, r);
    Point(ankle, kPointAnkle, r);
    if constexpr (kFeet) {
      Point(Vec3<T>(ankle + FootDirection(fr, toe[0], glob, side) * glob[kToeLength]), kPointToe, r);
      Point(Vec3<T>(ankle + FootDirection(fr, heel[0], glob, side) * glob[kHeelLength]), kPointHeel, r);
    }
  }

  // The autodiff form over all parameter blocks: the reference the solver's
  // LegObservationCost (leg_observation_cost.h) is tested against.
  template <typename T>
  bool operator()(const T* mid, const T* leg, const T* wa, const T* wb, const T* glob, T* r) const {
    static_assert(!kFeet);
    Points<T>(mid, leg, nullptr, nullptr, LegFrame(mid, wa, wb, w, glob, side), glob, r);
    return true;
  }

  template <typename T>
  bool operator()(const T* mid, const T* leg, const T* toe, const T* heel, const T* wa, const T* wb, const T* glob,
                  T* r) const {
    static_assert(kFeet);
    Points(mid, leg, toe, heel, LegFrame(mid, wa, wb, w, glob, side), glob, r);
    return true;
  }
};

// Gaussian prior on the second difference of an N-vector over three frames.
template <int N>
struct SecondDifference {
  std::array<double, N> inv_sigma;
  template <typename T>
  bool operator()(const T* a, const T* b, const T* c, T* r) const {
    for (int i = 0; i < N; ++i) r[i] = (a[i] - 2.0 * b[i] + c[i]) * inv_sigma[i];
    return true;
  }
};

// Gaussian prior pulling two N-vectors together (a frame and the frame one
// gait cycle away).
template <int N>
struct Equal {
  double inv_sigma;
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    for (int i = 0; i < N; ++i) r[i] = (a[i] - b[i]) * inv_sigma;
    return true;
  }
};

// Gaussian prior pulling an N-vector towards fixed values (a frame towards
// its legs one gait cycle away, as the previous stage found them).
template <int N>
struct Toward {
  std::array<double, N> target;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* a, T* r) const {
    for (int i = 0; i < N; ++i) r[i] = (a[i] - target[i]) * inv_sigma;
    return true;
  }
};

// A knee bends one way, and not past the thigh: its flexion held within
// [lo_rad, hi_rad] by a hinge (zero inside, linear outside, at inv_sigma).
struct KneeRange {
  double lo_rad, hi_rad, inv_sigma;
  template <typename T>
  bool operator()(const T* leg, T* r) const {
    r[0] = leg[1] < T(lo_rad)   ? (leg[1] - lo_rad) * inv_sigma
           : leg[1] > T(hi_rad) ? (leg[1] - hi_rad) * inv_sigma
                                : T(0);
    return true;
  }
};

// The two thighs swing in antiphase about the pelvis's posture: their angles
// sum to about mean_rad. One thigh mirrored forwards/backwards breaks this.
struct ThighSum {
  double mean_rad, inv_sigma;
  template <typename T>
  bool operator()(const T* leg_l, const T* leg_r, T* r) const {
    r[0] = (leg_l[0] + leg_r[0] - mean_rad) * inv_sigma;
    return true;
  }
};

// Gaussian prior pulling one parameter towards zero.
struct ZeroPrior {
  int index;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* a, T* r) const {
    r[0] = a[index] * inv_sigma;
    return true;
  }
};

// The pelvis heads where the hips travel: the sine of the angle between the
// heading and the mid-hip's horizontal displacement over the window (zero
// for walking forwards or backwards).
struct HeadingFollowsTravel {
  double inv_sigma;
  template <typename T>
  bool operator()(const T* mid_a, const T* mid_b, const T* win, T* r) const {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T dx = mid_b[0] - mid_a[0], dz = mid_b[2] - mid_a[2];
    const T len = sqrt(dx * dx + dz * dz + T(1e-12));
    r[0] = (sin(win[kHeading]) * dz - cos(win[kHeading]) * dx) / len * inv_sigma;
    return true;
  }
};

// Gaussian prior on the change of the heading between windows, on the
// tilts (about tilt_mean_rad plus the walk's own stance, kStanceTilt:
// negative brings the feet in under the body) and on the leg yaws (about
// the legs' splay).
struct WindowPrior {
  double inv_sigma_heading, tilt_mean_rad, inv_sigma_tilt, inv_sigma_yaw, inv_sigma_floor_change;
  double lean_rad = 0.0;  // Window b's lean into its turn (positive: to the left), which tilts the legs apart.
  template <typename T>
  bool operator()(const T* a, const T* b, const T* glob, T* r) const {
    r[0] = (b[kHeading] - a[kHeading]) * inv_sigma_heading;
    r[1] = (b[kTiltLeft] - (tilt_mean_rad + glob[kStanceTilt] - lean_rad)) * inv_sigma_tilt;
    r[2] = (b[kTiltRight] - (tilt_mean_rad + glob[kStanceTilt] + lean_rad)) * inv_sigma_tilt;
    r[3] = (b[kYawLeft] - glob[kSplayLeft]) * inv_sigma_yaw;
    r[4] = (b[kYawRight] + glob[kSplayRight]) * inv_sigma_yaw;
    r[5] = (b[kFloor] - a[kFloor]) * inv_sigma_floor_change;
    return true;
  }
};

// The two legs' mean tilt (the stance width) about tilt_mean_rad plus the
// walk's own stance: held on
// top of each leg's own tilt prior, whose difference stays free to follow the
// pelvis swaying over the stance foot.
struct StanceWidth {
  double tilt_mean_rad, inv_sigma;
  template <typename T>
  bool operator()(const T* w, const T* glob, T* r) const {
    r[0] = (0.5 * (w[kTiltLeft] + w[kTiltRight]) - (tilt_mean_rad + glob[kStanceTilt])) * inv_sigma;
    return true;
  }
};

struct TiltPrior {
  double tilt_mean_rad, inv_sigma_tilt, inv_sigma_yaw;
  double lean_rad = 0.0;  // As WindowPrior's, for the first window.
  template <typename T>
  bool operator()(const T* a, const T* glob, T* r) const {
    r[0] = (a[kTiltLeft] - (tilt_mean_rad + glob[kStanceTilt] - lean_rad)) * inv_sigma_tilt;
    r[1] = (a[kTiltRight] - (tilt_mean_rad + glob[kStanceTilt] + lean_rad)) * inv_sigma_tilt;
    r[2] = (a[kYawLeft] - glob[kSplayLeft]) * inv_sigma_yaw;
    r[3] = (a[kYawRight] + glob[kSplayRight]) * inv_sigma_yaw;
    r[4] = a[kFloor] * 1e3;  // The first window sets the floor; the global ankle height absorbs it.
    return true;
  }
};

// Prior on the ankle's height above the floor in stance, relative to the leg.
struct AnkleHeightPrior {
  double ratio, inv_sigma_ratio;
  template <typename T>
  bool operator()(const T* glob, T* r) const {
    r[0] = (glob[kAnkleHeight] / glob[kScale] - ratio) * inv_sigma_ratio;
    return true;
  }
};

// The known floor (camera extrinsics: y = 0): a window's stance height
// offset about zero. Without it the offsets, tied only to each other, let
// the whole walk float up or down the view rays, and the floor fixed no
// scale (free limb lengths came out 10-17 % short).
struct FloorLevelPrior {
  double inv_sigma_m;
  template <typename T>
  bool operator()(const T* win, T* r) const {
    r[0] = win[kFloor] * inv_sigma_m;
    return true;
  }
};

// A prior on one global about a value: the leg's length (kScale, metres) from
// a height, the thigh's share of the leg (kThighRatio) from given lengths.
struct GlobalPrior {
  int index;
  double value, inv_sigma;
  template <typename T>
  bool operator()(const T* glob, T* r) const {
    r[0] = (glob[index] - value) * inv_sigma;
    return true;
  }
};

// Prior on the legs' splay (each about zero).
struct SplayPrior {
  double inv_sigma;
  template <typename T>
  bool operator()(const T* glob, T* r) const {
    r[0] = glob[kSplayLeft] * inv_sigma;
    r[1] = glob[kSplayRight] * inv_sigma;
    return true;
  }
};

// Prior on the toe-out angles.
struct ToeOutPrior {
  double mean_rad, inv_sigma;
  template <typename T>
  bool operator()(const T* glob, T* r) const {
    r[0] = (glob[kToeOutLeft] - mean_rad) * inv_sigma;
    r[1] = (glob[kToeOutRight] - mean_rad) * inv_sigma;
    return true;
  }
};

// The foot's angle to the shank in the leg plane (toe or heel; the leg block
// holds the thigh angle and the knee flexion) about its typical value.
struct FootToShank {
  double mean_rad, inv_sigma;
  template <typename T>
  bool operator()(const T* leg, const T* foot, T* r) const {
    r[0] = (foot[0] - (leg[0] - leg[1]) - mean_rad) * inv_sigma;
    return true;
  }
};

// Prior on a global length (the pelvis half width, a foot's toe or heel
// distance from the ankle) relative to the leg length.
struct LengthPerLegPrior {
  int index;
  double ratio, inv_sigma_ratio;
  template <typename T>
  bool operator()(const T* glob, T* r) const {
    r[0] = (glob[index] / glob[kScale] - ratio) * inv_sigma_ratio;
    return true;
  }
};

// A stance ankle stays where it is: its horizontal displacement from a
// frame to a later one, both between the windows a and b (at weights w0 and
// w1 <= 1).
// A stance ankle moves with the ground (still, or a treadmill's belt):
// its horizontal displacement from a frame to one dt_s later, both between
// the windows a and b (at weights w0 and w1 <= 1), less the ground's.
struct AnkleSlip {
  Blend w0, w1;
  int side;
  double inv_sigma;
  double dt_s;
  template <typename T>
  bool operator()(const T* mid0, const T* mid1, const T* leg0, const T* leg1, const T* wa, const T* wb, const T* glob,
                  T* r) const {
    const Frame<T> f0 = LegFrame(mid0, wa, wb, w0, glob, side), f1 = LegFrame(mid1, wa, wb, w1, glob, side);
    const Vec3<T> a0 = Ankle(Knee(Hip(mid0, f0, glob, side), f0, leg0, glob), f0, leg0, glob);
    const Vec3<T> a1 = Ankle(Knee(Hip(mid1, f1, glob, side), f1, leg1, glob), f1, leg1, glob);
    r[0] = (a1[0] - a0[0] - glob[kBeltX] * dt_s) * inv_sigma;
    r[1] = (a1[2] - a0[2] - glob[kBeltZ] * dt_s) * inv_sigma;
    return true;
  }
};

// The mid-hip swings as an inverted pendulum over the stance ankles: its
// horizontal acceleration is g / h times its offset from them (h the
// pendulum's height), in the units of the second difference:
// (m0 - 2 m1 + m2) - k_dt2 * sum over legs of share * (m1 - ankle). The
// shares are each leg's part of the support (1 in single support, 1/2 in
// double; both 0 leaves a plain second difference of the horizontal mid-hip).
struct HipPendulum {
  std::array<double, 2> share;
  Blend w;       // Where the frame lies between its windows.
  double k_dt2;  // g / h * dt^2.
  double inv_sigma;
  template <typename T>
  bool operator()(const T* mid0, const T* mid1, const T* mid2, const T* leg_left, const T* leg_right, const T* wa,
                  const T* wb, const T* glob, T* r) const {
    const T* legs[2] = {leg_left, leg_right};
    T offset[2] = {T(0), T(0)};  // Horizontal x, z.
    for (int side = 0; side < 2; ++side) {
      if (share[side] == 0.0) continue;
      const Frame<T> fr = LegFrame(mid1, wa, wb, w, glob, side);
      const Vec3<T> ankle = Ankle(Knee(Hip(mid1, fr, glob, side), fr, legs[side], glob), fr, legs[side], glob);
      offset[0] += share[side] * (mid1[0] - ankle[0]);
      offset[1] += share[side] * (mid1[2] - ankle[2]);
    }
    r[0] = (mid0[0] - 2.0 * mid1[0] + mid2[0] - k_dt2 * offset[0]) * inv_sigma;
    r[1] = (mid0[2] - 2.0 * mid1[2] + mid2[2] - k_dt2 * offset[1]) * inv_sigma;
    return true;
  }
};

// Prior on the ground's velocity (zero: walking over ground).
struct BeltPrior {
  double inv_sigma;
  template <typename T>
  bool operator()(const T* glob, T* r) const {
    r[0] = glob[kBeltX] * inv_sigma;
    r[1] = glob[kBeltZ] * inv_sigma;
    return true;
  }
};

// The lower ankle of a frame stands on the floor (y = 0) at ankle height
// ratio * leg length: scale from the floor when limb lengths are unknown.
// The height of leg `side`'s ankle, Ankle(Knee(Hip(...)))[1] with only what
// the height needs: the plane's forward axis is level, so each segment
// rises by -cos(tilt) cos(angle) of its length, and the hip by the pelvis's
// roll (four sines and cosines where the whole chain takes a dozen).
template <typename T>
T AnkleHeight(const T* mid, const T* leg, const T* wa, const T* wb, const Blend& w, const T* glob, int side) {
  using std::cos;
  using std::sin;
  const T tilt = w.Tilt(wa, wb, glob, side);
  const T sign = side == 0 ? T(1) : T(-1);
  const T thigh = glob[kScale] * glob[kThighRatio], shank = glob[kScale] * (T(1) - glob[kThighRatio]);
  return mid[1] + sign * glob[kHalfWidth] * sin(mid[kPelvisRoll]) -
         cos(tilt) * (thigh * cos(leg[0]) + shank * cos(T(leg[0] - leg[1])));
}

// The height of leg `side`'s toe.
template <typename T>
T ToeHeight(const T* mid, const T* leg, const T* toe, const T* wa, const T* wb, const Blend& w, const T* glob,
            int side) {
  const Frame<T> fr = LegFrame(mid, wa, wb, w, glob, side);
  const Vec3<T> ankle = Ankle(Knee(Hip(mid, fr, glob, side), fr, leg, glob), fr, leg, glob);
  return ankle[1] + FootDirection(fr, toe[0], glob, side)[1] * glob[kToeLength];
}

// The lower toe stands on the floor at its own height over it, as the lower
// ankle (FloorCost): late in stance the heel rises and the ankle with it,
// the toe stays.
struct ToeFloor {
  Blend w;
  double inv_sigma;
  double inv_sigma_below;
  template <typename T>
  bool operator()(const T* mid, const T* leg_l, const T* leg_r, const T* toe_l, const T* toe_r, const T* wa,
                  const T* wb, const T* glob, T* r) const {
    const T y[2] = {ToeHeight(mid, leg_l, toe_l, wa, wb, w, glob, 0), ToeHeight(mid, leg_r, toe_r, wa, wb, w, glob, 1)};
    const T low = y[0] < y[1] ? y[0] : y[1];
    const T floor = w.Mix(wa[kFloor], wb[kFloor]);
    const T above = low - glob[kToeFloor] - floor;
    r[0] = above * (above < 0.0 ? inv_sigma_below : inv_sigma);
    return true;
  }
};

struct FloorCost {
  Blend w;
  double inv_sigma;
  double inv_sigma_below;  // Where the ankle is below the level (heel-off only lifts it).
  template <typename T>
  bool operator()(const T* mid, const T* leg_l, const T* leg_r, const T* wa, const T* wb, const T* glob,
                  T* r) const {
    const T y[2] = {AnkleHeight(mid, leg_l, wa, wb, w, glob, 0), AnkleHeight(mid, leg_r, wa, wb, w, glob, 1)};
    const T low = y[0] < y[1] ? y[0] : y[1];
    const T floor = w.Mix(wa[kFloor], wb[kFloor]);
    const T above = low - glob[kAnkleHeight] - floor;
    r[0] = above * (above < 0.0 ? inv_sigma_below : inv_sigma);
    return true;
  }
};

}  // namespace gaitlift::reconstruct::model
