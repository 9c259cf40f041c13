// Scenario families (sim/family.hpp): reading, checking and drawing.
#include "uvswarm/sim/family.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "uvswarm/geometry/shapes.hpp"
#include "../world/test_files.hpp"

namespace uvswarm::sim {
namespace {

using test::error_of;
using test::ScratchDir;

// The cheap levels, so that a draw loads fast; the families' draws are what is tested.
const std::string kCheap =
    "scenario:\n"
    "  perception: {neighbors: {model: ideal}, obstacles: {model: known}}\n"
    "  flight: {model: kinematic}\n";

double value_of(const Draw& d, const std::string& key) {
  for (const auto& [k, v] : d.values)
    if (k == key) return v;
  ADD_FAILURE() << "no drawn value " << key;
  return std::nan("");
}

TEST(Family, EveryShippedFamilyLoadsAndDrawsWithinItsRanges) {
  for (const char* name : {"forest", "gap", "wall", "pillars", "open"}) {
    SCOPED_TRACE(name);
    Family f = load_family(std::string(UVSWARM_SOURCE_DIR) + "/scenarios/families/" + name + ".yaml");
    int built = 0;
    for (int k = 0; k < 6; ++k) {
      for (int attempt = 0; attempt < 50; ++attempt) {
        try {
          const Draw d = draw_scenario(f, 1, k, attempt, {});
          for (const FamilyParam& p : f.params) {
            if (p.key == "goal_distance" || p.key == "turn") continue;  // Per-leg means / |turn|.
            const double v = value_of(d, p.key);
            EXPECT_GE(v, p.range.lo - 1e-4) << p.key;
            EXPECT_LE(v, p.range.hi + 1e-4) << p.key;
          }
          EXPECT_EQ(d.scenario.swarm.count, static_cast<int>(value_of(d, "count")));
          EXPECT_EQ(static_cast<double>(d.scenario.swarm.goals_W.size()), value_of(d, "goals"));
          ++built;
          break;
        } catch (const DrawFailure&) {
        } catch (const PlacementError&) {
        }
      }
    }
    EXPECT_EQ(built, 6);
  }
}

TEST(Family, TheSameSeedDrawsTheSameScenarioAndAnotherSeedAnother) {
  ScratchDir dir;
  const std::string path = dir.write("f.yaml", "family: forest\n" + kCheap + "draw: {count: [3, 5], start_radius: 9}\n");
  Family a = load_family(path), b = load_family(path);
  const Draw d1 = draw_scenario(a, 7, 3, 0, {}), d2 = draw_scenario(b, 7, 3, 0, {});
  EXPECT_EQ(d1.yaml, d2.yaml);
  EXPECT_EQ(d1.values, d2.values);
  EXPECT_NE(draw_scenario(a, 8, 3, 0, {}).yaml, d1.yaml);
  EXPECT_NE(draw_scenario(a, 7, 4, 0, {}).yaml, d1.yaml);
  EXPECT_NE(draw_scenario(a, 7, 3, 1, {}).yaml, d1.yaml);
}

TEST(Family, ADrawsFileLoadsToTheSameScenario) {
  ScratchDir dir;
  Family f = load_family(dir.write("f.yaml", "family: pillars\n" + kCheap + "draw: {count: 4, start_radius: 9}\n"));
  const Draw d = draw_scenario(f, 1, 0, 0, {"swarm.model.max_speed=1.5"});
  const std::string file = dir.write("000.yaml", d.yaml);
  const Scenario s = load_scenario(file, {});
  EXPECT_EQ(s.seed, d.scenario.seed);
  EXPECT_EQ(s.duration_s, d.scenario.duration_s);
  EXPECT_EQ(s.swarm.agent.model.max_speed_mps, 1.5);  // The campaign's --set is in the file.
  ASSERT_EQ(s.swarm.start.positions_W.size(), d.scenario.swarm.start.positions_W.size());
  for (std::size_t i = 0; i < s.swarm.start.positions_W.size(); ++i)
    EXPECT_EQ(s.swarm.start.positions_W[i], d.scenario.swarm.start.positions_W[i]);
  ASSERT_EQ(s.world.cylinders.size(), d.scenario.world.cylinders.size());
  for (std::size_t i = 0; i < s.world.cylinders.size(); ++i) {
    EXPECT_EQ(s.world.cylinders[i].center_W, d.scenario.world.cylinders[i].center_W);
    EXPECT_EQ(s.world.cylinders[i].radius_m, d.scenario.world.cylinders[i].radius_m);
  }
}

TEST(Family, AGapIsTheDrawnWidthBetweenTheWallsSurfaces) {
  ScratchDir dir;
  Family f = load_family(dir.write("g.yaml", "family: gap\n" + kCheap +
                                                 "draw: {count: 3, start_radius: 5, gap_width: [3, 6], wall_angle: [-0.5, 0.5]}\n"));
  for (int k = 0; k < 5; ++k) {
    const Draw d = draw_scenario(f, 2, k, 0, {});
    const auto& w = d.scenario.world.walls;
    ASSERT_EQ(w.size(), 2u);
    // The inner ends face each other across the gap: surface to surface is the drawn width.
    const double gap = (w[0].a_W - w[1].a_W).norm() - w[0].thickness_m;
    EXPECT_NEAR(gap, value_of(d, "gap_width"), 2e-4);
    // Both walls lie on one line, turned by the drawn angle from square-on to the route.
    const geometry::Vec2 along = (w[0].b_W - w[0].a_W).normalized();
    const double heading = value_of(d, "heading");
    const geometry::Vec2 u{std::cos(heading), std::sin(heading)};
    EXPECT_NEAR(std::abs(along.dot(u)), std::abs(std::sin(value_of(d, "wall_angle"))), 1e-3);
  }
}

TEST(Family, AWallCloseToTheStartIsRedrawnNotBuilt) {
  ScratchDir dir;
  // The wall stands 0.2 x 20 = 4 m ahead: inside a 5 m start region.
  Family f = load_family(dir.write("w.yaml", "family: wall\n" + kCheap +
                                                 "draw: {count: 3, start_radius: 5, goal_distance: 20, obstacle_at: 0.2}\n"));
  EXPECT_THROW(draw_scenario(f, 1, 0, 0, {}), DrawFailure);
}

TEST(Family, AStartRegionTooSmallForTheSwarmIsAPlacementError) {
  ScratchDir dir;
  Family f = load_family(dir.write("o.yaml", "family: open\n" + kCheap + "draw: {count: 14, start_radius: 2}\n"));
  EXPECT_THROW(draw_scenario(f, 1, 0, 0, {}), PlacementError);
}

TEST(FamilyErrors, BadRangesNameTheirPlace) {
  ScratchDir dir;
  const auto err = [&](const std::string& text) {
    const std::string path = dir.write("bad.yaml", text);
    return error_of([&] { load_family(path); });
  };
  const std::string p = (dir.path() / "bad.yaml").string();
  EXPECT_EQ(err("family: forest\ndraw:\n  density: [0.08, 0.02]\n"),
            p + ":3:12: 'draw.density': the range's min 0.08 is larger than its max 0.02");
  EXPECT_EQ(err("family: pillars\ndraw:\n  pillar_radius: [-0.3, 0.8]\n"),
            p + ":3:19: 'draw.pillar_radius' must be in (0, 10], got -0.3");
  EXPECT_EQ(err("family: wall\ndraw:\n  wall_lenght: 5\n"),
            p + ":3:3: unknown key 'draw.wall_lenght' (did you mean 'draw.wall_length'?)");
  EXPECT_EQ(err("family: gap\ndraw:\n  density: 0.05\n"), p + ":3:3: unknown key 'draw.density'");
  EXPECT_EQ(err("family: forest\ndraw:\n  count: [2.5, 4]\n"), p + ":3:11: 'draw.count' must be a whole number, got 2.5");
  EXPECT_EQ(err("family: lake\n"), p + ":1:9: 'family' must be one of forest, gap, wall, pillars, open, got 'lake'");
  EXPECT_EQ(err("draw: {count: 3}\n"), p + ":1:1: the family file needs 'family' (forest, gap, wall, pillars or open)");
  EXPECT_EQ(err("family: forest\nscenario:\n  world: {}\n"),
            p + ":3:10: 'scenario.world' is drawn by the family: give its range under 'draw'");
  EXPECT_EQ(err("family: forest\ndraw: {trunk_radius: [0.2, 1.6]}\n"),
            p + ":2:22: 'draw.trunk_spacing' must be more than twice the largest trunk_radius (3.2 m)");
}

TEST(FamilyErrors, ABadKeyOfTheFixedPartPointsIntoTheFamilyFile) {
  ScratchDir dir;
  Family f = load_family(dir.write("f.yaml", "family: open\nscenario:\n  flight: {modle: full}\n"));
  const std::string p = (dir.path() / "f.yaml").string();
  EXPECT_EQ(error_of([&] { draw_scenario(f, 1, 0, 0, {}); }),
            p + ":3:12: unknown key 'flight.modle' (did you mean 'flight.model'?)");
  EXPECT_EQ(error_of([&] { draw_scenario(f, 1, 0, 0, {"swarm.cuont=3"}); }),
            "--set swarm.cuont=3: unknown key 'swarm.cuont' (did you mean 'swarm.count'?)");
}

}  // namespace
}  // namespace uvswarm::sim
