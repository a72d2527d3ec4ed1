// Google Benchmark: reconstruction speed of both solvers on the project's own
// procedural walk (made from assets/demo/walk_procedural.bvh through synth).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include "gaitlift/core/heap.h"
#include "gaitlift/reconstruct/leg_reconstructor.h"
#include "gaitlift/reconstruct/reference_minimiser.h"
#include "gaitlift/synth/mocap_joints.h"
#include "gaitlift/synth/synth.h"
#include "test_config.h"

namespace gaitlift {
namespace {

struct Input {
  Tracks2d tracks;
  camera::CameraModel camera;
};

// The procedural walk on a treadmill (its forward progress taken out),
// three whole gait cycles (99 frames at 30 fps, period 1.1 s) repeated to
// `frames` frames, seen from the side at 5 m with 1 px noise.
const Input& Walk(size_t frames) {
  static std::map<size_t, Input> cache;
  auto it = cache.find(frames);
  if (it != cache.end()) return it->second;
  auto doc = io::bvh::ReadBvh(std::string(GAITLIFT_SOURCE_DIR) + "/assets/demo/walk_procedural.bvh");
  synth::MocapReport mr;
  JointTrajectories3d one = *synth::MocapToJoints(*doc, synth::MocapOptions(), &mr);
  JointTrajectories3d truth;
  truth.has_joint = one.has_joint;
  truth.Resize(frames);
  constexpr size_t kLap = 99;
  const double speed = (one.at(kLap, Joint::kMidHip) - one.at(0, Joint::kMidHip)).z() / kLap;
  for (size_t f = 0; f < frames; ++f) {
    const size_t k = f % kLap;
    truth.frames[f] = static_cast<long long>(f);
    truth.times_s[f] = static_cast<double>(f) / 30.0;
    for (int j = 0; j < kNumJoints; ++j) {
      truth.positions[f][j] = one.positions[k][j] - Eigen::Vector3d(0, 0, speed * static_cast<double>(k));
    }
  }
  Input in;
  synth::CameraPlacement place;
  in.camera = synth::PlaceCamera(camera::PaperCamera(), truth, place);
  synth::SynthOptions so;
  so.noise_px = 1.0;
  so.keep_offscreen = true;
  synth::SynthReport sr;
  in.tracks = *synth::SynthesiseTracks(truth, in.camera, so, &sr);
  return cache.emplace(frames, std::move(in)).first->second;
}

void BM_Robust(benchmark::State& state) {
  const Input& in = Walk(static_cast<size_t>(state.range(0)));
  reconstruct::LegReconstructorOptions o;
  o.thigh_m = 0.44;
  o.shank_m = 0.42;
  o.num_threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    reconstruct::ReconstructionReport r;
    benchmark::DoNotOptimize(reconstruct::ReconstructLegs(in.tracks, in.camera, o, &r));
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
}
// Wall time: with two threads the main thread's CPU time would count half the work (one segment's solve
// uses both: least_squares.h; 300 frames on 2026-12-18, 98 -> 60 ms).
BENCHMARK(BM_Robust)->Args({300, 1})->Args({300, 2})->Args({1000, 1})->Args({1000, 2})->UseRealTime()->Unit(
    benchmark::kMillisecond);

// The same solve with Ceres's minimiser (--minimiser ceres), the reference.
void BM_RobustCeresMinimiser(benchmark::State& state) {
  const Input& in = Walk(static_cast<size_t>(state.range(0)));
  reconstruct::LegReconstructorOptions o;
  o.thigh_m = 0.44;
  o.shank_m = 0.42;
  o.ceres_minimiser = true;
  reconstruct::UseReferenceMinimiser(reconstruct::CeresMinimiser());
  for (auto _ : state) {
    reconstruct::ReconstructionReport r;
    benchmark::DoNotOptimize(reconstruct::ReconstructLegs(in.tracks, in.camera, o, &r));
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RobustCeresMinimiser)->Arg(300)->Unit(benchmark::kMillisecond);

void BM_Ga(benchmark::State& state) {
  const Input& in = Walk(static_cast<size_t>(state.range(0)));
  reconstruct::LegReconstructorOptions o;
  o.thigh_m = 0.44;
  o.shank_m = 0.42;
  o.solver = reconstruct::SolverKind::kGa;
  for (auto _ : state) {
    reconstruct::ReconstructionReport r;
    benchmark::DoNotOptimize(reconstruct::ReconstructLegs(in.tracks, in.camera, o, &r));
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Ga)->Arg(300)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace gaitlift

// The heap as gaitlift's main() sets it (src/cli/main.cc), so that the
// figures are those of the command line.
int main(int argc, char** argv) {
  gaitlift::ConfigureHeapForSolver();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
