// Benchmarks of the hot loops: the model step, the grid, one simulator tick.
#include <benchmark/benchmark.h>

#include "uvswarm/sim/grid.hpp"
#include "uvswarm/sim/simulator.hpp"
#include "uvswarm/swarm/model.hpp"
#include "uvswarm/world/random.hpp"

using uvswarm::geometry::Vec3;

static void BM_ModelStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  uvswarm::world::Rng rng(1, 0, 9);
  std::vector<uvswarm::swarm::Neighbor> nb(n);
  for (auto& x : nb) x = {Vec3(rng.uniform() * 8 - 4, rng.uniform() * 8 - 4, rng.uniform() - 0.5), Vec3(1, 0, 0)};
  std::vector<uvswarm::swarm::VirtualParticle> obs(5);
  for (auto& o : obs) o = {Vec3(rng.uniform() * 4, rng.uniform() * 4, 0), Vec3(0.1, 0, 0)};
  const auto p = uvswarm::swarm::ModelParams::tuned();
  for (auto _ : state) benchmark::DoNotOptimize(uvswarm::swarm::step(nb, obs, Vec3(10, 0, 0), true, p));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ModelStep)->Arg(2)->Arg(8)->Arg(30);

static void BM_GridBuildQuery(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  uvswarm::world::Rng rng(1, 0, 9);
  const double side = 3.0 * std::cbrt(n);
  std::vector<Vec3> p(n);
  for (auto& x : p) x = Vec3(rng.uniform() * side, rng.uniform() * side, rng.uniform() * side);
  uvswarm::sim::UniformGrid grid;
  for (auto _ : state) {
    grid.build(p, 8.0);
    long count = 0;
    for (const auto& q : p) grid.for_each_within(q, 8.0, [&](int) { ++count; });
    benchmark::DoNotOptimize(count);
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_GridBuildQuery)->Arg(100)->Arg(1000)->Arg(10000);

// One base tick of the whole simulator (sensing, onboard software, kinematic flight, contacts)
// for N UAVs in open space, ideal neighbors within 8 m, on the caller's thread.
static void BM_SimulatorTick(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string path = "/tmp/uvswarm_bench_tick.yaml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    const double r = 3.0 * std::cbrt(static_cast<double>(n));
    std::fprintf(f,
                 "name: bench\nduration: 1000\nswarm:\n  count: %d\n  start: {center: [0, 0, 20], radii: [%g, %g, %g], "
                 "min_spacing: 3.0}\n  goal: [200, 0, 20]\nperception:\n  neighbors: {model: ideal, range: 8.0}\n",
                 n, 2 * r, 2 * r, r);
    std::fclose(f);
  }
  const auto scenario = uvswarm::sim::load_scenario(path, {});
  uvswarm::sim::Simulator sim(scenario, 1);
  for (int k = 0; k < 50; ++k) sim.step();  // Warm-up.
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations() * n);  // agent-ticks
}
BENCHMARK(BM_SimulatorTick)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
