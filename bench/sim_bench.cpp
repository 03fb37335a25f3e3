// Time per World::step() on the two layouts of sim_layouts.h (dense jittered grid, sparse
// Circle ring), Circle parameters throughout; median of 5 repetitions of 100 steps after 10
// warm-up steps. bench/compare_rvo2.sh times the same layouts next to RVO2.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdint>
#include <string>

#include "pdm/sim/world.h"
#include "sim_layouts.h"

namespace {

using pdm::sim::AgentSettings;
using pdm::sim::World;
using pdm::sim::WorldSettings;

using pdm::bench::Layout;

World make_world(Layout layout, int n) {
  World world(WorldSettings{0.25F, 1});
  for (const pdm::bench::Placement& p : pdm::bench::placements(layout, n))
    world.set_goal(world.add_agent(p.start, AgentSettings{}), p.goal);
  return world;
}

void BM_WorldStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const auto layout = static_cast<Layout>(state.range(2));
  World world = make_world(layout, n);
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
  state.SetLabel(std::string(pdm::bench::layout_name(layout)));
}

void world_step_args(benchmark::internal::Benchmark* b) {
  for (const Layout layout : {Layout::kGrid, Layout::kRing}) {
    for (std::int64_t n : {250, 1000, 5000, 20000}) {
      for (std::int64_t threads : {1, 2})
        b->Args({n, threads, static_cast<std::int64_t>(layout)});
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
