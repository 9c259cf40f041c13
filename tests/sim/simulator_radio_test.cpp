// The simulator's radio: the optional collision-avoidance supervisor's messages (flight.collision_avoidance).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include "uvswarm/sim/recorder.hpp"
#include "uvswarm/sim/simulator.hpp"
#include "uvswarm/world/yaml_reader.hpp"

#include "scenario_file.hpp"

namespace uvswarm::sim {
namespace {

// The optional supervisor (flight.collision_avoidance): it communicates, so it is off by default and
// the summary says when it was on. Two UAVs 4 m apart at one altitude are in conflict at once: the
// lower-priority one (1) climbs to 3 m above the other and stays there while the conflict lasts.
TEST(SimulatorRadio, CollisionAvoidanceSupervisorClimbsTheLowerPriorityUavAndIsReported) {
  const char* pair = R"(
name: pair
duration: 20
swarm:
  count: 2
  start: {positions: [[0, -2, 5], [0, 2, 5]]}
perception:
  neighbors: {model: ideal}
flight: {model: full, land: false}
)";
  auto max_dz = [](Simulator& sim) {
    double dz = 0.0;
    for (int k = 0; k < 2000; ++k) {
      sim.step();
      dz = std::max(dz, sim.state().p_W[1].z() - sim.state().p_W[0].z());
    }
    return dz;
  };
  const Scenario off = load_scenario(write_scenario("pair", pair), {});
  EXPECT_FALSE(off.flight.collision_avoidance);
  Simulator quiet(off, 1);
  EXPECT_LT(max_dz(quiet), 1.5);
  EXPECT_TRUE(quiet.sensor_frame(1).radio.empty());
  const auto j_off = summary_json(off, quiet.run(), RunInfo{});
  EXPECT_EQ(j_off["communication"], false);

  const Scenario on = load_scenario(write_scenario("pair", pair), {"flight.collision_avoidance=true"});
  Simulator talk(on, 1);
  EXPECT_GT(max_dz(talk), 2.5);
  EXPECT_GE(talk.onboard(1).avoidance_manoeuvres(), 1);
  EXPECT_EQ(talk.onboard(0).avoidance_manoeuvres(), 0);  // 0 has priority.
  const RunSummary r = talk.run();
  EXPECT_GT(r.flight.radio_messages, 2L * 2 * 10);  // 2 Hz each over the ~15 s swarming.
  const auto j = summary_json(on, r, RunInfo{});
  EXPECT_EQ(j["communication"], true);
  EXPECT_EQ(j["flight_stack"]["collision_avoidance"], true);
  EXPECT_GE(j["flight_stack"]["avoidance_manoeuvres"].get<long>(), 1);
  const std::vector<std::string> kinematic{"flight.collision_avoidance=true", "flight.model=kinematic"};
  EXPECT_THROW(load_scenario(write_scenario("pair", pair), kinematic), world::InputError);
}

// The radio keeps runs deterministic whatever the thread count: 40 UAVs (above the simulator's
// threshold for parallel ticks), the supervisor on, one and two threads, bit-identical.
TEST(SimulatorRadio, SupervisorRunsAreBitIdenticalForOneAndTwoThreads) {
  const Scenario s = load_scenario(write_scenario("radio40", R"(
name: radio40
duration: 10
swarm:
  count: 40
  start: {center: [0, 0, 5], radii: [12, 12, 1], min_spacing: 2.5}
  goal: [30, 0, 5]
perception:
  neighbors: {model: ideal}
flight: {model: full, collision_avoidance: true}
)"),
                                   {});
  Simulator one(s, 1), two(s, 2);
  for (int k = 0; k < 800; ++k) {
    one.step();
    two.step();
  }
  long manoeuvres = 0;
  for (int i = 0; i < s.swarm.count; ++i) {
    EXPECT_EQ(one.state().p_W[i], two.state().p_W[i]) << "agent " << i;
    EXPECT_EQ(one.state().v_W[i], two.state().v_W[i]) << "agent " << i;
    manoeuvres += one.onboard(i).avoidance_manoeuvres();
  }
  EXPECT_GT(manoeuvres, 0);  // The radio was in use.
}

}  // namespace
}  // namespace uvswarm::sim
