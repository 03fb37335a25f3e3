// Renderer and encoder throughput on a pass-through-like scene: 41 agents (1 highlighted crossing
// west to east, 20 + 20 crossing north-south) in a 20 x 20 m square, elevated 3/4 camera.
// Counters: fps = frames per second (median over repetitions with --benchmark_repetitions).
// BM_StimulusFrame also reports the estimated minutes for the full default set (4 scenarios x
// 13 videos x 20 s x 30 fps = 31,200 frames) in one process.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <thread>

#include "pdm/renderer/video.h"

namespace {

using namespace pdm;
using namespace pdm::renderer;

constexpr int kFrames = 600;  // 20 s at 30 fps
constexpr double kSetFrames = 4 * 13 * 600;

struct Crowd {
  RenderScene scene;
  sim::Trajectory trajectory;
};

Crowd make_crowd() {
  Crowd c;
  c.scene.camera.eye_m = {0.0F, -19.0F, 13.0F};
  c.scene.camera.target_m = {0.0F, 0.5F, 0.0F};
  c.scene.ground_min_m = {-14.0F, -14.0F};
  c.scene.ground_max_m = {14.0F, 14.0F};
  c.scene.walls = {{{-10.0F, -10.0F}, {10.0F, -10.0F}},
                   {{-10.0F, 10.0F}, {10.0F, 10.0F}},
                   {{-10.0F, -10.0F}, {-10.0F, 10.0F}}};
  c.scene.wall_height_m = 1.0F;
  c.trajectory.agent_count = 41;
  c.scene.agents.push_back({AgentRole::highlighted, 0, {}});
  for (int a = 1; a < 41; ++a)
    c.scene.agents.push_back({AgentRole::crowd, a, {}});
  for (int f = 0; f < kFrames; ++f) {
    const float t = static_cast<float>(f) / 30.0F;
    c.trajectory.times_s.push_back(f / 30.0);
    c.trajectory.positions.push_back({-9.0F + 1.0F * t, 0.3F * std::sin(t)});
    for (int a = 1; a < 41; ++a) {
      const bool south = a <= 20;
      const int k = south ? a - 1 : a - 21;
      const float x = -7.0F + 0.7F * static_cast<float>(k), dir = south ? 1.0F : -1.0F;
      const float y0 = south ? -9.0F + 0.37F * (k % 5) : 9.0F - 0.41F * (k % 4);
      c.trajectory.positions.push_back({x + 0.2F * std::sin(t + k), y0 + dir * 1.3F * t * 0.5F});
    }
    for (int a = 0; a < 41; ++a)
      c.trajectory.velocities.push_back({});
  }
  return c;
}

const Crowd& crowd() {
  static const Crowd c = make_crowd();
  return c;
}

const Character& character() {
  static const Character c = Character::load_default();
  return c;
}

void BM_RenderHalf(benchmark::State& state) {
  RenderSettings s;
  s.width = static_cast<int>(state.range(0));
  s.height = static_cast<int>(state.range(1));
  s.msaa_samples = static_cast<int>(state.range(2));
  const auto plan = plan_animation(crowd().scene, crowd().trajectory, character(), 30);
  Renderer renderer(s, character());
  renderer.set_full_redraw(state.range(3) != 0);
  Image image;
  std::size_t f = 0;
  for (auto _ : state) {
    renderer.render(crowd().scene, plan, f, image);
    f = (f + 1) % plan.frame_count();
    benchmark::DoNotOptimize(image.rgba.data());
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderHalf)
    ->ArgNames({"w", "h", "msaa", "full"})
    ->Args({960, 540, 4, 0})
    ->Args({960, 540, 4, 1})
    ->Args({960, 540, 1, 0})
    ->Args({960, 540, 1, 1})
    ->Args({1280, 720, 4, 0})
    ->Args({1280, 720, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// Encoding alone (swscale is not included: frames are already YUV): 1920x540 composites of
// real rendered halves, x264 veryfast CRF 20, one encoder thread.
void BM_Encode1920x540(benchmark::State& state) {
  RenderSettings s;
  sim::Trajectory short_traj = crowd().trajectory;
  short_traj.times_s.resize(60);
  constexpr std::size_t kFrames = 60, kAgents = 41;
  short_traj.positions.resize(kFrames * kAgents);
  short_traj.velocities.resize(kFrames * kAgents);
  const FrameSequence half = render_sequence(crowd().scene, short_traj, s, &character());
  std::vector<YuvFrame> composites(half.size());
  for (std::size_t i = 0; i < half.size(); ++i) {
    composites[i].resize(1920, 540);
    for (std::ptrdiff_t r = 0; r < 540; ++r) {
      for (std::ptrdiff_t side = 0; side < 2; ++side)
        std::copy_n(
            half.frames[(i + static_cast<std::size_t>(side) * 17) % half.size()].y() + r * 960, 960,
            composites[i].y() + r * 1920 + side * 960);
    }
    std::fill(composites[i].u(), composites[i].u() + std::ptrdiff_t{960} * 270 * 2, 128);
  }
  const auto path = std::filesystem::temp_directory_path() / "pdm_renderer_bench.mp4";
  std::size_t frames = 0;
  for (auto _ : state) {
    Mp4Writer writer(path, 1920, 540, s);
    for (const auto& c : composites)
      writer.write(c);
    writer.finish();
    frames += composites.size();
  }
  std::filesystem::remove(path);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Encode1920x540)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Iterations(3);

/// A 5 s question clip of the crowd with its rendered reference half, as a stimulus video job
/// gets it (the project's character, no progress output).
struct StimulusClip {
  RenderSettings settings;
  sim::Trajectory trajectory = crowd().trajectory;
  FrameSequence reference;
  StimulusOptions options;
};

StimulusClip five_second_clip() {
  StimulusClip clip;
  const std::size_t n = 150;
  clip.trajectory.times_s.resize(n);
  clip.trajectory.positions.resize(n * 41);
  clip.trajectory.velocities.resize(n * 41);
  clip.reference = render_sequence(crowd().scene, clip.trajectory, clip.settings, &character());
  clip.options.character = &character();
  clip.options.progress = false;
  return clip;
}

std::size_t render_clip(const StimulusClip& clip, const std::filesystem::path& path) {
  return render_stimulus(crowd().scene, clip.trajectory, clip.reference, clip.settings, path,
                         clip.options)
      .frame_count;
}

/// Counters of a stimulus bench that rendered `frames` in all: fps, and `set_minutes` = minutes
/// for the default set at this rate = (seconds per frame) x set frames / 60 (an inverted rate
/// counter reports elapsed / value).
void count_set_rate(benchmark::State& state, std::size_t frames, const char* set_minutes) {
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters[set_minutes] =
      benchmark::Counter(static_cast<double>(frames) * 60.0 / kSetFrames,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

/// A stimulus bench runs whole videos: wall-clock and process CPU, two iterations.
void whole_videos(benchmark::internal::Benchmark* bench) {
  bench->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(2);
}

// One question video's whole per-frame job: render the question half (MSAA 4x, 960x540),
// convert, copy the cached reference half, encode the 1920x540 composite.
void BM_StimulusFrame(benchmark::State& state) {
  const StimulusClip clip = five_second_clip();
  const auto path = std::filesystem::temp_directory_path() / "pdm_renderer_bench_stim.mp4";
  std::size_t frames = 0;
  for (auto _ : state)
    frames += render_clip(clip, path);
  std::filesystem::remove(path);
  count_set_rate(state, frames, "set_min_1proc");
}
BENCHMARK(BM_StimulusFrame)->Apply(whole_videos);

// The whole-set estimate as `pdm stimuli build --jobs 2` runs it: two question videos rendered
// and encoded at once (each with its own renderer and encoder thread), 5 s each per iteration.
// set_min = minutes for the 31,200-frame default set at this aggregate rate (the 4 reference
// halves, simulation and PNG-free bookkeeping are not included; they are about 4 % of frames).
void BM_StimulusSetTwoJobs(benchmark::State& state) {
  const StimulusClip clip = five_second_clip();
  const auto dir = std::filesystem::temp_directory_path();
  std::size_t frames = 0;
  for (auto _ : state) {
    std::size_t other = 0;
    std::thread job([&] { other = render_clip(clip, dir / "pdm_bench_job2.mp4"); });
    frames += render_clip(clip, dir / "pdm_bench_job1.mp4");
    job.join();
    frames += other;
  }
  std::filesystem::remove(dir / "pdm_bench_job1.mp4");
  std::filesystem::remove(dir / "pdm_bench_job2.mp4");
  count_set_rate(state, frames, "set_min");
}
BENCHMARK(BM_StimulusSetTwoJobs)->Apply(whole_videos);

}  // namespace

BENCHMARK_MAIN();
