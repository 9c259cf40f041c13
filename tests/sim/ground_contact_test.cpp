// RunSummary::collisions_uav_ground (from the truth: a UAV in flight came down to the ground, its
// landing aside) and the floor that prevents it (swarm.min_altitude, 1 m by default).
#include "uvswarm/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "scenario_file.hpp"

namespace uvswarm::sim {
namespace {

// Keeps agent 0's lowest height once it has flown (truth).
struct LowestWatch : RunObserver {
  double lowest_m = 1e9;
  void on_trajectory(const SimState& s) override { lowest_m = std::min(lowest_m, s.p_W[0].z()); }
};

// One UAV whose goal lies on the ground 20 m away: the model flies it straight at it.
Scenario goal_on_the_ground(const std::vector<std::string>& sets) {
  return load_scenario(write_scenario("ground_goal", R"(
name: ground_goal
duration: 30
swarm:
  start: {positions: [[0, 0, 5]]}
  goal: [20, 0, 0]
)"),
                       sets);
}

TEST(GroundContact, TheDefaultFloorHoldsAUavSentAtTheGroundAMetreUp) {
  const Scenario s = goal_on_the_ground({});
  ASSERT_DOUBLE_EQ(s.swarm.agent.shaping.min_altitude_m, 1.0);
  Simulator sim(s, 1);
  LowestWatch watch;
  const RunSummary r = sim.run(&watch);
  EXPECT_EQ(r.collisions_uav_ground, 0);
  EXPECT_GT(watch.lowest_m, 0.9);
  EXPECT_LT(watch.lowest_m, 1.2) << "it went down to the floor";
}

TEST(GroundContact, WithoutTheFloorTheDescentToTheGroundCountsOnce) {
  const Scenario s = goal_on_the_ground({"swarm.min_altitude=0"});
  Simulator sim(s, 1);
  LowestWatch watch;
  const RunSummary r = sim.run(&watch);
  EXPECT_LE(watch.lowest_m, 0.0);
  EXPECT_EQ(r.collisions_uav_ground, 1) << "resting on the ground is one contact, not one per tick";
}

// Full flight: from the ground up, a 15 m hop, down again.
Scenario hop(double duration_s) {
  return load_scenario(write_scenario("hop", R"(
name: hop
duration: )" + std::to_string(duration_s) + R"(
swarm:
  start: {positions: [[0, 0, 5]]}
  goal: [15, 0, 5]
flight: {model: full}
)"),
                       {});
}

// When agent 0 first came down to the ground after flying (truth), s.
struct TouchDownWatch : RunObserver {
  double flown_m = 0.0, touch_down_s = -1.0;
  void on_trajectory(const SimState& s) override {
    flown_m = std::max(flown_m, s.p_W[0].z());
    if (touch_down_s < 0.0 && flown_m > 1.0 && s.p_W[0].z() <= 0.02) touch_down_s = s.t_s;
  }
};

TEST(GroundContact, TakeOffAndLandingAreNoContact) {
  const Scenario s = hop(60.0);
  Simulator sim(s, 1);
  TouchDownWatch watch;
  const RunSummary r = sim.run(&watch);
  ASSERT_EQ(r.flight.landed, 1);
  ASSERT_GT(watch.touch_down_s, 0.0);
  EXPECT_EQ(r.collisions_uav_ground, 0);
  // A run that ends on the touch-down, before the landing is confirmed, has none either.
  const Scenario s_cut = hop(watch.touch_down_s + 0.2);
  Simulator cut(s_cut, 1);
  const RunSummary rc = cut.run();
  ASSERT_EQ(rc.flight.landed, 0) << "the check means nothing once the landing is confirmed";
  EXPECT_EQ(rc.collisions_uav_ground, 0);
}

}  // namespace
}  // namespace uvswarm::sim
