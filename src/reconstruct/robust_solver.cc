#include "robust_solver.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <thread>

#include "cost_functions/ankle_costs.h"
#include "cost_functions/leg_model.h"
#include "cost_functions/leg_observation_cost.h"
#include "cost_functions/linear_costs.h"
#include "edge_on_legs.h"
#include "gaitlift/core/anthropometry.h"
#include "gaitlift/core/units.h"
#include "least_squares.h"

namespace gaitlift::reconstruct {
namespace {

using model::Frame;
using model::Vec3;
constexpr int kM = model::kNumMid, kW = model::kNumWindow, kG = model::kNumGlobals;

// Proportions of the leg (gaitlift/core/anthropometry.h).
constexpr double kAnkleHeightPerLeg = anthropometry::kAnkleHeightPerHeight / anthropometry::kLegPerHeight;
constexpr double kHeightLegSigma = 0.04;  // A leg's spread about Winter's share of the height (fraction, 1 sigma).
// The start value of half the hip joints' spacing: about a tenth of the leg
// (0.05 H; the fit finds its own, and skeletons put it anywhere from 0.03 to
// 0.055 H: #19's loops 9.7 cm apart, the bench's walks 13-19 cm).
constexpr double kHalfPelvisPerLeg = 0.09 / anthropometry::kLegPerHeight * 0.55;
constexpr double kToePerLeg = 0.16;
constexpr double kHeelPerLeg = 0.08;
// The lower toe's height over the floor, a start (the walks here: 2.5-8 cm).
constexpr double kToeFloorPerLeg = 0.05;
// A foot's angle to its shank where too few frames show the ankle and the
// foot point together to measure it (a walk with its feet below the image):
// the toe 75 degrees forwards of the shank (median over the frames: 53-64 on
// the Bandai skeletons, 87-92 on CMU's and SFU's), the heel 40 behind (the
// back of the heel about 5 cm behind the ankle joint, which stands 0.039 H
// above the floor), held at twice the --prior-foot-deg sigma: free, such
// feet turned up or back, 0.2 m off (docs/benchmarks.md, "Feet below the
// image").
constexpr double kToeToShankRad = DegToRad(75.0), kHeelToShankRad = DegToRad(-40.0);
constexpr double kAssumedFootSigmaScale = 2.0;
// The most a knee whose ankle is not seen bends (AddKneeRange).
constexpr double kUnseenKneeMaxDeg = 80.0;
// The toe's and heel's image noise, relative to the joints': sqrt(2), an
// error of their own as large again. The mocap feet here turn out of their
// leg planes by 3-10 degrees (SD over the frames) about the one toe-out the
// model holds, 1-2.5 cm at the toe; with the feet tracked at the joints'
// weight the legs fitted worse than without them (docs/benchmarks.md, "Feet
// out of view, and the feet's weight").
constexpr double kFootPointWeight = 0.7071;
// The longest inputs the priors counted once were chosen on, in frames
// (the bench's clips: 172-270 frames, 2.9-8.3 s at 30-60 Hz;
// RobustSolver::OnceWeight).
constexpr double kOnceReferenceFrames = 270.0;
// The least overlap, in cycles, of the frames a trial period apart (FindPeriod).
constexpr double kPeriodOverlap = 0.8;
// The two thigh angles in the sagittal plane sum to 16-27 deg on average
// over the six walking clips of ../shared/data/mocap (SD 7-10 deg): the
// pelvis's forward tilt. The start value; the solve measures its own.
constexpr double kThighSumRad = DegToRad(20.0);
// Facing from the hips' left-right order needs them this far apart in the
// image, in units of the pixel noise.
constexpr double kHipOrderPx = 10.0;
constexpr double kGravity = 9.81;  // m/s^2
constexpr double kMaxLeanRad = DegToRad(15.0);
constexpr double kLeanMinTravelM = 0.15;  // In half a second: slower walkers are not taken to lean.
// The stance legs' parting (FindSway) is smoothed over this much either side
// of a frame, a triangle: single support lasts ~0.4 s (docs/benchmarks.md,
// "The pelvis sways frame by frame").
constexpr double kSwaySmoothingS = 0.25;
// The parting's 1 sigma about --prior-stance-tilt-deg (in the mocap's single
// support the stance leg tilts 3.3-7.5 deg further in than the swing leg).
constexpr double kSwaySigmaDeg = 3.0;
// Normalised units (leg length 1) in metres, for physical rates: an average leg.
constexpr double kLegPerUnitM = 0.87;
constexpr double kAverageHeightM = 1.75;  // An average adult: the free scale's start.
// Inputs faster than this (frames a second) are solved at about this rate first.
constexpr double kCoarseFps = 30.0;
// Stage-0 iterations after which two facings are compared.
constexpr int kFacingIterations = 30;
// Hips travelling slower than this (leg lengths a second) walk in place.
constexpr double kInPlaceLegsPerSecond = 0.1;
// Knees bent forwards beyond this are mirrored; flexion stays below 150 deg.
constexpr double kForwardKneeDeg = 10.0;
constexpr double kMaxKneeFlexion = DegToRad(150.0);
// A knee seen edge-on takes its mirror image where that is this much nearer
// the flexion one gait cycle away.
constexpr double kCycleKneeDeg = 15.0;
// A leg plane whose normal is this near square to the knee's ray (the cosine
// between them, ~14 degrees) is seen edge-on: its crossing with the ray is
// ill-conditioned and the knee's and ankle's depths come from the limbs'
// spheres (docs/benchmarks.md, "Legs seen edge-on").
constexpr double kEdgeOnCos = 0.25;
// A fit from the edge-on start whose final cost exceeds this per pixel
// observation is solved again from the planes' crossings (Run). The bench's
// loops and side-on walks end at 0.8-1.6 (1.4 re-solved 2 of the 9 report
// loops for nothing, 8 % of their time), one turning walk at 1.8-1.9; the
// fits the other start mends end at 1.9-2.2 (docs/benchmarks.md, "Legs seen
// edge-on").
constexpr double kRetryCostPerObservation = 1.6;

bool Has(const Eigen::Vector2d& p) { return !std::isnan(p.x()); }

// How nearly edge-on a leg plane is seen along the unit view direction d:
// 0 from the side up to 53 deg off it, rising to 1 head-on (or from behind).
double EdgeOn(const Eigen::Vector3d& d, const model::Frame<double>& fr) {
  return std::max(0.0, (std::abs(d.dot(fr.fwd)) - 0.6) / 0.4);
}

// Linear interpolation in time over missing (NaN) entries; ends hold.
void FillGaps(std::vector<double>* v, double fallback) {
  const int n = static_cast<int>(v->size());
  int last = -1;
  for (int i = 0; i < n; ++i) {
    if (std::isnan((*v)[i])) continue;
    if (last < 0) {
      for (int k = 0; k < i; ++k) (*v)[k] = (*v)[i];
    } else {
      for (int k = last + 1; k < i; ++k) {
        const double w = static_cast<double>(k - last) / (i - last);
        (*v)[k] = (1 - w) * (*v)[last] + w * (*v)[i];
      }
    }
    last = i;
  }
  if (last < 0) {
    std::fill(v->begin(), v->end(), fallback);
  } else {
    for (int k = last + 1; k < n; ++k) (*v)[k] = (*v)[last];
  }
}


// Window centres at k * step; frame f lies between windows Index(f) and
// Index(f) + 1 (there is always a next one: count = (n - 1) / step + 2).
struct Windows {
  int step = 15;  // Frames between window centres.
  int count = 2;
  int Index(int f) const { return f / step; }
  double Weight(int f) const { return static_cast<double>(f - Index(f) * step) / step; }
  int Next(int f) const { return Index(f) + 1; }
  int Nearest(int f) const { return Weight(f) < 0.5 ? Index(f) : Next(f); }
};

struct State {
  std::vector<std::array<double, kM>> mid;
  std::vector<std::array<double, 2>> leg[2];
  std::vector<double> foot[2][2];  // [side][toe, heel]
  std::vector<std::array<double, kW>> win;
  std::array<double, model::kNumGlobals> glob{};  // Toe-out starts at 0.
  std::vector<unsigned char> stance[2];           // Per frame: the ankle is taken to stand (from the previous stage).
  std::vector<double> alone;                      // Per frame, smoothed: +1 left leg alone, -1 right (FindSway).
  int period = 0;                                 // Gait cycle in frames (0: not periodic enough to use).
  double thigh_sum_rad = kThighSumRad;             // The thighs' mean posture (sum of their angles).
  double foot_to_shank_rad[2] = {kNaN, kNaN};      // Toe, heel: the median angle to the shank where well seen,
  bool foot_to_shank_assumed[2] = {false, false};  // or, too little seen, kToeToShankRad / kHeelToShankRad.
};

}  // namespace

struct SegmentEnd {
  State state;
  double leg = 1.0;                 // RobustSolver::leg_.
  bool cycle_toward_state = false;  // The last stage was a full-rate pass after a coarse one.
  int win_step = 0;                 // RobustSolver::win_.step.
  int coarse_k = 0;                 // > 0: a coarse pass's end (every coarse_k-th frame), the full rate still to solve.
};

namespace {

class RobustSolver {
 public:
  RobustSolver(const SolverInput& in, const LegReconstructorOptions& o, bool coarse_pass = false)
      : in_(in), o_(o), coarse_pass_(coarse_pass) {
    n_ = static_cast<int>(in.tracks->num_frames());
    const camera::CameraModel& c = in.camera;
    cam_.R = c.cam_from_world_rotation;
    cam_.t = c.cam_from_world_translation_m;
    cam_.fx = c.fx_px;
    cam_.fy = c.fy_px;
    cam_.cx = c.cx_px;
    cam_.cy = c.cy_px;
    centre_ = c.CentreInWorld();
    const int wf = std::max(4, static_cast<int>(std::lround(o.window_s * in.fps)));
    win_.step = std::max(2, wf / 2);
    win_.count = (n_ - 1) / win_.step + 2;
    known_lengths_ = in.thigh_m > 0 && in.shank_m > 0;
    floor_scale_ = !known_lengths_ && in.world_from_extrinsics && !o.normalise;
    ratio_free_ = known_lengths_ && o.thigh_ratio_sigma > 0 && !(in.shared_thigh_ratio > 0);
    leg_ = known_lengths_ ? in.thigh_m + in.shank_m : 1.0;
    for (int side = 0; side < 2; ++side) {
      well_seen_[side].resize(n_);
      for (int f = 0; f < n_; ++f) well_seen_[side][f] = Seen(f, side) >= 3;
    }
  }

  // With threads >= 2 the two initial facings, when there are two, are
  // solved side by side, and each later solve evaluates its residuals on
  // two threads (the result is the same for any count).
  StatusOr<JointTrajectories3d> Run(ReconstructionReport* report, int threads = 1);
  // The full-rate solve from a solve of every k-th frame (`coarse`, already
  // run): its state interpolated in time, then stage 1 at the full rate with
  // the gait-cycle prior pulling towards the coarse solve's legs one cycle
  // away (unary, so J'J stays banded).
  StatusOr<JointTrajectories3d> RunFromCoarse(const SegmentEnd& coarse, int k, ReconstructionReport* report,
                                              int threads = 1);
  // The last stage again from where a solve of the same frames ended, with
  // this input's shared lengths.
  StatusOr<JointTrajectories3d> RunFrom(const SegmentEnd& end, ReconstructionReport* report, int threads = 1);
  SegmentEnd End() const { return {state_, leg_, cycle_toward_state_, win_.step, 0}; }

 private:
  Eigen::Vector3d Ray(int f, Joint j) const {  // World direction through the observed pixel.
    const Eigen::Vector2d& p = in_.pixels[f][JointIndex(j)];
    const Eigen::Vector3d d((p.x() - cam_.cx) / cam_.fx, (p.y() - cam_.cy) / cam_.fy, 1.0);
    return (cam_.R.transpose() * d).normalized();
  }
  bool Obs(int f, Joint j) const { return Has(in_.pixels[f][JointIndex(j)]); }

  void Initialise();
  // Run's solve from the start Initialise made: the facings compared, stage
  // 0, what it finds (period, stance...), stage 1; the report's final cost
  // says how well it ended.
  void SolveFromStart(ReconstructionReport* report, int threads);
  // This input's shared lengths (SolveRobust's second pass) in a state
  // solved with its own: the scene scaled about the camera centre to the
  // shared leg (the same image, only the floor's height moves), the
  // thigh's share set.
  void UseSharedLengths(State* s);
  // Leg and foot angles from the rays' crossings with the leg planes; with
  // feet_only the leg angles stay and only the feet are set. Where a leg
  // plane is seen edge-on the angles come from the limbs' spheres instead
  // (ChooseEdgeOn), unless edge_on_start_ is off. Returns the legs and frames
  // seen so.
  int InitialiseAngles(State* s, bool feet_only = false) const;
  // InitialiseAngles's frames whose leg plane is seen edge-on (edge[f]): their
  // angles chosen along each run of them (edge_on_legs.h).
  void ChooseEdgeOn(const std::vector<unsigned char>& edge, const std::vector<EdgeOnLegFrame>& frames,
                    const std::array<double, model::kNumGlobals>& glob, std::vector<double>* alpha,
                    std::vector<double>* shank) const;
  // Turns each heading window to face the way the knees bend (or, seen from
  // the front or back, the hips' left-right order says); sets alt_ where the
  // two cues disagree.
  void InitialiseFacing(State* s);
  double MeanKneeFlexion(const State& s) const;
  // The hips travel less than kInPlaceLegsPerSecond over the sequence (at
  // least 2 s): walking in place, on a treadmill.
  bool InPlace(const State& s) const;
  // Each window's lean into its turn, atan(speed x turn rate / g), from the
  // mid-hip's path half a second either side of the window's centre.
  std::vector<double> Leans(const State& s) const;
  // Stage 0: the gross pose with the feet left out and stiff priors; stage 1: everything.
  double BuildAndSolve(State* s, ReconstructionReport* report, int stage, int max_iterations = 0);
  // One build of the problem: what its residual families share.
  struct Build {
    LeastSquaresProblem* problem;
    State* s;
    int stage;
    bool feet;               // Stage 1: the feet's angles and the priors that need the previous stage.
    double stiff;            // The plane priors' sigmas are scaled by this (0.3 in stage 0).
    bool use_toe, use_heel;  // Toe / heel angles in the problem (stage 1, where tracked).
  };
  // The residual families, added in this order (the order fixes the problem's
  // layout, so the result; the contract of each is stated at its code):
  // the tracked points through the camera (returns the points seen),
  size_t AddObservations(const Build& b) const;
  // the second differences of every per-frame block, scaled to the frame rate,
  void AddSmoothness(const Build& b) const;
  // a foot seen edge-on near its median angle to the shank,
  void AddFootToShank(const Build& b) const;
  // The toe's (q 0) or heel's (1) median angle to the shank over the frames
  // where the leg is well seen and its ankle and that point are seen, and
  // where its ankle swings (standing 0) or stands (1) in the state's stance,
  // or in all of them (-1); NaN with fewer than 10.
  double FootToShankMedian(const State& s, int q, int standing) const;
  // stance ankles kept still,
  void AddStanceSlip(const Build& b) const;
  // legs partly seen or seen edge-on repeating their angles one gait cycle away,
  void AddGaitCycle(const Build& b) const;
  // the thighs' angles summing to their median where seen edge-on,
  void AddThighSum(const Build& b) const;
  // Each knee's flexion within its range (KneeRange).
  void AddKneeRange(const Build& b) const;
  // each window's leg planes (tilt, yaw, lean into a turn) and heading and floor changes,
  void AddLegPlanePriors(const Build& b) const;
  // the treadmill belt's velocity, when walking in place (returns whether added),
  bool AddBeltPrior(const Build& b) const;
  // each leg's splay about the pelvis heading,
  void AddSplayPrior(const Build& b) const;
  // given lengths held loosely, the thigh's share of the leg near theirs,
  void AddThighRatioPrior(const Build& b) const;
  // the two legs' mean tilt (the stance width),
  void AddStanceWidth(const Build& b) const;
  // whether the walk's own stance is found (the tilt priors' centre),
  bool WalkStanceFree(int stage) const { return stage > 0 && o_.walk_stance_deg > 0; }
  // the heading following the hips' travel,
  void AddTravelHeading(const Build& b) const;
  // the pelvis's yaw and roll, the toes' turn out, the pelvis width,
  void AddPelvisPriors(const Build& b) const;
  // with extrinsics, the stance ankles on the floor and the floor's level (returns whether added);
  bool AddFloor(const Build& b) const;
  // then what is known or unused is held fixed, and the blocks get their elimination keys.
  void FixWhatIsKnown(const Build& b, bool floor, bool belt) const;
  void SetOrder(const Build& b) const;
  void InitialiseFeet(State* s) const;
  // Marks the stance ankles of the current estimate: the lower ankle of a
  // frame (and both in double support), kept where it lasts >= 3 frames.
  void FindStance(State* s) const;
  // Where one leg stands alone, frame by frame, from the stance found: the
  // legs part there by the sway global (--prior-stance-tilt-deg).
  void FindSway(State* s) const;
  bool SwayFree() const { return o_.stance_tilt_deg != 0.0 && in_.legs[0] && in_.legs[1]; }
  // Where frame f lies between its windows (at weight w: a later frame
  // measured from f's windows), with the state's sway.
  model::Blend At(const State& s, int f, double w) const {
    return s.alone.empty() ? model::Blend(w) : model::Blend(w, s.alone[f]);
  }
  model::Blend At(const State& s, int f) const { return At(s, f, win_.Weight(f)); }
  // A knee the estimate bends forwards by more than kForwardKneeDeg is put
  // at the mirror image of its shank about the view ray (seen nearly
  // edge-on the two look alike, and the fit cannot pass between them: the
  // straight leg between projects longer).
  void UnbendKnees(State* s) const;
  // The flexion of the knee's mirror image about the view ray where the leg
  // plane is seen nearly edge-on and the mirror is a valid bend; else NaN.
  double MirroredFlexion(const State& s, int side, int f) const;
  // EdgeOn for a leg's plane in frame f, seen from the camera towards the mid-hip.
  double EdgeOnAt(const State& s, int f, int side) const;
  // A knee seen nearly edge-on whose mirror image is much nearer the flexion
  // one gait cycle before and after takes the mirror (walking repeats).
  void CycleKnees(State* s) const;
  // The median sum of the two thigh angles where both legs are well seen.
  void FindThighSum(State* s) const;
  // Leg points seen in frame f (hip, knee, ankle; toe and heel where tracked).
  int Seen(int f, int side) const;
  // The gait cycle from the thigh angles of the current estimate where the
  // legs are well seen: the lag of the strongest autocorrelation in
  // 0.6-1.6 s, if above 0.6.
  void FindPeriod(State* s) const;
  JointTrajectories3d Output(const State& s, ReconstructionReport* report) const;

  const SolverInput& in_;
  const LegReconstructorOptions& o_;
  int n_ = 0;
  model::Pinhole cam_;
  Eigen::Vector3d centre_;
  Windows win_;
  bool known_lengths_ = false, floor_scale_ = false;
  bool ratio_free_ = false;  // Lengths given, the thigh's share of the leg held loosely (and not shared yet).
  // The ankle's height over the floor, as a fraction of the leg, 1 sigma.
  // With the lengths known it fits the rig's own ankle (skeletons place the
  // joint differently); with the scale from the floor it must come from
  // anthropometry, tight, or it trades against the scale (docs/benchmarks.md,
  // "Solver decisions": ankle height).
  double AnkleHeightSigmaPerLeg() const { return floor_scale_ ? 0.01 : 0.03; }
  // The mid-hip's acceleration and the floor's change per window, 1 sigma:
  // as given, else the defaults of this mode (LegReconstructorOptions).
  double HipAccelM_S2() const {
    using O = LegReconstructorOptions;
    return o_.hip_accel_m_s2 > 0 ? o_.hip_accel_m_s2
           : floor_scale_        ? O::kHipAccelFloorScaleM_S2
                                 : O::kHipAccelKnownLengthsM_S2;
  }
  // The floor's default with known lengths holds it level; from stage 1 on,
  // a floor the previous stage found rising or falling steadily is let follow
  // its slope (a ramp, a sloping street, extrinsics tilted).
  double FloorChangeM(const State& s, int stage) const {
    using O = LegReconstructorOptions;
    if (o_.floor_change_m > 0) return o_.floor_change_m;
    if (floor_scale_) return O::kFloorChangeFloorScaleM;
    return stage > 0 && std::abs(FloorRise(s)) >= O::kSlopedFloorRiseM ? O::kFloorChangeSlopedM
                                                                       : O::kFloorChangeKnownLengthsM;
  }
  // The windows' floor levels fitted by a line in time: its rise from the
  // first window to the last.
  double FloorRise(const State& s) const;
  // The lower toe held on the floor too (known lengths, the toes tracked,
  // extrinsics): the toes' floor prior.
  bool ToeFloor(const Build& b) const {
    return known_lengths_ && o_.toe_floor_sigma_m > 0 && b.use_toe && in_.world_from_extrinsics && in_.legs[0] &&
           in_.legs[1];
  }
  // The weight of a prior on a global that stands in for what each frame
  // would otherwise bias (the pelvis width, the ankle's height, the toes'
  // turn): counted once, its share of the evidence would fall with the
  // frames, and the globals drift with the frames' bias on long inputs (and
  // at high frame rates). It was chosen on inputs of up to
  // kOnceReferenceFrames; beyond, it grows as the square root of the frames,
  // so its share stays (docs/benchmarks.md, "Priors counted once, and long
  // inputs").
  double OnceWeight() const { return std::sqrt(std::max(1.0, n_ / kOnceReferenceFrames)); }
  double leg_ = 1.0;  // thigh + shank in model units (initial when free)
  State state_;
  std::optional<State> alt_;  // The other initial facing (hips vs knees), when they disagree.
  // Legs seen edge-on start from the limbs' spheres; with how many legs and
  // frames the start found so.
  bool edge_on_start_ = true;
  int edge_leg_frames_ = 0;
  // The cycle prior pulls towards the state's legs one cycle away (unary)
  // instead of linking the frames (the full-rate pass after a coarse one).
  bool cycle_toward_state_ = false;
  int eval_threads_ = 1;      // For each solve's residuals (LeastSquaresProblem::Options::threads).
  bool coarse_pass_ = false;  // Solving every k-th frame, for a full-rate pass after.
  std::vector<unsigned char> well_seen_[2];  // Per leg and frame: at least 3 of its points seen.
};

void RobustSolver::Initialise() {
  State& s = state_;
  s.glob[model::kScale] = leg_;
  s.glob[model::kThighRatio] = in_.shared_thigh_ratio > 0 ? in_.shared_thigh_ratio
                               : known_lengths_           ? in_.thigh_m / leg_
                                                          : 0.5;
  s.glob[model::kHalfWidth] = kHalfPelvisPerLeg * leg_;
  s.glob[model::kToeLength] = kToePerLeg * leg_;
  s.glob[model::kHeelLength] = kHeelPerLeg * leg_;
  s.glob[model::kAnkleHeight] = kAnkleHeightPerLeg * leg_;
  s.glob[model::kStanceTilt] = 0.0;
  // The sway starts at none, where stage 0 (which has none) leaves the legs:
  // started at its prior's centre, a head-on walk (the legs' parting in full
  // view) went to another minimum, 62 -> 81 mm.
  s.glob[model::kSway] = 0.0;
  s.glob[model::kToeFloor] = kToeFloorPerLeg * leg_;  // Found again where it is used (AddFloor).
  if (floor_scale_) {
    // Start from an average adult (1.75 m): the floor decides the rest.
    s.glob[model::kScale] = leg_ = in_.shared_scale > 0   ? in_.shared_scale
                                   : in_.height_leg_m > 0 ? in_.height_leg_m
                                                          : anthropometry::kLegPerHeight * kAverageHeightM;
    s.glob[model::kHalfWidth] = kHalfPelvisPerLeg * leg_;
    s.glob[model::kToeLength] = kToePerLeg * leg_;
    s.glob[model::kHeelLength] = kHeelPerLeg * leg_;
    s.glob[model::kAnkleHeight] = kAnkleHeightPerLeg * leg_;
  }

  // 1. Range to the subject from the apparent leg length (largest over about one gait cycle).
  std::vector<double> apparent(n_, kNaN);
  for (int f = 0; f < n_; ++f) {
    double best = kNaN;
    for (int side = 0; side < 2; ++side) {
      if (!in_.legs[side]) continue;
      const LegJoints lj = LegOf(static_cast<Side>(side));
      if (!Obs(f, lj.hip) || !Obs(f, lj.ankle)) continue;
      double a = std::acos(std::clamp(Ray(f, lj.hip).dot(Ray(f, lj.ankle)), -1.0, 1.0));
      if (Obs(f, lj.knee)) {
        a = std::acos(std::clamp(Ray(f, lj.hip).dot(Ray(f, lj.knee)), -1.0, 1.0)) +
            std::acos(std::clamp(Ray(f, lj.knee).dot(Ray(f, lj.ankle)), -1.0, 1.0));
      }
      best = std::isnan(best) ? a : std::max(best, a);
    }
    apparent[f] = best;
  }
  const int half = std::max(2, static_cast<int>(0.6 * in_.fps));
  std::vector<double> range(n_, kNaN);
  for (int f = 0; f < n_; ++f) {
    double m = kNaN;
    for (int k = std::max(0, f - half); k <= std::min(n_ - 1, f + half); ++k) {
      if (!std::isnan(apparent[k])) m = std::isnan(m) ? apparent[k] : std::max(m, apparent[k]);
    }
    if (m > 1e-6) range[f] = 0.98 * leg_ / m;
  }
  FillGaps(&range, 5.0);

  // 2. Mid-hip on its ray at that range.
  std::vector<double> mx(n_, kNaN), my(n_, kNaN), mz(n_, kNaN);
  for (int f = 0; f < n_; ++f) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (Joint j : {Joint::kLHip, Joint::kRHip}) {
      if (Obs(f, j)) d += Ray(f, j);
    }
    if (d.norm() < 1e-9) continue;
    const Eigen::Vector3d m = centre_ + range[f] * d.normalized();
    mx[f] = m.x();
    my[f] = m.y();
    mz[f] = m.z();
  }
  FillGaps(&mx, centre_.x());
  FillGaps(&my, centre_.y());
  FillGaps(&mz, centre_.z() + 5.0);
  s.mid.resize(n_);
  for (int f = 0; f < n_; ++f) s.mid[f] = {mx[f], my[f], mz[f], 0.0, 0.0};

  // 3. Heading per window from the direction of travel; the overall
  // direction where the subject barely moves.
  auto heading_between = [&](int a, int b) -> double {
    const double dx = mx[b] - mx[a], dz = mz[b] - mz[a];
    if (std::hypot(dx, dz) < 0.15 * leg_) return kNaN;
    return std::atan2(dx, dz);
  };
  double overall = heading_between(0, n_ - 1);
  if (std::isnan(overall)) {
    // Facing across the view: the plane faces the camera.
    const Eigen::Vector3d view = cam_.R.row(2).transpose();
    overall = std::atan2(view.z(), -view.x());  // fwd perpendicular to the view, horizontal
  }
  s.win.assign(win_.count, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
  std::vector<double> psi(win_.count, kNaN);
  for (int k = 0; k < win_.count; ++k) {
    const int c = std::min(k * win_.step, n_ - 1);
    psi[k] = heading_between(std::max(0, c - win_.step), std::min(n_ - 1, c + win_.step));
  }
  // A direction of travel seen in fewer than three windows in a row (about
  // 0.7 s) is taken for noise in the range estimate, not travel: on a walk in
  // place (a treadmill) two such windows once set the heading of a whole
  // 900-frame segment 90 degrees off, and its solve converged to a mirrored
  // pose at the iteration cap.
  for (int k = 0; k < win_.count;) {
    int e = k;
    while (e < win_.count && !std::isnan(psi[e])) ++e;
    if (e - k < 3) std::fill(psi.begin() + k, psi.begin() + e, kNaN);
    k = e + 1;
  }
  // Unwrap towards the overall heading, then fill.
  double prev = overall;
  for (int k = 0; k < win_.count; ++k) {
    if (std::isnan(psi[k])) continue;
    psi[k] += 2 * M_PI * std::round((prev - psi[k]) / (2 * M_PI));
    prev = psi[k];
  }
  FillGaps(&psi, overall);
  for (int k = 0; k < win_.count; ++k) s.win[k][model::kHeading] = psi[k];

  edge_leg_frames_ = InitialiseAngles(&s);
  // 4. Which way each window faces.
  InitialiseFacing(&s);
}

void RobustSolver::InitialiseFacing(State* s) {
  // Knees bend backwards: a window whose knees bend forwards faces against
  // its direction of travel (walking backwards, or a stop). Seen from the
  // front or the back the knees bend in depth and say little, but the pelvis
  // is broadside and the hips' left-right order in the image tells: where the
  // two cues disagree, both facings are solved (stage 0) and the lower cost
  // wins (Run).
  std::vector<unsigned char> knee_flip(win_.count, 0), hip_flip(win_.count, 0);
  const double hip_px = kHipOrderPx * o_.noise_px;
  bool differ = false;
  for (int k = 0; k < win_.count; ++k) {
    const int c = k * win_.step;
    const int a = std::max(0, c - win_.step), b = std::min(n_, c + win_.step);
    double flex = 0;
    int count = 0;
    for (int f = a; f < b; ++f) {
      for (int side = 0; side < 2; ++side) {
        if (!in_.legs[side]) continue;
        flex += std::sin(s->leg[side][f][1]);
        ++count;
      }
    }
    knee_flip[k] = hip_flip[k] = count && flex / count < -0.02;
    // Observed left-to-right hip vector along the one this heading predicts
    // (mean over the window, pixels), and the predicted separation.
    const double psi = s->win[k][model::kHeading];
    const Eigen::Vector3d left(std::cos(psi), 0.0, -std::sin(psi));
    double along = 0, sep = 0;
    int m = 0;
    for (int f = a; f < b; ++f) {
      if (!Obs(f, Joint::kLHip) || !Obs(f, Joint::kRHip)) continue;
      const Eigen::Vector3d mid(s->mid[f][0], s->mid[f][1], s->mid[f][2]);
      const Eigen::Vector3d pl = cam_.R * (mid + s->glob[model::kHalfWidth] * left) + cam_.t;
      const Eigen::Vector3d pr = cam_.R * (mid - s->glob[model::kHalfWidth] * left) + cam_.t;
      if (pl.z() <= 0 || pr.z() <= 0) continue;
      const Eigen::Vector2d pred(cam_.fx * (pl.x() / pl.z() - pr.x() / pr.z()),
                                 cam_.fy * (pl.y() / pl.z() - pr.y() / pr.z()));
      if (pred.norm() < 1e-9) continue;
      along += (in_.pixels[f][JointIndex(Joint::kLHip)] - in_.pixels[f][JointIndex(Joint::kRHip)]).dot(pred.normalized());
      sep += pred.norm();
      ++m;
    }
    if (m > 0 && std::abs(along / m) > hip_px && sep / m > hip_px) hip_flip[k] = along < 0;
    differ = differ || hip_flip[k] != knee_flip[k];
  }
  auto face = [&](State* t, const std::vector<unsigned char>& flip) {
    for (int k = 0; k < win_.count; ++k) {
      if (flip[k]) t->win[k][model::kHeading] += M_PI;
    }
    for (int k = 1; k < win_.count; ++k) {
      double& h = t->win[k][model::kHeading];
      h += 2 * M_PI * std::round((t->win[k - 1][model::kHeading] - h) / (2 * M_PI));
    }
    InitialiseAngles(t);
    if (MeanKneeFlexion(*t) < 0) {
      State flipped = *t;
      for (auto& w : flipped.win) w[model::kHeading] += M_PI;
      InitialiseAngles(&flipped);
      if (MeanKneeFlexion(flipped) > MeanKneeFlexion(*t)) *t = flipped;
    }
  };
  alt_.reset();
  if (differ) {
    alt_ = *s;
    face(&*alt_, hip_flip);
  }
  face(s, knee_flip);
}

int RobustSolver::InitialiseAngles(State* s, bool feet_only) const {
  int edge_count = 0;
  for (int side = 0; side < 2; ++side) {
    const LegJoints lj = LegOf(static_cast<Side>(side));
    std::vector<double> alpha(n_, kNaN), shank(n_, kNaN), foot[2] = {std::vector<double>(n_, kNaN),
                                                                      std::vector<double>(n_, kNaN)};
    std::vector<unsigned char> edge(n_, 0);
    std::vector<EdgeOnLegFrame> edge_frames(feet_only ? 0 : n_);
    for (int f = 0; f < n_; ++f) {
      const Frame<double> fr = model::LegFrame(s->mid[f].data(), s->win[win_.Index(f)].data(),
                                               s->win[win_.Next(f)].data(), At(*s, f), s->glob.data(), side);
      const Eigen::Vector3d hip = model::Hip(s->mid[f].data(), fr, s->glob.data(), side);
      auto on_plane = [&](Joint j, Eigen::Vector3d* p) {
        if (!Obs(f, j)) return false;
        const Eigen::Vector3d d = Ray(f, j);
        const double den = d.dot(fr.left);
        if (std::abs(den) < 0.05) return false;  // Plane seen edge-on.
        const double t = (hip - centre_).dot(fr.left) / den;
        if (t <= 0) return false;
        *p = centre_ + t * d;
        return true;
      };
      auto angle = [&](const Eigen::Vector3d& v) { return std::atan2(v.dot(fr.fwd), v.dot(fr.down)); };
      Eigen::Vector3d knee, ankle, p;
      const double l1 = s->glob[model::kScale] * s->glob[model::kThighRatio];
      const double l2 = s->glob[model::kScale] * (1 - s->glob[model::kThighRatio]);
      if (feet_only) {
        alpha[f] = s->leg[side][f][0];
        shank[f] = s->leg[side][f][0] - s->leg[side][f][1];
      }
      // The knee's ray against the plane's normal, on_plane's denominator (not EdgeOn(), the view along the walk):
      // below kEdgeOnCos the crossing is ill-conditioned.
      const bool edge_on =
          !feet_only && Obs(f, lj.knee) && Obs(f, lj.ankle) && std::abs(Ray(f, lj.knee).dot(fr.left)) < kEdgeOnCos;
      edge_count += edge_on;
      if (edge_on && edge_on_start_) {
        edge[f] = 1;
        edge_frames[f] = {hip, fr.fwd, fr.down, Ray(f, lj.knee), Ray(f, lj.ankle)};
        continue;
      }
      bool have_knee = !feet_only && on_plane(lj.knee, &knee);
      if (have_knee) alpha[f] = angle(knee - hip);
      const Eigen::Vector3d knee_model =
          hip + l1 * (std::isnan(alpha[f]) ? fr.down : model::Along(fr, alpha[f]));
      if (!feet_only && on_plane(lj.ankle, &ankle)) {
        shank[f] = angle(ankle - knee_model);
        if (!have_knee) {
          // Knee unseen: a straight leg towards the ankle.
          alpha[f] = angle(ankle - hip);
          shank[f] = alpha[f];
        }
      }
      const Eigen::Vector3d ankle_model = knee_model + l2 * model::Along(fr, std::isnan(shank[f]) ? 0.0 : shank[f]);
      const Joint points[2] = {lj.toe, lj.heel};
      // Only where the ankle is seen: from a modelled ankle the foot's
      // direction is a guess, and a foot mostly out of view started turned
      // back (docs/benchmarks.md, "Feet out of view").
      if (Obs(f, lj.ankle)) {
        for (int q = 0; q < 2; ++q) {
          if (on_plane(points[q], &p)) foot[q][f] = angle(p - ankle_model);
        }
      }
    }
    ChooseEdgeOn(edge, edge_frames, s->glob, &alpha, &shank);
    FillGaps(&alpha, 0.0);
    FillGaps(&shank, 0.0);
    s->leg[side].resize(n_);
    for (int f = 0; f < n_ && !feet_only; ++f) {
      // Keep the flexion in (-pi, pi].
      double beta = alpha[f] - shank[f];
      beta = std::remainder(beta, 2 * M_PI);
      s->leg[side][f] = {alpha[f], beta};
    }
    FillGaps(&foot[0], 1.2);
    FillGaps(&foot[1], -0.6);
    s->foot[side][0] = foot[0];
    s->foot[side][1] = foot[1];
  }
  return edge_count;
}

void RobustSolver::ChooseEdgeOn(const std::vector<unsigned char>& edge, const std::vector<EdgeOnLegFrame>& frames,
                                const std::array<double, model::kNumGlobals>& glob, std::vector<double>* alpha,
                                std::vector<double>* shank) const {
  EdgeOnLegOptions o;
  o.thigh_m = glob[model::kScale] * glob[model::kThighRatio];
  o.shank_m = glob[model::kScale] * (1 - glob[model::kThighRatio]);
  o.frame_dt_s = 1.0 / in_.fps;
  const int n = static_cast<int>(edge.size());
  auto known = [&](int f) -> std::optional<std::array<double, 2>> {
    if (f < 0 || f >= n || edge[f] || std::isnan((*alpha)[f]) || std::isnan((*shank)[f])) return std::nullopt;
    return std::array<double, 2>{(*alpha)[f], (*alpha)[f] - (*shank)[f]};
  };
  for (int a = 0; a < n;) {
    if (!edge[a]) {
      ++a;
      continue;
    }
    int b = a;
    while (b < n && edge[b]) ++b;
    const std::vector<EdgeOnLegFrame> run(frames.begin() + a, frames.begin() + b);
    const auto angles = ChooseEdgeOnLegAngles(run, centre_, o, known(a - 1), known(b));
    for (int f = a; f < b; ++f) {
      (*alpha)[f] = angles[f - a][0];
      (*shank)[f] = angles[f - a][0] - angles[f - a][1];
    }
    a = b;
  }
}

void RobustSolver::InitialiseFeet(State* s) const {
  InitialiseAngles(s, true);
  for (int q = 0; q < 2; ++q) {
    const bool tracked = q == 0 ? in_.toe : in_.heel;
    const double median = tracked ? FootToShankMedian(*s, q, -1) : kNaN;
    s->foot_to_shank_assumed[q] = tracked && std::isnan(median);
    s->foot_to_shank_rad[q] = !s->foot_to_shank_assumed[q] ? median : q == 0 ? kToeToShankRad : kHeelToShankRad;
  }
}

double RobustSolver::FootToShankMedian(const State& s, int q, int standing) const {
  std::vector<double> v;
  for (int side = 0; side < 2; ++side) {
    if (!in_.legs[side] || (standing >= 0 && static_cast<int>(s.stance[side].size()) != n_)) continue;
    const LegJoints lj = LegOf(static_cast<Side>(side));
    for (int f = 0; f < n_; ++f) {
      if (!well_seen_[side][f] || !Obs(f, lj.ankle) || !Obs(f, q == 0 ? lj.toe : lj.heel)) continue;
      if (standing >= 0 && (s.stance[side][f] != 0) != (standing == 1)) continue;
      const std::array<double, 2>& leg = s.leg[side][f];
      v.push_back(std::remainder(s.foot[side][q][f] - (leg[0] - leg[1]), 2 * M_PI));
    }
  }
  if (v.size() < 10) return kNaN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

int RobustSolver::Seen(int f, int side) const {
  const LegJoints lj = LegOf(static_cast<Side>(side));
  int seen = Obs(f, lj.hip) + Obs(f, lj.knee) + Obs(f, lj.ankle);
  if (in_.toe) seen += Obs(f, lj.toe);
  if (in_.heel) seen += Obs(f, lj.heel);
  return seen;
}

void RobustSolver::FindPeriod(State* s) const {
  s->period = 0;
  const int lo = std::max(2, static_cast<int>(0.6 * in_.fps)), hi = static_cast<int>(1.6 * in_.fps);
  double best = 0.6;
  // A lag is tried where the frames a lag apart overlap by 0.8 of it: with a
  // whole cycle asked for, a walk of two strides (the SFU clip: 2.25 s, its
  // stride 1.14 s) found none, and its legs out of view had no cycle to
  // repeat (docs/benchmarks.md, "A gait period from 0.8 of a cycle").
  for (int lag = lo; lag <= hi && lag < n_ / (1.0 + kPeriodOverlap); ++lag) {
    double sab = 0, saa = 0, sbb = 0;
    int count = 0;
    for (int side = 0; side < 2; ++side) {
      if (!in_.legs[side]) continue;
      // Means over the pairs used, so a drift does not pass for a cycle.
      double ma = 0, mb = 0;
      int m = 0;
      for (int f = 0; f + lag < n_; ++f) {
        if (!well_seen_[side][f] || !well_seen_[side][f + lag]) continue;
        ma += s->leg[side][f][0];
        mb += s->leg[side][f + lag][0];
        ++m;
      }
      if (m < kPeriodOverlap * lag) continue;
      ma /= m;
      mb /= m;
      for (int f = 0; f + lag < n_; ++f) {
        if (!well_seen_[side][f] || !well_seen_[side][f + lag]) continue;
        const double a = s->leg[side][f][0] - ma, b = s->leg[side][f + lag][0] - mb;
        sab += a * b;
        saa += a * a;
        sbb += b * b;
        ++count;
      }
    }
    if (count < kPeriodOverlap * lag || saa <= 0 || sbb <= 0) continue;
    const double r = sab / std::sqrt(saa * sbb);
    if (r > best) {
      best = r;
      s->period = lag;
    }
  }
}

void RobustSolver::FindStance(State* s) const {
  std::vector<double> y[2] = {std::vector<double>(n_, kNaN), std::vector<double>(n_, kNaN)};
  for (int f = 0; f < n_; ++f) {
    for (int side = 0; side < 2; ++side) {
      if (!in_.legs[side]) continue;
      const Frame<double> fr = model::LegFrame(s->mid[f].data(), s->win[win_.Index(f)].data(),
                                               s->win[win_.Next(f)].data(), At(*s, f), s->glob.data(), side);
      const Eigen::Vector3d hip = model::Hip(s->mid[f].data(), fr, s->glob.data(), side);
      const Eigen::Vector3d knee = model::Knee(hip, fr, s->leg[side][f].data(), s->glob.data());
      y[side][f] = model::Ankle(knee, fr, s->leg[side][f].data(), s->glob.data()).y();
    }
  }
  const double margin = 0.03 * leg_;
  for (int side = 0; side < 2; ++side) {
    std::vector<unsigned char>& st = s->stance[side];
    st.assign(n_, 0);
    if (!in_.legs[side] || !in_.legs[1 - side]) continue;
    for (int f = 0; f < n_; ++f) st[f] = y[side][f] <= std::min(y[0][f], y[1][f]) + margin;
    // Runs shorter than 3 frames are crossings, not stance.
    for (int f = 0; f < n_;) {
      int e = f;
      while (e < n_ && st[e] == st[f]) ++e;
      if (st[f] && e - f < 3) std::fill(st.begin() + f, st.begin() + e, 0);
      f = e;
    }
  }
}

void RobustSolver::FindSway(State* s) const {
  s->alone.clear();
  if (!SwayFree() || static_cast<int>(s->stance[0].size()) != n_ || static_cast<int>(s->stance[1].size()) != n_) {
    return;
  }
  // Smoothed: the pelvis sways smoothly from one foot to the other.
  std::vector<double> alone(n_);
  for (int f = 0; f < n_; ++f) {
    alone[f] = (s->stance[0][f] && !s->stance[1][f] ? 1.0 : 0.0) - (s->stance[1][f] && !s->stance[0][f] ? 1.0 : 0.0);
  }
  const int h = static_cast<int>(std::lround(kSwaySmoothingS * in_.fps));
  s->alone.resize(n_);
  for (int f = 0; f < n_; ++f) {
    double sum = 0, weights = 0;
    for (int g = std::max(0, f - h); g <= std::min(n_ - 1, f + h); ++g) {
      const double w = 1.0 - std::abs(g - f) / (h + 1.0);
      sum += w * alone[g];
      weights += w;
    }
    s->alone[f] = sum / weights;
  }
}

double RobustSolver::EdgeOnAt(const State& s, int f, int side) const {
  const Frame<double> fr = model::LegFrame(s.mid[f].data(), s.win[win_.Index(f)].data(), s.win[win_.Next(f)].data(),
                                           At(s, f), s.glob.data(), side);
  return EdgeOn((Eigen::Vector3d(s.mid[f][0], s.mid[f][1], s.mid[f][2]) - centre_).normalized(), fr);
}

double RobustSolver::MirroredFlexion(const State& s, int side, int f) const {
  const std::array<double, 2>& leg = s.leg[side][f];
  const Frame<double> fr = model::LegFrame(s.mid[f].data(), s.win[win_.Index(f)].data(), s.win[win_.Next(f)].data(),
                                           At(s, f), s.glob.data(), side);
  const Eigen::Vector3d hip = model::Hip(s.mid[f].data(), fr, s.glob.data(), side);
  const Eigen::Vector3d knee = model::Knee(hip, fr, leg.data(), s.glob.data());
  // Only where the leg plane is seen within ~50 deg of edge-on; from the
  // side a bend shows and is left to the fit.
  const Eigen::Vector3d d = (knee - centre_).normalized();
  if (EdgeOn(d, fr) <= 0) return kNaN;
  // The view ray's angle in the leg plane (from down towards fwd); the
  // shank's mirror image across the line perpendicular to it looks alike.
  const double view = std::atan2(d.dot(fr.fwd), d.dot(fr.down));
  const double mirrored = 2 * view + M_PI - (leg[0] - leg[1]);
  const double flexion = std::remainder(leg[0] - mirrored, 2 * M_PI);
  return flexion > 0 && flexion < kMaxKneeFlexion ? flexion : kNaN;
}

void RobustSolver::UnbendKnees(State* s) const {
  const double limit = DegToRad(-kForwardKneeDeg);
  for (int side = 0; side < 2; ++side) {
    if (!in_.legs[side]) continue;
    for (int f = 0; f < n_; ++f) {
      if (s->leg[side][f][1] >= limit) continue;
      const double flexion = MirroredFlexion(*s, side, f);
      if (!std::isnan(flexion)) s->leg[side][f][1] = flexion;
    }
  }
}

void RobustSolver::CycleKnees(State* s) const {
  if (s->period <= 0) return;
  const int T = s->period;
  const double margin = DegToRad(kCycleKneeDeg);
  for (int side = 0; side < 2; ++side) {
    if (!in_.legs[side]) continue;
    const std::vector<std::array<double, 2>> before = s->leg[side];
    for (int f = 0; f < n_; ++f) {
      // The flexion one gait cycle before and after (the mean where both are in the sequence).
      double sum = 0;
      int count = 0;
      for (int g : {f - T, f + T}) {
        if (g < 0 || g >= n_) continue;
        sum += before[g][1];
        ++count;
      }
      if (count == 0) continue;
      const double cycle = sum / count;
      const double flexion = MirroredFlexion(*s, side, f);
      if (std::isnan(flexion)) continue;
      if (std::abs(flexion - cycle) + margin < std::abs(before[f][1] - cycle)) s->leg[side][f][1] = flexion;
    }
  }
}

void RobustSolver::FindThighSum(State* s) const {
  s->thigh_sum_rad = kThighSumRad;
  std::vector<double> sums;
  for (int f = 0; f < n_; ++f) {
    if (well_seen_[0][f] && well_seen_[1][f]) sums.push_back(s->leg[0][f][0] + s->leg[1][f][0]);
  }
  if (sums.size() < 10) return;
  std::nth_element(sums.begin(), sums.begin() + static_cast<long>(sums.size() / 2), sums.end());
  s->thigh_sum_rad = sums[sums.size() / 2];
}

double RobustSolver::FloorRise(const State& s) const {
  const int m = win_.count;
  if (m < 3) return 0.0;
  Eigen::ArrayXd level(m);
  for (int k = 0; k < m; ++k) level[k] = s.win[k][model::kFloor];
  const Eigen::ArrayXd k = Eigen::ArrayXd::LinSpaced(m, 0, m - 1) - 0.5 * (m - 1);
  return (k * (level - level.mean())).sum() / k.square().sum() * (m - 1);
}

std::vector<double> RobustSolver::Leans(const State& s) const {
  // The turn from the hips' path, half a second before and after each
  // window's centre (the windows' headings swing at the ends of a sequence).
  std::vector<double> lean(win_.count, 0.0);
  const double metres = known_lengths_ || floor_scale_ ? 1.0 : kLegPerUnitM;
  const int half = std::max(2, static_cast<int>(std::lround(0.5 * in_.fps)));
  const double seconds = half / in_.fps;
  for (int k = 0; k < win_.count; ++k) {
    const int c = k * win_.step, a = c - half, b = c + half;
    if (a < 0 || b >= n_) continue;
    const double x1 = s.mid[c][0] - s.mid[a][0], z1 = s.mid[c][2] - s.mid[a][2];
    const double x2 = s.mid[b][0] - s.mid[c][0], z2 = s.mid[b][2] - s.mid[c][2];
    const double d1 = std::hypot(x1, z1) * metres, d2 = std::hypot(x2, z2) * metres;
    if (d1 < kLeanMinTravelM || d2 < kLeanMinTravelM) continue;  // Too slow to lean.
    const double turn = std::remainder(std::atan2(x2, z2) - std::atan2(x1, z1), 2 * M_PI) / seconds;
    const double speed = 0.5 * (d1 + d2) / seconds;
    lean[k] = std::clamp(std::atan(speed * turn / kGravity), -kMaxLeanRad, kMaxLeanRad);
  }
  return lean;
}

bool RobustSolver::InPlace(const State& s) const {
  if (n_ < 2) return false;
  const double dx = s.mid[n_ - 1][0] - s.mid[0][0], dz = s.mid[n_ - 1][2] - s.mid[0][2];
  const double seconds = (n_ - 1) / in_.fps;
  // Walking over ground covers a leg length in well under two seconds.
  return std::hypot(dx, dz) < kInPlaceLegsPerSecond * leg_ * seconds && seconds > 2.0;
}

double RobustSolver::MeanKneeFlexion(const State& s) const {
  double sum = 0;
  int count = 0;
  for (int side = 0; side < 2; ++side) {
    if (!in_.legs[side]) continue;
    for (int f = 0; f < n_; ++f) {
      sum += std::sin(s.leg[side][f][1]);
      ++count;
    }
  }
  return count ? sum / count : 0.0;
}

size_t RobustSolver::AddObservations(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  double* glob = b.s->glob.data();
  const auto use_toe = b.use_toe;
  const auto use_heel = b.use_heel;
  const double inv_px = 1.0 / o_.noise_px;
  const double cauchy_c = o_.robust_loss_px / o_.noise_px;
  const bool use_feet = b.use_toe || b.use_heel;
  size_t observations = 0;
  for (int f = 0; f < n_; ++f) {
    const int ka = win_.Index(f), kb = win_.Next(f);
    double* wa = s->win[ka].data();
    double* wb = s->win[kb].data();
    for (int side = 0; side < 2; ++side) {
      if (!in_.legs[side]) continue;
      const LegJoints lj = LegOf(static_cast<Side>(side));
      const Joint points[model::kNumLegPoints] = {lj.hip, lj.knee, lj.ankle, lj.toe, lj.heel};
      const bool wanted[model::kNumLegPoints] = {true, true, true, use_toe, use_heel};
      model::LegPoints o{&cam_, At(*s, f), side, inv_px, cauchy_c * cauchy_c, {}, {}, kFootPointWeight};
      int seen = 0;
      for (int k = 0; k < model::kNumLegPoints; ++k) {
        o.seen[k] = wanted[k] && Obs(f, points[k]);
        if (!o.seen[k]) continue;
        const Eigen::Vector2d& p = in_.pixels[f][JointIndex(points[k])];
        o.uv[2 * k] = p.x();
        o.uv[2 * k + 1] = p.y();
        ++seen;
      }
      if (seen == 0) continue;
      observations += static_cast<size_t>(seen);
      double* mid = s->mid[f].data();
      double* leg = s->leg[side][f].data();
      if (use_feet) {
        problem.AddResidualBlock(new model::LegObservationCost<true>(o), nullptr, mid, leg, &s->foot[side][0][f],
                                 &s->foot[side][1][f], wa, wb, glob);
      } else {
        problem.AddResidualBlock(new model::LegObservationCost<false>(o), nullptr, mid, leg, wa, wb, glob);
      }
    }
  }
  return observations;
}

void RobustSolver::AddSmoothness(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  const auto feet = b.feet;
  // Smoothness priors (second differences), scaled to the frame rate.
  const double dt = 1.0 / in_.fps;
  const double inv_mid = 1.0 / (HipAccelM_S2() * dt * dt * (known_lengths_ || floor_scale_ ? 1.0 : 1.0 / kLegPerUnitM));
  const double inv_ang = 1.0 / (o_.joint_accel_rad_s2 * dt * dt);
  // The pelvis's yaw and roll: held smooth from stage 1 on; stage 0, which
  // finds the gross pose and compares the facings, lets it turn as freely as
  // the joints (held from the start, walks towards the camera and a 120 fps
  // loop fitted worse: docs/benchmarks.md, "The pelvis's turn held smooth").
  const double inv_pelvis = b.stage > 0 ? 1.0 / (o_.pelvis_accel_rad_s2 * dt * dt) : inv_ang;
  // From stage 1 on the mid-hip's horizontal acceleration is held about an
  // inverted pendulum's over the previous stage's stance ankles (HipPendulum)
  // in every frame, standing or not (a frame with neither ankle standing
  // keeps a plain second difference), so the problem's structure does not
  // follow the stance labels. Stage 0 has no stance yet.
  const bool pendulum = o_.pendulum_legs > 0 && b.stage > 0 && in_.legs[0] && in_.legs[1] &&
                        static_cast<int>(s->stance[0].size()) == n_ && static_cast<int>(s->stance[1].size()) == n_;
  const double metres = known_lengths_ || floor_scale_ ? 1.0 : kLegPerUnitM;
  const double k_dt2 = kGravity / (o_.pendulum_legs * s->glob[model::kScale] * metres) * dt * dt;
  const double inv_horizontal = pendulum ? 0.0 : inv_mid;
  for (int f = 1; f + 1 < n_; ++f) {
    problem.AddResidualBlock(new model::SecondDifferenceCost<kM>(model::SecondDifference<kM>{
                                 {inv_horizontal, inv_mid, inv_horizontal, inv_pelvis, inv_pelvis}}),
                             nullptr, s->mid[f - 1].data(), s->mid[f].data(), s->mid[f + 1].data());
    if (pendulum) {
      const int standing = s->stance[0][f] + s->stance[1][f];
      const double share[2] = {standing > 0 ? s->stance[0][f] / static_cast<double>(standing) : 0.0,
                               standing > 0 ? s->stance[1][f] / static_cast<double>(standing) : 0.0};
      problem.AddResidualBlock(
          new model::HipPendulumCost(model::HipPendulum{{share[0], share[1]}, At(*s, f), k_dt2, inv_mid}), nullptr,
          s->mid[f - 1].data(), s->mid[f].data(), s->mid[f + 1].data(), s->leg[0][f].data(), s->leg[1][f].data(),
          s->win[win_.Index(f)].data(), s->win[win_.Next(f)].data(), s->glob.data());
    }
    for (int side = 0; side < 2; ++side) {
      if (!in_.legs[side]) continue;
      problem.AddResidualBlock(new model::SecondDifferenceCost<2>(model::SecondDifference<2>{{inv_ang, inv_ang}}),
                               nullptr, s->leg[side][f - 1].data(), s->leg[side][f].data(),
                               s->leg[side][f + 1].data());
      const bool use[2] = {feet && in_.toe, feet && in_.heel};
      for (int q = 0; q < 2; ++q) {
        if (!use[q]) continue;
        problem.AddResidualBlock(new model::SecondDifferenceCost<1>(model::SecondDifference<1>{{inv_ang}}),
                                 nullptr, &s->foot[side][q][f - 1], &s->foot[side][q][f], &s->foot[side][q][f + 1]);
      }
    }
  }
}

void RobustSolver::AddFootToShank(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  const auto feet = b.feet;
  // Seen nearly edge-on, a foot can take its mirror image about the view ray;
  // there it keeps near its median angle to the shank, weighted by the square
  // of edge-on-ness, with a Cauchy loss (a push-off is no mirror)
  // (docs/benchmarks.md, "Solver decisions": foot to shank). A toe or heel
  // not seen in a frame (out of the image, occluded) keeps at full weight
  // near its median angle in the seen frames of its phase, standing or
  // swinging: held by its smoothness alone it turned up or back, 0.3 m off
  // (docs/benchmarks.md, "Feet out of view").
  if (feet && o_.foot_angle_sigma_deg > 0) {
    const double inv = 1.0 / DegToRad(o_.foot_angle_sigma_deg);
    const ceres::LossFunction* foot_loss = problem.AddLoss(std::make_unique<ceres::CauchyLoss>(1.0));
    double unseen[2][2];  // [toe, heel][swinging, standing]
    for (int q = 0; q < 2; ++q) {
      for (int standing = 0; standing < 2; ++standing) unseen[q][standing] = FootToShankMedian(*s, q, standing);
    }
    for (int side = 0; side < 2; ++side) {
      if (!in_.legs[side]) continue;
      const LegJoints lj = LegOf(static_cast<Side>(side));
      for (int f = 0; f < n_; ++f) {
        const double edge_on = EdgeOnAt(*s, f, side);
        for (int q = 0; q < 2; ++q) {
          if (std::isnan(s->foot_to_shank_rad[q])) continue;
          const bool seen = Obs(f, q == 0 ? lj.toe : lj.heel);
          const double weight = (seen ? std::max(0.0, edge_on) * std::max(0.0, edge_on) : 1.0) /
                                (s->foot_to_shank_assumed[q] ? kAssumedFootSigmaScale : 1.0);
          if (weight <= 0) continue;
          const double phase = seen || s->stance[side].empty() ? kNaN : unseen[q][s->stance[side][f] ? 1 : 0];
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::FootToShank, 1, 2, 1>(new model::FootToShank{
                                       std::isnan(phase) ? s->foot_to_shank_rad[q] : phase, weight * inv}),
                                   foot_loss, s->leg[side][f].data(), &s->foot[side][q][f]);
        }
      }
    }
  }
}

void RobustSolver::AddStanceSlip(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  double* glob = b.s->glob.data();
  const auto feet = b.feet;
  const double dt = 1.0 / in_.fps;
  // Stance ankles stay put (found from the previous stage); Cauchy, so a
  // wrong stance label costs little.
  if (feet && o_.stance_slip_m_s > 0) {
    // Displacements over about 1/60 s (every frame up to 60 fps; docs/benchmarks.md,
    // "Solver decisions": stance slip).
    const int gap = std::max(1, static_cast<int>(std::lround(in_.fps / 60.0)));
    const double inv_slip =
        1.0 / (o_.stance_slip_m_s * dt * gap * (known_lengths_ || floor_scale_ ? 1.0 : 1.0 / kLegPerUnitM));
    const ceres::LossFunction* slip_loss = problem.AddLoss(std::make_unique<ceres::CauchyLoss>(1.0));
    for (int side = 0; side < 2; ++side) {
      if (s->stance[side].empty()) continue;
      for (int f = 0; f + gap < n_; f += gap) {
        // In a segment of a long input every pair of frames, weighted 0
        // where not both stand: the problem's structure then does not
        // follow the stance labels, and the segments share their analyses
        // (least_squares.cc; docs/benchmarks.md, "Segments share their analyses").
        const bool stands = s->stance[side][f] && s->stance[side][f + gap];
        if (!stands && !in_.segment_of_many) continue;
        const int ka = win_.Index(f);
        const double w1 = static_cast<double>(f + gap - ka * win_.step) / win_.step;
        if (w1 > 1.0) continue;
        problem.AddResidualBlock(new model::AnkleSlipCost(model::AnkleSlip{At(*s, f), At(*s, f + gap, w1), side,
                                                                           stands ? inv_slip : 0.0, gap * dt}),
                                 slip_loss, s->mid[f].data(), s->mid[f + gap].data(), s->leg[side][f].data(),
                                 s->leg[side][f + gap].data(), s->win[ka].data(), s->win[ka + 1].data(), glob);
      }
    }
  }
}

void RobustSolver::AddGaitCycle(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  const auto feet = b.feet;
  // Walking repeats: a leg that is partly out of view (entering or leaving
  // the image, occluded) or seen edge-on takes its angles from one gait
  // cycle before and after, where it is well seen, instead of extrapolating.
  if (feet && s->period > 0 && o_.cycle_sigma_deg > 0) {
    const double inv = 1.0 / DegToRad(o_.cycle_sigma_deg);
    const int T = s->period;
    // Only runs of at least 0.2 s: shorter gaps the smoothness bridges, and
    // each link across a cycle widens the linear system.
    const int min_run = std::max(3, static_cast<int>(std::lround(0.2 * in_.fps)));
    for (int side = 0; side < 2; ++side) {
      if (!in_.legs[side]) continue;
      std::vector<unsigned char> weak(n_, 0);
      for (int f = 0; f < n_;) {
        int e = f;
        while (e < n_ && !well_seen_[side][e]) ++e;
        if (e - f >= min_run) std::fill(weak.begin() + f, weak.begin() + e, 1);
        f = e + 1;
      }
      // Also where the leg plane is seen nearly edge-on (within ~50 deg of
      // head-on): depth trades against the leg's angles there with little
      // change in the image. Only there: each link across a cycle widens the
      // linear system (docs/benchmarks.md, "Solver decisions": gait cycle).
      for (int f = 0; f < n_; ++f) {
        if (!weak[f] && EdgeOnAt(*s, f, side) > 0) weak[f] = 1;
      }
      const bool unary = cycle_toward_state_;
      for (int f = 0; f < n_; ++f) {
        if (!weak[f]) continue;
        if (unary) {
          std::array<double, 2> leg{0, 0};
          double foot[2] = {0, 0};
          int k = 0;
          for (int g : {f - T, f + T}) {
            if (g < 0 || g >= n_ || !well_seen_[side][g]) continue;
            for (int i = 0; i < 2; ++i) leg[i] += s->leg[side][g][i];
            for (int q = 0; q < 2; ++q) foot[q] += s->foot[side][q][g];
            ++k;
          }
          if (k == 0) continue;
          for (double& v : leg) v /= k;
          const double w = inv * std::sqrt(static_cast<double>(k));
          problem.AddResidualBlock(new model::TowardCost<2>(model::Toward<2>{leg, w}), nullptr, s->leg[side][f].data());
          for (int q = 0; q < 2; ++q) {
            if (!(q == 0 ? in_.toe : in_.heel)) continue;
            problem.AddResidualBlock(new model::TowardCost<1>(model::Toward<1>{{foot[q] / k}, w}), nullptr,
                                     &s->foot[side][q][f]);
          }
          continue;
        }
        for (int g : {f - T, f + T}) {
          if (g < 0 || g >= n_ || !well_seen_[side][g]) continue;
          problem.AddResidualBlock(new model::EqualCost<2>(model::Equal<2>{inv}),
                                   nullptr, s->leg[side][f].data(), s->leg[side][g].data());
          for (int q = 0; q < 2; ++q) {
            if (!(q == 0 ? in_.toe : in_.heel)) continue;
            problem.AddResidualBlock(new model::EqualCost<1>(model::Equal<1>{inv}),
                                     nullptr, &s->foot[side][q][f], &s->foot[side][q][g]);
          }
        }
      }
    }
  }
}

void RobustSolver::AddKneeRange(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  // A knee straightens to about 5 degrees past straight at most and folds to
  // about 160 (a deep squat): outside, a hinge of 2 degrees. Unseen legs and
  // legs seen edge-on otherwise folded forwards (-177 degrees where only the
  // hips were seen); random placements (scripts/bench --sweep): tune draw
  // 46.3 -> 44.6 mm mean, report draw 55.3 both, medians 0.6 mm lower.
  // Only where the leg is not well seen or is seen nearly edge-on: seen
  // broadside the image holds the knee's bend (and a block per leg and frame
  // cost 1-4 % on 100k-frame treadmill walks). Called after stage 0 only: in
  // stage 0 it straightened knees the mirror repair (UnbendKnees, CycleKnees)
  // would have flipped, and the loops came out 2-4 mm worse.
  // Where the ankle itself is unseen (the feet below the image), a walker's
  // range: the walks of ../shared/data/mocap bend their knees 65-78 degrees
  // at most; so folded, an out-of-view shank put its ankle at hip height
  // (docs/benchmarks.md, "Feet below the image").
  const double lo = DegToRad(-5.0), hi = DegToRad(160.0), hi_unseen = DegToRad(kUnseenKneeMaxDeg);
  const double inv = 1.0 / DegToRad(2.0);
  for (int side = 0; side < 2; ++side) {
    if (!in_.legs[side]) continue;
    const Joint ankle = LegOf(static_cast<Side>(side)).ankle;
    for (int f = 0; f < n_; ++f) {
      if (well_seen_[side][f] && !(EdgeOnAt(*s, f, side) > 0)) continue;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::KneeRange, 1, 2>(
                                   new model::KneeRange{lo, Obs(f, ankle) ? hi : hi_unseen, inv}),
                               nullptr, s->leg[side][f].data());
    }
  }
}

void RobustSolver::AddThighSum(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  // The thighs swing in antiphase about the pelvis's posture; where the legs
  // are seen nearly edge-on (from the front or the back) this keeps one thigh
  // from taking the mirror image of its swing.
  if (o_.thigh_sum_sigma_deg > 0 && in_.legs[0] && in_.legs[1]) {
    const double inv = 1.0 / DegToRad(o_.thigh_sum_sigma_deg);
    for (int f = 0; f < n_; ++f) {
      const double edge_on = EdgeOnAt(*s, f, 0);
      if (edge_on <= 0) continue;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::ThighSum, 1, 2, 2>(
                                   new model::ThighSum{s->thigh_sum_rad, edge_on * inv}),
                               nullptr, s->leg[0][f].data(), s->leg[1][f].data());
    }
  }
}

void RobustSolver::AddLegPlanePriors(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  double* glob = b.s->glob.data();
  const auto stiff = b.stiff;
  const auto stage = b.stage;
  const double inv_tilt = 1.0 / DegToRad(stiff * o_.max_tilt_deg);
  const double tilt_mean = DegToRad(o_.tilt_mean_deg);
  const double inv_heading = 1.0 / DegToRad(45.0);
  const double inv_yaw = 1.0 / DegToRad(stiff * o_.leg_yaw_deg);
  // Walking round a bend the body leans into it (the centripetal
  // acceleration over gravity), which tilts the inner leg in and the outer
  // one out: each window's lean from the previous stage's speed and turn.
  const std::vector<double> lean = stage > 0 ? Leans(*s) : std::vector<double>(win_.count, 0.0);
  const double floor_change = FloorChangeM(*s, stage);
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::TiltPrior, 5, kW, kG>(
                               new model::TiltPrior{tilt_mean, inv_tilt, inv_yaw, lean[0]}),
                           nullptr, s->win[0].data(), glob);
  for (int k = 1; k < win_.count; ++k) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::WindowPrior, 6, kW, kW, kG>(new model::WindowPrior{
                                 inv_heading, tilt_mean, inv_tilt, inv_yaw, 1.0 / floor_change, lean[k]}),
                             nullptr, s->win[k - 1].data(), s->win[k].data(), glob);
  }
}

bool RobustSolver::AddBeltPrior(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  double* glob = b.s->glob.data();
  const auto feet = b.feet;
  // The ground under the stance feet: still, unless the hips stay in place
  // while the legs walk (a treadmill), when the belt's velocity is found
  // (1 m/s 1 sigma about still). Not for every walk: with wrong limb lengths
  // the stance feet slid (docs/benchmarks.md, "Solver decisions": belt).
  const bool belt = feet && o_.stance_slip_m_s > 0 && InPlace(*s);
  if (belt) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::BeltPrior, 2, kG>(new model::BeltPrior{1.0}),
                             nullptr, glob);
  }
  return belt;
}

void RobustSolver::AddThighRatioPrior(const Build& b) const {
  if (!ratio_free_) return;
  const double ratio = in_.thigh_m / leg_;
  b.problem->AddResidualBlock(new ceres::AutoDiffCostFunction<model::GlobalPrior, 1, kG>(new model::GlobalPrior{
                                  model::kThighRatio, ratio, 1.0 / (o_.thigh_ratio_sigma * ratio)}),
                              nullptr, b.s->glob.data());
}

void RobustSolver::AddSplayPrior(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  double* glob = b.s->glob.data();
  // The legs' splay: the windows' leg yaws keep near each leg's own mean,
  // free in both stages (fixed at zero in stage 0 it let the gross pose
  // settle with the legs turned the wrong way: docs/benchmarks.md).
  if (o_.splay_deg > 0) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<model::SplayPrior, 2, kG>(new model::SplayPrior{1.0 / DegToRad(o_.splay_deg)}),
        nullptr, glob);
  }
}

void RobustSolver::AddStanceWidth(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  const auto stiff = b.stiff;
  const double inv_tilt = 1.0 / DegToRad(b.stiff * o_.max_tilt_deg);
  const double tilt_mean = DegToRad(o_.tilt_mean_deg);
  // The legs' mean tilt: independent legs hold it to max_tilt_deg / sqrt(2);
  // this adds what holds it to stance_width_deg near its mean, with a Cauchy
  // loss (at 2 sigma of what it adds) so that a wide stance escapes it
  // (docs/benchmarks.md, "Solver decisions": stance width).
  if (o_.stance_width_deg * std::sqrt(2.0) < o_.max_tilt_deg && in_.legs[0] && in_.legs[1]) {
    const double extra = 1.0 / std::pow(DegToRad(stiff * o_.stance_width_deg), 2) - 2.0 * inv_tilt * inv_tilt;
    const ceres::LossFunction* width_loss = problem.AddLoss(std::make_unique<ceres::CauchyLoss>(2.0));
    for (int k = 0; k < win_.count; ++k) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::StanceWidth, 1, kW, kG>(
                                   new model::StanceWidth{tilt_mean, std::sqrt(extra)}),
                               width_loss, s->win[k].data(), s->glob.data());
    }
  }
  // The walk's own stance: the tilt priors centre on the population's mean
  // plus it, so that a wide stance (turning walks, 0-4 degrees outwards
  // where the straight walks are 1-3 inwards) is found over the whole walk
  // rather than pulled in window by window. From stage 1 on: free in stage 0
  // it set the gross pose of a loop whose ankles are mostly out of view
  // wrong (docs/benchmarks.md, "The walk's own stance").
  if (WalkStanceFree(b.stage)) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::GlobalPrior, 1, kG>(new model::GlobalPrior{
                                 model::kStanceTilt, 0.0, OnceWeight() / DegToRad(o_.walk_stance_deg)}),
                             nullptr, s->glob.data());
  }
  // The legs' parting over a stance foot: found where the images show it
  // (the legs' planes face the camera), held near --prior-stance-tilt-deg
  // where they do not (side on, the pelvis's sway runs along the view rays).
  if (!s->alone.empty()) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<model::GlobalPrior, 1, kG>(new model::GlobalPrior{
            model::kSway, 0.5 * DegToRad(o_.stance_tilt_deg), OnceWeight() / DegToRad(0.5 * kSwaySigmaDeg)}),
        nullptr, s->glob.data());
  }
}

void RobustSolver::AddTravelHeading(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  // Heading from the direction of travel, where the subject travels (init speed > 0.3 leg/s).
  if (o_.travel_heading_deg > 0) {
    const double inv_travel = 1.0 / DegToRad(o_.travel_heading_deg);
    for (int k = 0; k < win_.count; ++k) {
      const int c = std::min(k * win_.step, n_ - 1);
      const int a = std::max(0, c - win_.step), b = std::min(n_ - 1, c + win_.step);
      if (b <= a) continue;
      const double dist = std::hypot(s->mid[b][0] - s->mid[a][0], s->mid[b][2] - s->mid[a][2]);
      if (dist < 0.3 * leg_ * (b - a) / in_.fps) continue;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::HeadingFollowsTravel, 1, kM, kM, kW>(
                                   new model::HeadingFollowsTravel{inv_travel}),
                               nullptr, s->mid[a].data(), s->mid[b].data(), s->win[k].data());
    }
  }
}

void RobustSolver::AddPelvisPriors(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  double* glob = b.s->glob.data();
  const double inv_pelvis = 1.0 / DegToRad(b.stiff * o_.pelvis_yaw_deg);
  const double inv_roll = 1.0 / DegToRad(b.stiff * o_.pelvis_roll_deg);
  for (int f = 0; f < n_; ++f) {
    problem.AddResidualBlock(new model::ZeroPriorCost(model::ZeroPrior{model::kPelvisYaw, inv_pelvis}),
                             nullptr, s->mid[f].data());
    problem.AddResidualBlock(new model::ZeroPriorCost(model::ZeroPrior{model::kPelvisRoll, inv_roll}),
                             nullptr, s->mid[f].data());
  }
  // The feet's turn out of the leg planes: walkers toe out by ~7 degrees,
  // 1 SD ~4.5 (7.3 +- 4.4 at 16 years in 400 children, J Pediatr Orthop
  // 16(5):570, 1996; 7.5 on average in "The angle of gait", JBJS 14(4),
  // 1932). Side on it is seen only as depth: held within 10 degrees, the
  // fits crawled along it for 30-60 iterations (docs/benchmarks.md, "The
  // toes' turn").
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::ToeOutPrior, 2, kG>(
                               new model::ToeOutPrior{DegToRad(7.0), OnceWeight() / DegToRad(5.0)}),
                           nullptr, glob);
  // The foot's points' distances from the ankle: skeletons and trackers put
  // the toe 0.12-0.24 of the leg from the ankle (a joint at the ball of the
  // foot, a toe tip) and the heel 0.05-0.10. Held loosely there: seen, the
  // feet decide; toe points a failing fit set aside as outliers left the
  // length free, and it grew to 14.6 m.
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::LengthPerLegPrior, 1, kG>(
                               new model::LengthPerLegPrior{model::kToeLength, kToePerLeg, OnceWeight() / 0.05}),
                           nullptr, glob);
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::LengthPerLegPrior, 1, kG>(
                               new model::LengthPerLegPrior{model::kHeelLength, kHeelPerLeg, OnceWeight() / 0.03}),
                           nullptr, glob);
  // The pelvis width is barely observed (side on, the hips overlap): held to
  // its start value within 0.005 of the leg (docs/benchmarks.md, "Solver
  // decisions": pelvis width).
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<model::LengthPerLegPrior, 1, kG>(
          new model::LengthPerLegPrior{model::kHalfWidth, kHalfPelvisPerLeg, OnceWeight() / 0.005}),
      nullptr, glob);
}

bool RobustSolver::AddFloor(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  double* glob = b.s->glob.data();
  const bool floor = in_.world_from_extrinsics && in_.legs[0] && in_.legs[1];
  if (floor) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<model::AnkleHeightPrior, 1, kG>(
            new model::AnkleHeightPrior{kAnkleHeightPerLeg, OnceWeight() / AnkleHeightSigmaPerLeg()}),
        nullptr, glob);
    const ceres::LossFunction* floor_loss = problem.AddLoss(std::make_unique<ceres::HuberLoss>(2.0));
    if (floor_scale_ && in_.height_leg_m > 0 && !(in_.shared_scale > 0)) {
      // A height given: people's legs are Winter's share of their height
      // to within ~4 % (1 sigma), which the floor's evidence then moves.
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::GlobalPrior, 1, kG>(new model::GlobalPrior{
                                   model::kScale, in_.height_leg_m, 1.0 / (kHeightLegSigma * in_.height_leg_m)}),
                               nullptr, glob);
    }
    // With the scale from the floor the floor must stay where the camera
    // says (docs/benchmarks.md, "Solver decisions": floor level).
    for (int k = 0; floor_scale_ && k < win_.count; ++k) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<model::FloorLevelPrior, 1, kW>(
                                   new model::FloorLevelPrior{1.0 / o_.floor_level_m}),
                               floor_loss, s->win[k].data());
    }
    // Held closer below the stance height with known lengths only: with the
    // scale from the floor it moved the scale (docs/benchmarks.md, "The
    // stance ankle held closer below the floor").
    const double below_m = known_lengths_ && o_.floor_below_sigma_m > 0 ? o_.floor_below_sigma_m : o_.floor_sigma_m;
    for (int f = 0; f < n_; ++f) {
      const int ka = win_.Index(f), kb = win_.Next(f);
      problem.AddResidualBlock(
          new model::AnkleFloorCost(model::FloorCost{At(*s, f), 1.0 / o_.floor_sigma_m, 1.0 / below_m}), floor_loss,
          s->mid[f].data(), s->leg[0][f].data(), s->leg[1][f].data(), s->win[ka].data(), s->win[kb].data(), glob);
    }
    if (ToeFloor(b)) {
      // The toe's height over the floor starts where the state puts it (its
      // median over the frames), then is free.
      std::vector<double> over;
      for (int f = 0; f < n_; ++f) {
        const int ka = win_.Index(f), kb = win_.Next(f);
        const model::Blend w = At(*s, f);
        double low = std::numeric_limits<double>::infinity();
        for (int side = 0; side < 2; ++side) {
          low = std::min(low, model::ToeHeight(s->mid[f].data(), s->leg[side][f].data(), &s->foot[side][0][f],
                                               s->win[ka].data(), s->win[kb].data(), w, glob, side));
        }
        const double level = w.Mix(s->win[ka][model::kFloor], s->win[kb][model::kFloor]);
        if (std::isfinite(low - level)) over.push_back(low - level);
      }
      if (!over.empty()) {
        std::nth_element(over.begin(), over.begin() + over.size() / 2, over.end());
        glob[model::kToeFloor] = over[over.size() / 2];
      }
      for (int f = 0; f < n_; ++f) {
        const int ka = win_.Index(f), kb = win_.Next(f);
        problem.AddResidualBlock(
            new model::ToeFloorCost(model::ToeFloor{At(*s, f), 1.0 / o_.toe_floor_sigma_m, 2.0 / o_.toe_floor_sigma_m}),
            floor_loss, s->mid[f].data(), s->leg[0][f].data(), s->leg[1][f].data(), &s->foot[0][0][f],
            &s->foot[1][0][f], s->win[ka].data(), s->win[kb].data(), glob);
      }
    }
  }
  return floor;
}

void RobustSolver::FixWhatIsKnown(const Build& b, bool floor, bool belt) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  double* glob = b.s->glob.data();
  const auto feet = b.feet;
  const auto use_toe = b.use_toe;
  const auto use_heel = b.use_heel;
  const bool use_feet = b.use_toe || b.use_heel;
  // Globals: what is known stays fixed.
  std::vector<int> fixed;
  if (known_lengths_) {
    fixed = {model::kScale};
    if (!ratio_free_) fixed.push_back(model::kThighRatio);
  } else {
    if (!floor_scale_ || in_.shared_scale > 0) fixed.push_back(model::kScale);
    if (in_.shared_thigh_ratio > 0) fixed.push_back(model::kThighRatio);
  }
  if (!feet || !in_.toe) fixed.push_back(model::kToeLength);
  if (!feet || !in_.heel) fixed.push_back(model::kHeelLength);
  if (!feet || (!in_.toe && !in_.heel)) {
    fixed.push_back(model::kToeOutLeft);
    fixed.push_back(model::kToeOutRight);
  }
  if (!feet) fixed.push_back(model::kHalfWidth);
  if (!floor) fixed.push_back(model::kAnkleHeight);
  if (!ToeFloor(b)) fixed.push_back(model::kToeFloor);
  if (!belt) {
    fixed.push_back(model::kBeltX);
    fixed.push_back(model::kBeltZ);
  }
  if (!WalkStanceFree(b.stage)) fixed.push_back(model::kStanceTilt);
  if (s->alone.empty()) fixed.push_back(model::kSway);
  if (!(o_.splay_deg > 0)) {
    fixed.push_back(model::kSplayLeft);
    fixed.push_back(model::kSplayRight);
  }
  if (!fixed.empty()) problem.SetFixedEntries(glob, fixed);
  if (use_feet && !(use_toe && use_heel)) {
    const int unused = use_toe ? 1 : 0;
    for (int side = 0; side < 2; ++side) {
      for (int f = 0; f < n_; ++f) {
        double* p = &s->foot[side][unused][f];
        if (problem.HasParameterBlock(p)) problem.SetParameterBlockConstant(p);
      }
    }
  }
  for (int side = 0; side < 2; ++side) {
    if (in_.legs[side]) continue;
    for (int f = 0; f < n_; ++f) {
      if (problem.HasParameterBlock(s->leg[side][f].data())) problem.SetParameterBlockConstant(s->leg[side][f].data());
    }
  }
}

void RobustSolver::SetOrder(const Build& b) const {
  LeastSquaresProblem& problem = *b.problem;
  State* s = b.s;
  // Frames in time order, each heading window after the last frame it
  // spans, the globals last: J'J is then banded.
  for (int f = 0; f < n_; ++f) {
    problem.SetOrderingKey(s->mid[f].data(), f);
    for (int side = 0; side < 2; ++side) {
      problem.SetOrderingKey(s->leg[side][f].data(), f);
      for (int q = 0; q < 2; ++q) problem.SetOrderingKey(&s->foot[side][q][f], f);
    }
  }
  for (int k = 0; k < win_.count; ++k) problem.SetOrderingKey(s->win[k].data(), (k + 1) * win_.step - 0.5);
}

double RobustSolver::BuildAndSolve(State* s, ReconstructionReport* report, int stage, int max_iterations) {
  LeastSquaresProblem problem;
  const bool feet = stage > 0;
  // Toe and heel angles enter only where the input has the point; a foot
  // point the input lacks keeps its block out of the problem.
  const Build b{&problem, s, stage, feet, /*stiff=*/stage > 0 ? 1.0 : 0.3, feet && in_.toe, feet && in_.heel};
  report->observations = AddObservations(b);
  AddSmoothness(b);
  AddFootToShank(b);
  AddStanceSlip(b);
  AddGaitCycle(b);
  AddThighSum(b);
  if (stage > 0) AddKneeRange(b);
  AddLegPlanePriors(b);
  const bool belt = AddBeltPrior(b);
  AddSplayPrior(b);
  AddThighRatioPrior(b);
  AddStanceWidth(b);
  AddTravelHeading(b);
  AddPelvisPriors(b);
  const bool floor = AddFloor(b);
  FixWhatIsKnown(b, floor, belt);
  SetOrder(b);
  LeastSquaresProblem::Options so;
  so.minimiser = o_.ceres_minimiser ? LeastSquaresProblem::Minimiser::kCeres : LeastSquaresProblem::Minimiser::kOwn;
  // Dogleg; Levenberg-Marquardt's damping only for the stage-0 facings of a
  // head-on walk, where the Gauss-Newton step is near singular
  // (docs/benchmarks.md, "Solver decisions": step).
  so.step = stage == 0 && alt_ ? LeastSquaresProblem::Step::kLevenbergMarquardt : LeastSquaresProblem::Step::kDogleg;
  // The full-rate pass after a coarse one links frames only to their
  // neighbours (its gait-cycle prior pulls towards the coarse legs): time
  // order keeps its factor banded, with wider supernodes than minimum degree
  // gives (docs/benchmarks.md, "The full-rate pass in time order").
  so.ordering = o_.factor_in_time_order || cycle_toward_state_ ? LeastSquaresProblem::Ordering::kKeys
                                                               : LeastSquaresProblem::Ordering::kMinimumDegree;
  so.max_iterations = max_iterations > 0 ? max_iterations : o_.max_iterations;
  so.threads = eval_threads_;  // Bytes never depend on them.
  so.reuse_analyses = in_.segment_of_many;
  // Relative change of the cost: 1e-3 for a stage-0 solve that compares no
  // facings (stage 1 refines all it found), 1e-4 for a coarse solve and the
  // full-rate pass that starts at its optimum, else 1e-5 (docs/benchmarks.md,
  // "Solver decisions": stopping).
  so.function_tolerance = stage == 0 && !alt_ ? 1e-3 : cycle_toward_state_ || coarse_pass_ ? 1e-4 : 1e-5;
  // ... or when a full Gauss-Newton step, as good as its model said, gains
  // less than 1e-3 (stage 1 of a single pass) or 1e-2 (the full-rate pass,
  // which starts at the coarse optimum: its third step gained 0.04 % and
  // moved the joints 0.8 mm): what is left is a tail of ever smaller
  // steps. Not in a coarse pass, whose legs the full-rate one is pulled to
  // (docs/benchmarks.md, "Stopping at a Newton step").
  so.newton_tolerance = stage == 0 || coarse_pass_ ? 0.0 : cycle_toward_state_ ? 1e-2 : 1e-3;
  so.parameter_tolerance = 1e-7;
  const LeastSquaresProblem::Summary summary = problem.Solve(so);
  using Termination = LeastSquaresProblem::Summary::Termination;
  report->termination = summary.termination == Termination::kConvergence ? ReconstructionReport::Termination::kConverged
                        : summary.termination == Termination::kNoConvergence ? ReconstructionReport::Termination::kNoConvergence
                                                     : ReconstructionReport::Termination::kFailure;
  report->message = summary.message;
  report->final_cost = summary.final_cost;
  return summary.final_cost;
}

JointTrajectories3d RobustSolver::Output(const State& s, ReconstructionReport* report) const {
  JointTrajectories3d out;
  out.Resize(n_);
  out.quality.resize(n_);
  const Tracks2d& tr = *in_.tracks;
  for (int side = 0; side < 2; ++side) {
    if (!in_.legs[side]) continue;
    const LegJoints lj = LegOf(static_cast<Side>(side));
    for (Joint j : {lj.hip, lj.knee, lj.ankle}) out.has_joint[JointIndex(j)] = true;
    if (in_.toe) out.has_joint[JointIndex(lj.toe)] = true;
    if (in_.heel) out.has_joint[JointIndex(lj.heel)] = true;
  }
  out.has_joint[JointIndex(Joint::kMidHip)] = true;
  double sum2 = 0;
  size_t count = 0;
  const double outlier_px = std::max(5.0 * o_.noise_px, o_.robust_loss_px);
  for (int f = 0; f < n_; ++f) {
    out.frames[f] = tr.frames[f];
    out.times_s[f] = tr.times_s[f];
    const model::Blend w = At(s, f);
    const double* wa = s.win[win_.Index(f)].data();
    const double* wb = s.win[win_.Next(f)].data();
    out.at(f, Joint::kMidHip) = Eigen::Vector3d(s.mid[f][0], s.mid[f][1], s.mid[f][2]);
    double fsum2 = 0;
    int fcount = 0;
    for (int side = 0; side < 2; ++side) {
      if (!in_.legs[side]) continue;
      const LegJoints lj = LegOf(static_cast<Side>(side));
      const Frame<double> fr = model::LegFrame(s.mid[f].data(), wa, wb, w, s.glob.data(), side);
      const Eigen::Vector3d hip = model::Hip(s.mid[f].data(), fr, s.glob.data(), side);
      const Eigen::Vector3d knee = model::Knee(hip, fr, s.leg[side][f].data(), s.glob.data());
      const Eigen::Vector3d ankle = model::Ankle(knee, fr, s.leg[side][f].data(), s.glob.data());
      out.at(f, lj.hip) = hip;
      out.at(f, lj.knee) = knee;
      out.at(f, lj.ankle) = ankle;
      // With the floor known (extrinsics), a toe or heel the fit puts below it turns up about the ankle onto it,
      // keeping the foot's length and heading: a real tracker's toe point sits low (on the OpenPose sample the
      // toes were 5-9 cm under the floor with the ankles 6 cm above it). A one-sided floor prior on the toes in
      // the fit itself lifted the whole walker instead (ankles 13 cm up): not taken.
      const auto onto_floor = [&](Eigen::Vector3d p) {
        const double level = w.Mix(wa[model::kFloor], wb[model::kFloor]);
        if (!in_.world_from_extrinsics || p.y() >= level || ankle.y() <= level) return p;
        const Eigen::Vector3d d = p - ankle;
        Eigen::Vector2d across(d.x(), d.z());
        if (across.norm() < 1e-9) across = Eigen::Vector2d(fr.fwd.x(), fr.fwd.z());
        across.normalize();
        const double drop = ankle.y() - level;
        const double reach = std::sqrt(std::max(d.squaredNorm() - drop * drop, 0.0));
        return Eigen::Vector3d(ankle.x() + reach * across.x(), level, ankle.z() + reach * across.y());
      };
      if (in_.toe) {
        out.at(f, lj.toe) = onto_floor(ankle + model::FootDirection(fr, s.foot[side][0][f], s.glob.data(), side) *
                                                   s.glob[model::kToeLength]);
      }
      if (in_.heel) {
        out.at(f, lj.heel) = onto_floor(ankle + model::FootDirection(fr, s.foot[side][1][f], s.glob.data(), side) *
                                                    s.glob[model::kHeelLength]);
      }
    }
    for (int j = 0; j < kNumJoints; ++j) {
      if (!out.has_joint[j] || j == JointIndex(Joint::kMidHip)) continue;
      const Eigen::Vector2d& p = in_.pixels[f][j];
      if (!Has(p)) {
        out.quality[f].filled_mask |= 1u << j;
        ++report->filled;
        continue;
      }
      const Eigen::Vector3d c = cam_.R * out.positions[f][j] + cam_.t;
      const Eigen::Vector2d q(cam_.fx * c.x() / c.z() + cam_.cx, cam_.fy * c.y() / c.z() + cam_.cy);
      const double e2 = (q - p).squaredNorm();
      if (std::sqrt(e2) > outlier_px) {
        ++report->outliers;
        continue;
      }
      fsum2 += e2;
      ++fcount;
    }
    out.quality[f].reprojection_error_px = fcount ? std::sqrt(fsum2 / fcount) : kNaN;
    out.quality[f].plane_id = win_.Nearest(f);
    sum2 += fsum2;
    count += static_cast<size_t>(fcount);
  }
  report->rms_reprojection_error_px = count ? std::sqrt(sum2 / static_cast<double>(count)) : kNaN;
  report->thigh_m = s.glob[model::kScale] * s.glob[model::kThighRatio];
  report->shank_m = s.glob[model::kScale] * (1 - s.glob[model::kThighRatio]);
  report->pelvis_width_m = 2 * s.glob[model::kHalfWidth];
  report->floor_rise_m = known_lengths_ && in_.world_from_extrinsics ? FloorRise(s) : kNaN;
  report->windows = static_cast<size_t>(win_.count);
  return out;
}

StatusOr<JointTrajectories3d> RobustSolver::RunFromCoarse(const SegmentEnd& coarse, int k, ReconstructionReport* report,
                                                          int threads) {
  eval_threads_ = threads;
  const State& c = coarse.state;
  const int nc = static_cast<int>(c.mid.size());
  const int coarse_windows = static_cast<int>(c.win.size());
  State& s = state_;
  s = State();
  s.glob = c.glob;
  leg_ = coarse.leg;
  s.period = c.period * k;
  s.thigh_sum_rad = c.thigh_sum_rad;
  for (int q = 0; q < 2; ++q) {
    s.foot_to_shank_rad[q] = c.foot_to_shank_rad[q];
    s.foot_to_shank_assumed[q] = c.foot_to_shank_assumed[q];
  }
  // Frame f lies between coarse frames f / k and the next.
  auto lerp = [](double a, double b, double w) { return a + w * std::remainder(b - a, 2 * M_PI); };
  s.mid.resize(n_);
  for (int side = 0; side < 2; ++side) {
    s.leg[side].resize(n_);
    s.foot[side][0].resize(n_);
    s.foot[side][1].resize(n_);
    s.stance[side].assign(n_, 0);
  }
  for (int f = 0; f < n_; ++f) {
    const int a = std::min(f / k, nc - 1), b = std::min(a + 1, nc - 1);
    const double w = a == b ? 0.0 : static_cast<double>(f - a * k) / k;
    for (int i = 0; i < kM; ++i) s.mid[f][i] = (1 - w) * c.mid[a][i] + w * c.mid[b][i];
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < 2; ++i) s.leg[side][f][i] = lerp(c.leg[side][a][i], c.leg[side][b][i], w);
      for (int q = 0; q < 2; ++q) s.foot[side][q][f] = lerp(c.foot[side][q][a], c.foot[side][q][b], w);
      if (!c.stance[side].empty()) s.stance[side][f] = c.stance[side][w < 0.5 ? a : b];
    }
  }
  // Windows at the same times: the coarse ones interpolated.
  s.win.resize(win_.count);
  for (int kf = 0; kf < win_.count; ++kf) {
    const double at = static_cast<double>(kf * win_.step) / (k * coarse.win_step);
    const int a = std::min(static_cast<int>(at), coarse_windows - 1), b = std::min(a + 1, coarse_windows - 1);
    const double w = a == b ? 0.0 : std::min(1.0, at - a);
    for (int i = 0; i < kW; ++i) s.win[kf][i] = (1 - w) * c.win[a][i] + w * c.win[b][i];
  }
  FindSway(&s);
  UseSharedLengths(&s);  // A probe's coarse pass found its own (SolveRobust).
  cycle_toward_state_ = true;
  BuildAndSolve(&state_, report, 1);
  if (report->termination == ReconstructionReport::Termination::kFailure) {
    return FailedPrecondition("the solver failed: " + report->message);
  }
  return Output(state_, report);
}

void RobustSolver::UseSharedLengths(State* s) {
  if (floor_scale_ && in_.shared_scale > 0) {
    const double r = in_.shared_scale / s->glob[model::kScale];
    for (auto& m : s->mid) {
      for (int i = 0; i < 3; ++i) m[i] = centre_[i] + r * (m[i] - centre_[i]);
    }
    for (int g : {model::kHalfWidth, model::kToeLength, model::kHeelLength, model::kAnkleHeight, model::kBeltX,
                  model::kBeltZ, model::kToeFloor}) {
      s->glob[g] *= r;
    }
    for (auto& w : s->win) w[model::kFloor] *= r;
    s->glob[model::kScale] = leg_ = in_.shared_scale;
  }
  if (in_.shared_thigh_ratio > 0) s->glob[model::kThighRatio] = in_.shared_thigh_ratio;
}

StatusOr<JointTrajectories3d> RobustSolver::RunFrom(const SegmentEnd& end, ReconstructionReport* report, int threads) {
  eval_threads_ = threads;
  state_ = end.state;
  leg_ = end.leg;
  cycle_toward_state_ = end.cycle_toward_state;
  UseSharedLengths(&state_);
  BuildAndSolve(&state_, report, 1);
  if (report->termination == ReconstructionReport::Termination::kFailure) {
    return FailedPrecondition("the solver failed: " + report->message);
  }
  return Output(state_, report);
}

void RobustSolver::SolveFromStart(ReconstructionReport* report, int threads) {
  // Two facings are solved side by side, each evaluating on its own thread.
  eval_threads_ = alt_ ? 1 : threads;
  if (alt_ || in_.toe || in_.heel || o_.stance_slip_m_s > 0 || o_.cycle_sigma_deg > 0 || o_.thigh_sum_sigma_deg > 0 ||
      o_.foot_angle_sigma_deg > 0) {
    // Two facings (hips and knees disagree) are compared after
    // kFacingIterations each, and the better one solved on: Levenberg-
    // Marquardt's iterations to its limit (60) chose the same facing on the
    // bench's 48 cases, at four times the cost on a loop.
    ReconstructionReport r = *report;
    double alt_cost = 0.0;
    std::thread alt_thread;
    if (alt_ && threads > 1) {
      alt_thread = std::thread([&] { alt_cost = BuildAndSolve(&*alt_, &r, 0, kFacingIterations); });
    }
    const double cost = BuildAndSolve(&state_, report, 0, alt_ ? kFacingIterations : 0);
    if (alt_) {
      if (alt_thread.joinable()) {
        alt_thread.join();
      } else {
        alt_cost = BuildAndSolve(&*alt_, &r, 0, kFacingIterations);
      }
      if (alt_cost < cost) {
        state_ = std::move(*alt_);
        *report = r;
      }
      alt_.reset();
      eval_threads_ = threads;
      BuildAndSolve(&state_, report, 0);
    }
    UnbendKnees(&state_);
    FindPeriod(&state_);
    CycleKnees(&state_);
    FindThighSum(&state_);
    InitialiseFeet(&state_);
    FindStance(&state_);
    FindSway(&state_);
  }
  BuildAndSolve(&state_, report, 1);
}

StatusOr<JointTrajectories3d> RobustSolver::Run(ReconstructionReport* report, int threads) {
  Initialise();
  SolveFromStart(report, threads);
  if (edge_leg_frames_ > 0 &&
      report->final_cost > kRetryCostPerObservation * static_cast<double>(report->observations)) {
    // Legs seen edge-on and a poor fit: the start from the planes' crossings
    // is solved too, and the lower final cost kept (docs/benchmarks.md,
    // "Legs seen edge-on").
    RobustSolver other(*this);
    other.edge_on_start_ = false;
    other.Initialise();
    ReconstructionReport other_report = *report;
    other.SolveFromStart(&other_report, threads);
    const bool failed = report->termination == ReconstructionReport::Termination::kFailure;
    const bool other_failed = other_report.termination == ReconstructionReport::Termination::kFailure;
    if (!other_failed && (failed || other_report.final_cost < report->final_cost)) {
      state_ = std::move(other.state_);
      *report = other_report;
    }
  }
  if (report->termination == ReconstructionReport::Termination::kFailure) {
    return FailedPrecondition("the solver failed: " + report->message);
  }
  return Output(state_, report);
}

}  // namespace

StatusOr<JointTrajectories3d> SolveRobustSegment(const SolverInput& in, const LegReconstructorOptions& options,
                                                 ReconstructionReport* report, int threads,
                                                 std::shared_ptr<SegmentEnd>* end, const SegmentEnd* from) {
  const auto keep_end = [end](const RobustSolver& solver) {
    if (end != nullptr) *end = std::make_shared<SegmentEnd>(solver.End());
  };
  if (from != nullptr) {
    RobustSolver solver(in, options);
    auto out = from->coarse_k > 0 ? solver.RunFromCoarse(*from, from->coarse_k, report, threads)
                                  : solver.RunFrom(*from, report, threads);
    keep_end(solver);
    return out;
  }
  // From 45 fps, every k-th frame (k = fps / 30 rounded: 22.5-37.5 fps) is
  // solved first, then the full rate from it: the factorisation's cost grows
  // with the frames in a gait cycle squared (the cycle links), and
  // consecutive frames at 45-120 fps add little that a second, banded pass
  // does not take in. At 45-50 fps two passes were also more accurate than one
  // (docs/benchmarks.md, "50 fps").
  const int n = static_cast<int>(in.tracks->num_frames());
  const int k = static_cast<int>(std::lround(in.fps / kCoarseFps));
  if (k < 2 || n < 16 * k) {
    RobustSolver solver(in, options);
    auto out = solver.Run(report, threads);
    keep_end(solver);
    return out;
  }
  Tracks2d coarse_tracks;
  coarse_tracks.has_joint = in.tracks->has_joint;
  SolverInput coarse_in = in;
  coarse_in.pixels.clear();
  for (int f = 0; f < n; f += k) {
    coarse_tracks.frames.push_back(in.tracks->frames[f]);
    coarse_tracks.times_s.push_back(in.tracks->times_s[f]);
    coarse_tracks.points.push_back(in.tracks->points[f]);
    coarse_in.pixels.push_back(in.pixels[f]);
  }
  coarse_in.tracks = &coarse_tracks;
  coarse_in.fps = in.fps / k;
  RobustSolver coarse(coarse_in, options, /*coarse_pass=*/true);
  if (end != nullptr) {
    // Kept to be solved again (a probe for the shared lengths): the coarse
    // pass finds them, and the full rate is solved once, with them
    // (docs/benchmarks.md, "Probes stop at their coarse pass").
    auto out = coarse.Run(report, threads);
    *end = std::make_shared<SegmentEnd>(coarse.End());
    (*end)->coarse_k = k;
    return out;
  }
  ReconstructionReport coarse_report = *report;
  GAITLIFT_RETURN_IF_ERROR(coarse.Run(&coarse_report, threads).status());
  RobustSolver fine(in, options);
  auto out = fine.RunFromCoarse(coarse.End(), k, report, threads);
  keep_end(fine);
  return out;
}

}  // namespace gaitlift::reconstruct
