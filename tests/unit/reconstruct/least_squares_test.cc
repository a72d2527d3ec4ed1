// The robust solver's own minimiser against Ceres's on small problems whose
// optimum is known or that Ceres solves as the reference: curve fitting
// with and without a robust loss, held entries and blocks, a time series
// in any variable order, and a variable no residual moves.
#include "least_squares.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace gaitlift::reconstruct {
namespace {

using Minimiser = LeastSquaresProblem::Minimiser;
using Step = LeastSquaresProblem::Step;

// The reference (Ceres Solver's) for this binary's tests (reference_minimiser.h).
const bool kCeresForLeastSquaresTests = [] {
  UseReferenceMinimiser(CeresMinimiser());
  return true;
}();

// y = exp(m x + c).
struct ExpResidual {
  double x, y;
  template <typename T>
  bool operator()(const T* m, const T* c, T* r) const {
    r[0] = y - exp(m[0] * x + c[0]);
    return true;
  }
};

struct Samples {
  std::vector<double> x, y;
};

Samples MakeSamples(int outliers) {
  Samples s;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (int i = 0; i < 60; ++i) {
    const double x = i / 12.0;
    s.x.push_back(x);
    s.y.push_back(std::exp(0.3 * x + 0.1) + noise(rng) + (i % 12 == 5 && outliers-- > 0 ? 3.0 : 0.0));
  }
  return s;
}

struct Fit {
  double m = 0, c = 0;
  LeastSquaresProblem::Summary summary;
};

Fit FitExp(const Samples& s, Minimiser minimiser, Step step, double cauchy = 0, double newton_tolerance = 0,
           bool loss_curvature = true, int max_iterations = 50) {
  Fit fit;
  LeastSquaresProblem p;
  const ceres::LossFunction* loss = cauchy > 0 ? p.AddLoss(std::make_unique<ceres::CauchyLoss>(cauchy)) : nullptr;
  for (size_t i = 0; i < s.x.size(); ++i) {
    p.AddResidualBlock(new ceres::AutoDiffCostFunction<ExpResidual, 1, 1, 1>(new ExpResidual{s.x[i], s.y[i]}), loss,
                       &fit.m, &fit.c);
  }
  LeastSquaresProblem::Options o;
  o.minimiser = minimiser;
  o.step = step;
  o.function_tolerance = 1e-12;
  o.parameter_tolerance = 1e-12;
  o.newton_tolerance = newton_tolerance;
  o.loss_curvature = loss_curvature;
  o.max_iterations = max_iterations;
  fit.summary = p.Solve(o);
  return fit;
}

TEST(LeastSquares, FitsACurveToTheSameOptimumAsCeres) {
  const Samples s = MakeSamples(0);
  for (Step step : {Step::kDogleg, Step::kLevenbergMarquardt}) {
    const Fit ref = FitExp(s, Minimiser::kCeres, step);
    const Fit own = FitExp(s, Minimiser::kOwn, step);
    EXPECT_EQ(own.summary.termination, LeastSquaresProblem::Summary::Termination::kConvergence) << own.summary.message;
    EXPECT_NEAR(own.m, ref.m, 1e-7);
    EXPECT_NEAR(own.c, ref.c, 1e-7);
    EXPECT_NEAR(own.summary.final_cost, ref.summary.final_cost, 1e-10 * ref.summary.final_cost);
    EXPECT_NEAR(own.m, 0.3, 0.02);  // And near the truth.
    EXPECT_NEAR(own.c, 0.1, 0.05);
    EXPECT_NEAR(own.summary.initial_cost, ref.summary.initial_cost, 1e-9 * ref.summary.initial_cost);
  }
}

// A full Gauss-Newton step as good as its model said, gaining less than the
// Newton tolerance, ends the solve: sooner than the cost's relative change
// alone, at a cost within that fraction of the optimum's.
TEST(LeastSquares, TheNewtonToleranceStopsAtAWellModelledStepNearTheOptimum) {
  const Samples s = MakeSamples(0);
  const Fit full = FitExp(s, Minimiser::kOwn, Step::kDogleg);
  for (double tolerance : {1e-2, 1e-3}) {
    const Fit early = FitExp(s, Minimiser::kOwn, Step::kDogleg, 0, tolerance);
    EXPECT_EQ(early.summary.termination, LeastSquaresProblem::Summary::Termination::kConvergence);
    EXPECT_NE(early.summary.message.find("Newton tolerance"), std::string::npos) << early.summary.message;
    EXPECT_LT(early.summary.iterations, full.summary.iterations);
    EXPECT_GE(early.summary.final_cost, full.summary.final_cost);
    EXPECT_LT(early.summary.final_cost, (1.0 + tolerance) * full.summary.final_cost);
  }
  // Levenberg-Marquardt's steps are damped, never the full step: not used there.
  const Fit lm = FitExp(s, Minimiser::kOwn, Step::kLevenbergMarquardt, 0, 1e-2);
  EXPECT_EQ(lm.summary.message.find("Newton tolerance"), std::string::npos) << lm.summary.message;
}

TEST(LeastSquares, ARobustLossGivesCeresOptimumAndResistsOutliers) {
  const Samples s = MakeSamples(4);
  const Fit plain = FitExp(s, Minimiser::kOwn, Step::kDogleg);
  for (Step step : {Step::kDogleg, Step::kLevenbergMarquardt}) {
    const Fit ref = FitExp(s, Minimiser::kCeres, step, 0.1);
    const Fit own = FitExp(s, Minimiser::kOwn, step, 0.1);
    EXPECT_NEAR(own.m, ref.m, 1e-6);
    EXPECT_NEAR(own.c, ref.c, 1e-6);
    EXPECT_NEAR(own.summary.final_cost, ref.summary.final_cost, 1e-9 * ref.summary.final_cost);
    EXPECT_LT(std::abs(own.m - 0.3), 0.5 * std::abs(plain.m - 0.3));  // The loss does its job.
  }
}

// Most residuals past the Cauchy scale: J'J without the loss's negative
// curvature makes every Gauss-Newton step too short (gain ratios over 1)
// and the convergence linear (Ceres's, which leaves it out, and the own
// minimiser's without it take over 50 iterations). Taken in, the same
// optimum in half as many.
TEST(LeastSquares, TheLossesCurvatureTakenInShortensTheTailToTheSameOptimum) {
  const Samples s = MakeSamples(4);
  constexpr double kCauchy = 0.02;  // The noise is 0.05.
  const Fit ref = FitExp(s, Minimiser::kCeres, Step::kDogleg, kCauchy, 0, false, /*max_iterations=*/1000);
  const Fit plain = FitExp(s, Minimiser::kOwn, Step::kDogleg, kCauchy, 0, /*loss_curvature=*/false, 1000);
  const Fit curved = FitExp(s, Minimiser::kOwn, Step::kDogleg, kCauchy, 0, /*loss_curvature=*/true);
  EXPECT_EQ(curved.summary.termination, LeastSquaresProblem::Summary::Termination::kConvergence)
      << curved.summary.message;
  EXPECT_NEAR(curved.m, ref.m, 1e-6);
  EXPECT_NEAR(curved.c, ref.c, 1e-6);
  EXPECT_NEAR(curved.summary.final_cost, ref.summary.final_cost, 1e-9 * ref.summary.final_cost);
  EXPECT_NEAR(plain.summary.final_cost, ref.summary.final_cost, 1e-9 * ref.summary.final_cost);
  EXPECT_LE(2 * curved.summary.iterations, plain.summary.iterations)
      << curved.summary.message << " against " << plain.summary.message;
  // Without a loss it changes nothing.
  const Fit a = FitExp(s, Minimiser::kOwn, Step::kDogleg, 0, 0, false);
  const Fit b = FitExp(s, Minimiser::kOwn, Step::kDogleg, 0, 0, true);
  EXPECT_EQ(a.m, b.m);
  EXPECT_EQ(a.summary.iterations, b.summary.iterations);
}

// A point in 3D pulled to a target by a residual over all three entries
// and a second block: entry 1 held, a constant block left alone.
struct Pull {
  double target[3];
  template <typename T>
  bool operator()(const T* p, const T* q, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = p[i] + q[0] - target[i];
    return true;
  }
};

TEST(LeastSquares, TheReferenceMinimiserNotInstalledFailsSayingSo) {
  ASSERT_TRUE(kCeresForLeastSquaresTests && HasReferenceMinimiser());
  UseReferenceMinimiser(nullptr);
  const Samples s = MakeSamples(0);
  const Fit none = FitExp(s, Minimiser::kCeres, Step::kDogleg);
  UseReferenceMinimiser(CeresMinimiser());
  EXPECT_EQ(none.summary.termination, LeastSquaresProblem::Summary::Termination::kFailure);
  EXPECT_NE(none.summary.message.find("not installed"), std::string::npos) << none.summary.message;
  const Fit ref = FitExp(s, Minimiser::kCeres, Step::kDogleg);
  EXPECT_EQ(ref.summary.termination, LeastSquaresProblem::Summary::Termination::kConvergence) << ref.summary.message;
}

TEST(LeastSquares, HeldEntriesAndConstantBlocksStayPut) {
  for (Minimiser minimiser : {Minimiser::kOwn, Minimiser::kCeres}) {
    double p[3] = {0, 5, 0}, q[1] = {1}, p2[3] = {0, 0, 0}, q2[1] = {2};
    LeastSquaresProblem prob;
    prob.AddResidualBlock(new ceres::AutoDiffCostFunction<Pull, 3, 3, 1>(new Pull{{1, 2, 3}}), nullptr, p, q);
    prob.AddResidualBlock(new ceres::AutoDiffCostFunction<Pull, 3, 3, 1>(new Pull{{4, 4, 4}}), nullptr, p2, q2);
    prob.SetFixedEntries(p, {1});
    prob.SetParameterBlockConstant(q2);
    EXPECT_TRUE(prob.HasParameterBlock(q2));
    EXPECT_FALSE(prob.HasParameterBlock(&p[1]));
    LeastSquaresProblem::Options o;
    o.minimiser = minimiser;
    const auto sum = prob.Solve(o);
    EXPECT_EQ(sum.termination, LeastSquaresProblem::Summary::Termination::kConvergence) << sum.message;
    EXPECT_EQ(p[1], 5.0);
    EXPECT_EQ(q2[0], 2.0);
    // p0 + q = 1, p2 + q = 3 (p1 = 5 held: residual 5 + q - 2), so
    // minimise (p0+q-1)^2 + (q+3)^2 + (p2+q-3)^2 over p0, p2, q: q = -3.
    EXPECT_NEAR(q[0], -3.0, 1e-6);
    EXPECT_NEAR(p[0], 4.0, 1e-6);
    EXPECT_NEAR(p[2], 6.0, 1e-6);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p2[i], 2.0, 1e-6);
  }
}

// Smoothing a noisy 2D track: data terms and second differences, a banded
// J'J. The optimum does not depend on the variable order.
struct Data {
  double z[2];
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = (x[0] - z[0]) * 10.0;
    r[1] = (sin(x[1]) - sin(z[1])) * 10.0;  // Mildly nonlinear.
    return true;
  }
};
struct Smooth {
  template <typename T>
  bool operator()(const T* a, const T* b, const T* c, T* r) const {
    for (int i = 0; i < 2; ++i) r[i] = (a[i] - 2.0 * b[i] + c[i]) * 30.0;
    return true;
  }
};

// A common offset of every sample (a block all residuals share, as the
// robust solver's globals are).
struct OffsetData {
  double z[2];
  template <typename T>
  bool operator()(const T* x, const T* offset, T* r) const {
    for (int i = 0; i < 2; ++i) r[i] = x[i] + offset[i] - z[i];
    return true;
  }
};

std::vector<std::array<double, 2>> SmoothTrack(
    Minimiser minimiser, int order, int threads = 1, std::array<double, 2>* offset = nullptr, int n = 200,
    LeastSquaresProblem::Ordering ordering = LeastSquaresProblem::Ordering::kKeys, std::string* message = nullptr) {
  std::vector<std::array<double, 2>> x(n, {0.0, 0.0});
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  LeastSquaresProblem p;
  for (int t = 0; t < n; ++t) {
    const double z[2] = {std::cos(t * 0.05) + noise(rng), 0.5 * std::sin(t * 0.03) + noise(rng)};
    if (offset != nullptr) {
      p.AddResidualBlock(new ceres::AutoDiffCostFunction<OffsetData, 2, 2, 2>(new OffsetData{{z[0], z[1]}}), nullptr,
                         x[t].data(), offset->data());
    } else {
      p.AddResidualBlock(new ceres::AutoDiffCostFunction<Data, 2, 2>(new Data{{z[0], z[1]}}), nullptr, x[t].data());
    }
  }
  if (offset != nullptr) {  // The offset's mean over the track is held near zero.
    p.AddResidualBlock(new ceres::AutoDiffCostFunction<Data, 2, 2>(new Data{{0.0, 0.0}}), nullptr, offset->data());
  }
  for (int t = 1; t + 1 < n; ++t) {
    p.AddResidualBlock(new ceres::AutoDiffCostFunction<Smooth, 2, 2, 2, 2>(new Smooth), nullptr, x[t - 1].data(),
                       x[t].data(), x[t + 1].data());
  }
  for (int t = 0; t < n; ++t) {
    if (order == 1) p.SetOrderingKey(x[t].data(), t);
    if (order == 2) p.SetOrderingKey(x[t].data(), -t);
    if (order == 3) p.SetOrderingKey(x[t].data(), (t * 37) % n);  // Scattered: more fill, same answer.
  }
  LeastSquaresProblem::Options o;
  o.minimiser = minimiser;
  o.function_tolerance = 1e-12;
  o.parameter_tolerance = 1e-12;
  o.threads = threads;
  o.ordering = ordering;
  const LeastSquaresProblem::Summary summary = p.Solve(o);
  EXPECT_EQ(summary.termination, LeastSquaresProblem::Summary::Termination::kConvergence);
  if (message != nullptr) *message = summary.message;
  return x;
}

long long FactorEntries(const std::string& message) {
  const size_t at = message.find("factor ");
  return at == std::string::npos ? -1 : std::stoll(message.substr(at + 7));
}

// Two threads evaluate the two parts of the residuals, whose sums meet in
// the same order for any count: the same bytes as one thread, with blocks
// that both parts share (the track's middle, the common offset).
TEST(LeastSquares, TwoThreadsGiveTheSameBytesAsOne) {
  for (int order : {0, 1, 3}) {
    std::array<double, 2> offset1{0.2, -0.1}, offset2 = offset1;
    const auto one = SmoothTrack(Minimiser::kOwn, order, 1, &offset1);
    const auto two = SmoothTrack(Minimiser::kOwn, order, 2, &offset2);
    EXPECT_EQ(offset1, offset2) << "order " << order;
    for (size_t t = 0; t < one.size(); ++t) EXPECT_EQ(one[t], two[t]) << "order " << order << " t " << t;
    // And the optimum is Ceres's.
    std::array<double, 2> offset_ref{0.2, -0.1};
    const auto ref = SmoothTrack(Minimiser::kCeres, order, 1, &offset_ref);
    EXPECT_NEAR(offset1[0], offset_ref[0], 1e-6);
    EXPECT_NEAR(one[100][1], ref[100][1], 1e-6);
  }
}

// A track of `n` noisy samples (from `seed`) smoothed; the solve's summary.
LeastSquaresProblem::Summary SmoothTrackSummary(int seed, int n, int threads, LeastSquaresProblem::Ordering ordering,
                                                std::vector<std::array<double, 2>>* x, bool reuse = true) {
  x->assign(n, {0.0, 0.0});
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.1);
  LeastSquaresProblem p;
  for (int t = 0; t < n; ++t) {
    const double z[2] = {std::cos(t * 0.05) + noise(rng), 0.5 * std::sin(t * 0.03) + noise(rng)};
    p.AddResidualBlock(new ceres::AutoDiffCostFunction<Data, 2, 2>(new Data{{z[0], z[1]}}), nullptr, (*x)[t].data());
  }
  for (int t = 1; t + 1 < n; ++t) {
    p.AddResidualBlock(new ceres::AutoDiffCostFunction<Smooth, 2, 2, 2, 2>(new Smooth), nullptr, (*x)[t - 1].data(),
                       (*x)[t].data(), (*x)[t + 1].data());
  }
  for (int t = 0; t < n; ++t) p.SetOrderingKey((*x)[t].data(), 1000.0 * seed + t);  // Other keys, the same order.
  LeastSquaresProblem::Options o;
  o.function_tolerance = 1e-12;
  o.parameter_tolerance = 1e-12;
  o.threads = threads;
  o.ordering = ordering;
  o.reuse_analyses = reuse;
  return p.Solve(o);
}

// Asked to (reuse_analyses), the minimiser keeps, per thread, the analysis
// of the last problems it solved; one of the same structure (other values,
// other keys in the same order) reuses it, and gives the bytes a solve on a
// fresh thread does. In two parts (2,000 frames) and one (200), in time
// order and minimum degree.
TEST(LeastSquares, AProblemOfAStructureSolvedBeforeReusesItsAnalysisForTheSameBytes) {
  for (const int n : {2000, 200}) {
    for (const auto ordering : {LeastSquaresProblem::Ordering::kKeys, LeastSquaresProblem::Ordering::kMinimumDegree}) {
      for (const int threads : {1, 2}) {
        SCOPED_TRACE(::testing::Message()
                     << n << " frames, ordering " << static_cast<int>(ordering) << ", " << threads << " threads");
        std::vector<std::array<double, 2>> fresh, first, again, other;
        LeastSquaresProblem::Summary fresh_summary, first_summary, again_summary, other_summary;
        std::thread([&] { fresh_summary = SmoothTrackSummary(6, n, threads, ordering, &fresh); }).join();
        std::thread([&] {
          first_summary = SmoothTrackSummary(5, n, threads, ordering, &first);
          again_summary = SmoothTrackSummary(6, n, threads, ordering, &again);
          other_summary = SmoothTrackSummary(6, n + 1, threads, ordering, &other);  // Another structure.
        }).join();
        EXPECT_FALSE(fresh_summary.analysis_reused);
        EXPECT_FALSE(first_summary.analysis_reused);
        EXPECT_TRUE(again_summary.analysis_reused);
        EXPECT_FALSE(other_summary.analysis_reused);
        std::vector<std::array<double, 2>> unasked;
        EXPECT_FALSE(SmoothTrackSummary(6, n, threads, ordering, &unasked, /*reuse=*/false).analysis_reused);
        for (int t = 0; t < n; ++t) EXPECT_EQ(unasked[t], fresh[t]) << "t " << t;
        EXPECT_EQ(again_summary.termination, LeastSquaresProblem::Summary::Termination::kConvergence);
        EXPECT_EQ(again_summary.iterations, fresh_summary.iterations);
        EXPECT_EQ(again_summary.final_cost, fresh_summary.final_cost);
        for (int t = 0; t < n; ++t) EXPECT_EQ(again[t], fresh[t]) << "t " << t;
        EXPECT_NE(first[n / 2], again[n / 2]);  // The data differ.
      }
    }
  }
}

// A long keyed sequence is factorised in two parts, the earlier and later
// halves, and a separator (the frames at the middle and the block all share).
// In time order the second half is eliminated from its far end back: in
// forward order every one of its columns would reach the separator. Its
// factor then stores no more than minimum degree's, and solves alike.
TEST(LeastSquares, ALongSequenceInTimeOrderStaysBandedInTwoParts) {
  constexpr int kFrames = 2000;  // 4,002 variables: parted.
  std::string keys_message, amd_message;
  std::array<double, 2> keys_offset{0.2, -0.1}, amd_offset = keys_offset, two_offset = keys_offset;
  const auto keys =
      SmoothTrack(Minimiser::kOwn, 1, 1, &keys_offset, kFrames, LeastSquaresProblem::Ordering::kKeys, &keys_message);
  const auto amd = SmoothTrack(Minimiser::kOwn, 1, 1, &amd_offset, kFrames,
                               LeastSquaresProblem::Ordering::kMinimumDegree, &amd_message);
  const auto two = SmoothTrack(Minimiser::kOwn, 1, 2, &two_offset, kFrames, LeastSquaresProblem::Ordering::kKeys);
  const long long keys_entries = FactorEntries(keys_message), amd_entries = FactorEntries(amd_message);
  ASSERT_GT(amd_entries, 0) << amd_message;
  EXPECT_LE(keys_entries, amd_entries * 11 / 10) << keys_message << " / " << amd_message;
  EXPECT_NEAR(keys_offset[0], amd_offset[0], 1e-9);
  for (int t = 0; t < kFrames; t += 97) {
    EXPECT_NEAR(keys[t][0], amd[t][0], 1e-9) << t;
    EXPECT_EQ(keys[t], two[t]) << t;  // Two threads: the same bytes.
  }
}

TEST(LeastSquares, ATimeSeriesGivesCeresOptimumInAnyVariableOrder) {
  const auto ref = SmoothTrack(Minimiser::kCeres, 0);
  const auto first = SmoothTrack(Minimiser::kOwn, 0);
  for (int order : {0, 1, 2, 3}) {
    const auto own = SmoothTrack(Minimiser::kOwn, order);
    for (size_t t = 0; t < ref.size(); ++t) {
      for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(own[t][i], ref[t][i], 1e-6) << "order " << order << " t " << t;  // Within the tolerances.
        EXPECT_NEAR(own[t][i], first[t][i], 1e-9) << "order " << order << " t " << t;  // To rounding.
      }
    }
  }
}

// The residual does not depend on x[1]: J'J is singular there. The step
// leaves it where it is and the rest converges.
struct OnlyFirst {
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = x[0] * x[0] - 4.0;
    return true;
  }
};

// Misuse is reported by Solve, which then leaves the variables alone.
TEST(LeastSquares, MisuseFailsTheSolveWithItsReason) {
  double x[2] = {1.0, 7.0};
  LeastSquaresProblem p;
  p.AddResidualBlock(new ceres::AutoDiffCostFunction<OnlyFirst, 1, 2>(new OnlyFirst), nullptr, x);
  p.AddResidualBlock(new ceres::AutoDiffCostFunction<OnlyFirst, 1, 1>(new OnlyFirst), nullptr, x);
  const auto sum = p.Solve(LeastSquaresProblem::Options());
  EXPECT_EQ(sum.termination, LeastSquaresProblem::Summary::Termination::kFailure);
  EXPECT_NE(sum.message.find("registered with 2 entries is used again with 1"), std::string::npos) << sum.message;
  EXPECT_EQ(x[0], 1.0);

  std::vector<double> wide(33, 0.0);
  LeastSquaresProblem q;
  q.AddResidualBlock(new ceres::AutoDiffCostFunction<OnlyFirst, 1, 33>(new OnlyFirst), nullptr, wide.data());
  EXPECT_NE(q.Solve(LeastSquaresProblem::Options()).message.find("33 entries (at most 32)"), std::string::npos);
}

TEST(LeastSquares, AVariableNoResidualMovesStaysWhereItIs) {
  double x[2] = {1.0, 7.0};
  LeastSquaresProblem p;
  p.AddResidualBlock(new ceres::AutoDiffCostFunction<OnlyFirst, 1, 2>(new OnlyFirst), nullptr, x);
  LeastSquaresProblem::Options o;
  for (Step step : {Step::kDogleg, Step::kLevenbergMarquardt}) {
    x[0] = 1.0;
    o.step = step;
    const auto sum = p.Solve(o);
    EXPECT_EQ(sum.termination, LeastSquaresProblem::Summary::Termination::kConvergence) << sum.message;
    EXPECT_NEAR(x[0], 2.0, 1e-4);
    EXPECT_EQ(x[1], 7.0);
  }
}

}  // namespace
}  // namespace gaitlift::reconstruct
