// Identification cost per annotated frame (issue 14's budget: a 200-pedestrian scene at most
// 30 ms per frame for the motion model on 2 threads and 30 us for dominance). Each benchmark runs
// the whole estimator over a scene, at 1 and 2 threads, and reports the estimator's own per-frame
// averages and ORCA evaluations per frame as counters; run with --benchmark_repetitions=3 and
// read the medians.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "pdm/identify/estimator.h"
#include "pdm/identify/synthetic.h"
#include "pdm/identify/tracks.h"

namespace {

using namespace pdm::identify;

const SyntheticCrowd& crowd200() {
  static const SyntheticCrowd crowd = [] {
    SyntheticCrowdSettings s;
    s.agents = 200;
    s.side_m = 40;
    s.stagger_m = 20;
    s.duration_s = 24;
    return simulate_synthetic_crowd(s);
  }();
  return crowd;
}

void report(benchmark::State& state, const TrackSet& tracks, int threads) {
  EstimatorSettings settings;
  settings.threads = threads;
  const auto model = pdm::regression::paper_model();
  IdentifyTiming timing;
  for (auto _ : state) {
    const auto result = identify_tracks(tracks, model, settings);
    timing = result.timing;
    benchmark::DoNotOptimize(result.pedestrians.data());
  }
  state.counters["pedestrians"] = static_cast<double>(timing.pedestrians);
  state.counters["frames"] = static_cast<double>(timing.frames);
  state.counters["motion_ms_per_frame"] = timing.motion_model_s_per_frame * 1e3;
  state.counters["dominance_us_per_frame"] = timing.dominance_s_per_frame * 1e6;
  state.counters["orca_evals_per_frame"] =
      static_cast<double>(timing.orca_evaluations) / static_cast<double>(timing.frames);
}

void BM_Identify200Pedestrians(benchmark::State& state) {
  report(state, crowd200().tracks, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_Identify200Pedestrians)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_IdentifyEth(benchmark::State& state) {
  const std::filesystem::path path =
      std::filesystem::path(PDM_BENCH_SHARED_DIR) / "data/trajectories/eth/obsmat.txt";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("../shared/data/trajectories/eth/obsmat.txt not found");
    return;
  }
  static const TrackSet tracks = read_tracks(path, {});
  report(state, tracks, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_IdentifyEth)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
