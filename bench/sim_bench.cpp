// Time per World::step() on the two layouts of notes/orca-semantics.md §4: a dense jittered grid
// (4 m spacing, +-1 m jitter, goal = -start) and the sparse Circle ring scaled to keep 5.03 m
// spacing. Circle parameters throughout. Run with --benchmark_repetitions for medians.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "pdm/sim/world.h"

namespace {

using pdm::sim::AgentId;
using pdm::sim::AgentSettings;
using pdm::sim::Vec2;
using pdm::sim::World;
using pdm::sim::WorldSettings;

enum Layout : std::int64_t { kGrid = 0, kRing = 1 };

World make_grid(int n) {
  World world(WorldSettings{0.25F, 1});
  std::mt19937_64 rng(0x5eed);
  // Jitter from raw 64-bit draws: uniform in [-1, 1) m.
  auto jitter = [&rng] {
    return static_cast<float>(static_cast<double>(rng() >> 11) * 0x1.0p-52 - 1.0);
  };
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const float half = 0.5F * static_cast<float>(side - 1) * 4.0F;
  for (int i = 0; i < n; ++i) {
    const float x = static_cast<float>(i % side) * 4.0F - half + jitter();
    const float y = static_cast<float>(i / side) * 4.0F - half + jitter();
    world.set_goal(world.add_agent({x, y}, AgentSettings{}), {-x, -y});
  }
  return world;
}

World make_ring(int n) {
  World world(WorldSettings{0.25F, 1});
  constexpr float kTwoPi = 6.28318530717958647692F;
  const float radius = 200.0F * static_cast<float>(n) / 250.0F;
  for (int i = 0; i < n; ++i) {
    const float angle = static_cast<float>(i) * kTwoPi / static_cast<float>(n);
    const Vec2 p = radius * Vec2(std::cos(angle), std::sin(angle));
    world.set_goal(world.add_agent(p, AgentSettings{}), -p);
  }
  return world;
}

void BM_WorldStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const auto layout = static_cast<Layout>(state.range(2));
  World world = layout == kGrid ? make_grid(n) : make_ring(n);
  world.set_threads(threads);
  for (int i = 0; i < 10; ++i)
    world.step();  // warm-up: buffers sized, caches hot
  for (auto _ : state) {
    world.step();
    benchmark::ClobberMemory();
  }
  // Process-wide peak (it only grows): run one size alone with --benchmark_filter for its own.
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["agents"] = n;
  state.counters["peak_rss_MiB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  state.counters["agent_steps_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(layout == kGrid ? "grid" : "ring");
}

void world_step_args(benchmark::internal::Benchmark* b) {
  for (std::int64_t layout : {kGrid, kRing}) {
    for (std::int64_t n : {250, 1000, 5000, 20000}) {
      for (std::int64_t threads : {1, 2})
        b->Args({n, threads, layout});
    }
  }
}

BENCHMARK(BM_WorldStep)
    ->ArgNames({"agents", "threads", "layout"})
    ->Apply(world_step_args)
    ->Iterations(100)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
