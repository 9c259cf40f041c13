// Benchmarks of the 2D laser: the onboard extraction of one 1600-beam scan (the lidar issue's
// budget: <= 100 us) and the scanner model's cast of one scan, in a forest of trunks with two walls
// and in a walls-only layout. Every setup is seeded (identical inputs run to run).
#include <benchmark/benchmark.h>

#include <vector>

#include "uvswarm/lidar/extraction.hpp"
#include "uvswarm/lidar/scanner.hpp"
#include "uvswarm/world/random.hpp"
#include "uvswarm/world/world.hpp"

namespace {

namespace lidar = uvswarm::lidar;
namespace world = uvswarm::world;
using uvswarm::geometry::Vec2;
using uvswarm::geometry::Vec3;

world::World layout(bool forest) {
  world::World w;
  w.walls = {{{-6, -9}, {6, -9}, 0.3, 20.0}, {{9, -4}, {9, 6}, 0.3, 20.0}};
  if (!forest) {
    w.walls.push_back({{-9, -3}, {-9, 8}, 0.3, 20.0});
    w.walls.push_back({{-4, 9}, {5, 9}, 0.3, 20.0});
    return w;
  }
  world::ForestSpec spec;
  spec.min_W = {-14, -14};
  spec.max_W = {14, 14};
  spec.density_per_m2 = 0.06;
  spec.radius_min_m = 0.15;
  spec.radius_max_m = 0.35;
  spec.keep_out = {{{0, 0}, 1.5}};
  for (const auto& t : world::generate_forest(spec, 42).trunks)
    if (uvswarm::geometry::surface_distance(w.walls[0], t.center_W) > 1.0 &&
        uvswarm::geometry::surface_distance(w.walls[1], t.center_W) > 1.0)
      w.cylinders.push_back(t);
  return w;
}

lidar::LaserScan scan_of(const world::World& w, const lidar::Scanner& scanner) {
  lidar::LaserScan s;
  scanner.init_scan(s);
  auto cast = scanner.begin({{0, 0, 3}, 0.3, 0, 0}, s.ranges_m);
  for (const auto& c : w.cylinders) cast.add(c);
  for (const auto& wall : w.walls) cast.add(wall);
  cast.add_ground();
  world::Rng rng(1, 0, world::kStreamObstacleNoise);
  lidar::measure(scanner.params(), rng, s.ranges_m);
  s.fresh = true;
  return s;
}

void BM_LidarExtraction(benchmark::State& state) {
  const lidar::Scanner scanner(lidar::ScannerParams{});
  const lidar::LaserScan s = scan_of(layout(state.range(0) == 1), scanner);
  lidar::Extractor ex;
  const std::vector<Vec3> neighbors = {{3, 2, 0}, {-2, 4, 0}, {1, -5, 0}};
  for (auto _ : state) {
    ex.extract(s, 3.0, neighbors);
    benchmark::DoNotOptimize(ex.circles().data());
  }
  state.counters["circles"] = static_cast<double>(ex.circles().size());
  state.counters["segments"] = static_cast<double>(ex.segments().size());
  state.counters["points"] = ex.stats().points;
}
BENCHMARK(BM_LidarExtraction)->Arg(1)->Arg(0)->ArgName("forest")->Unit(benchmark::kMicrosecond);

void BM_LidarScanner(benchmark::State& state) {
  const lidar::Scanner scanner(lidar::ScannerParams{});
  const world::World w = layout(true);
  lidar::LaserScan s;
  scanner.init_scan(s);
  world::Rng rng(2, 0, world::kStreamObstacleNoise);
  for (auto _ : state) {
    auto cast = scanner.begin({{0, 0, 3}, 0.3, 0, 0}, s.ranges_m);
    for (const auto& c : w.cylinders) cast.add(c);
    for (const auto& wall : w.walls) cast.add(wall);
    cast.add_ground();
    lidar::measure(scanner.params(), rng, s.ranges_m);
    benchmark::DoNotOptimize(s.ranges_m.data());
  }
  state.counters["solids"] = static_cast<double>(w.cylinders.size() + w.walls.size());
}
BENCHMARK(BM_LidarScanner)->Unit(benchmark::kMicrosecond);

}  // namespace
