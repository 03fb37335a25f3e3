// Side-by-side step timing of pdm::sim::World and the reference library RVO2 on the layouts of
// sim_layouts.h, alternating the two within one process so that both see the same machine load.
// Not part of the CMake build: bench/compare_rvo2.sh compiles it against an RVO2 build made from
// ../shared/reference/rvo2 (RVO2 itself never enters this repository).
//
//   sim_compare <grid|ring> <agents> <threads> [repetitions]
//
// Each repetition builds a fresh world for each library, runs 10 warm-up steps and times 100
// steps (preferred velocity = goal - p, normalised when longer than 1 m, the Circle example's
// rule, set before every step). It prints the median per-step time of each library and whether
// every position and velocity agreed bit for bit after the first repetition's 110 steps.
#include <omp.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "RVO.h"
#include "pdm/sim/world.h"
#include "sim_layouts.h"

namespace {

using pdm::bench::Layout;
using pdm::bench::Placement;

constexpr int kWarmupSteps = 10;
constexpr int kTimedSteps = 100;

struct Run {
  double ms_per_step = 0.0;
  std::vector<std::uint32_t> state_bits;  // x, y, vx, vy per agent after all steps
};

template <typename StepFn>
double time_steps(StepFn&& step) {
  for (int i = 0; i < kWarmupSteps; ++i)
    step();
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kTimedSteps; ++i)
    step();
  const std::chrono::duration<double, std::milli> elapsed =
      std::chrono::steady_clock::now() - start;
  return elapsed.count() / kTimedSteps;
}

void push_bits(std::vector<std::uint32_t>& bits, float x, float y, float vx, float vy) {
  for (const float v : {x, y, vx, vy})
    bits.push_back(std::bit_cast<std::uint32_t>(v));
}

Run run_pdm(const std::vector<Placement>& scene, int threads) {
  pdm::sim::World world(pdm::sim::WorldSettings{0.25F, threads});
  for (const Placement& p : scene)
    world.set_goal(world.add_agent(p.start, pdm::sim::AgentSettings{}), p.goal);
  Run run;
  run.ms_per_step = time_steps([&world] { world.step(); });
  for (std::uint32_t i = 0; i < world.agent_count(); ++i) {
    const pdm::sim::Vec2 p = world.position({i});
    const pdm::sim::Vec2 v = world.velocity({i});
    push_bits(run.state_bits, p.x, p.y, v.x, v.y);
  }
  return run;
}

Run run_rvo2(const std::vector<Placement>& scene, int threads) {
  omp_set_num_threads(threads);  // used only by an RVO2 built with OpenMP
  RVO::RVOSimulator sim;
  sim.setTimeStep(0.25F);
  sim.setAgentDefaults(15.0F, 10, 10.0F, 10.0F, 1.5F, 2.0F);
  std::vector<RVO::Vector2> goals;
  for (const Placement& p : scene) {
    sim.addAgent(RVO::Vector2(p.start.x, p.start.y));
    goals.emplace_back(p.goal.x, p.goal.y);
  }
  auto step = [&sim, &goals] {
    for (std::size_t i = 0; i < sim.getNumAgents(); ++i) {
      RVO::Vector2 goal_vector = goals[i] - sim.getAgentPosition(i);
      if (RVO::absSq(goal_vector) > 1.0F) goal_vector = RVO::normalize(goal_vector);
      sim.setAgentPrefVelocity(i, goal_vector);
    }
    sim.doStep();
  };
  Run run;
  run.ms_per_step = time_steps(step);
  for (std::size_t i = 0; i < sim.getNumAgents(); ++i) {
    const RVO::Vector2& p = sim.getAgentPosition(i);
    const RVO::Vector2& v = sim.getAgentVelocity(i);
    push_bits(run.state_bits, p.x(), p.y(), v.x(), v.y());
  }
  return run;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

[[noreturn]] void usage() {
  std::fprintf(stderr, "usage: sim_compare <grid|ring> <agents >= 1> <threads >= 1> [reps >= 1]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4 || argc > 5) usage();
  const std::string_view layout_arg = argv[1];
  if (layout_arg != "grid" && layout_arg != "ring") usage();
  const Layout layout = layout_arg == "grid" ? Layout::kGrid : Layout::kRing;
  const int agents = std::atoi(argv[2]);
  const int threads = std::atoi(argv[3]);
  const int reps = argc == 5 ? std::atoi(argv[4]) : 5;
  if (agents < 1 || threads < 1 || reps < 1) usage();

  const std::vector<Placement> scene = pdm::bench::placements(layout, agents);
  std::vector<double> pdm_ms;
  std::vector<double> rvo2_ms;
  bool identical = true;
  for (int r = 0; r < reps; ++r) {
    // Alternate which library goes first, so neither always runs on a warmer machine.
    Run ours;
    Run reference;
    if (r % 2 == 0) {
      ours = run_pdm(scene, threads);
      reference = run_rvo2(scene, threads);
    } else {
      reference = run_rvo2(scene, threads);
      ours = run_pdm(scene, threads);
    }
    if (r == 0) identical = ours.state_bits == reference.state_bits;
    pdm_ms.push_back(ours.ms_per_step);
    rvo2_ms.push_back(reference.ms_per_step);
  }
  const double ours = median(pdm_ms);
  const double reference = median(rvo2_ms);
  std::printf("%s %d %d pdm_ms %.4f rvo2_ms %.4f ratio %.3f bit_identical %s\n", layout_arg.data(),
              agents, threads, ours, reference, reference / ours, identical ? "yes" : "NO");
  return identical ? 0 : 1;
}
