// The simulator: determinism across thread counts, no allocation in the step loop, contacts.
#include "uvswarm/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <string>
#include <new>

#include "scenario_file.hpp"

// Counts every allocation of this test binary, to check the step loop makes none.
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace uvswarm::sim {
namespace {

const char* kForty = R"(
name: forty
duration: 20
seed: 7
world:
  cylinders:
    - {center: [20, 0], radius: 0.3}
    - {center: [22, 5], radius: 0.3}
  walls:
    - {from: [30, -10], to: [30, -3], thickness: 0.4}
swarm:
  count: 40
  start: {center: [0, 0, 6], radii: [12, 12, 3], min_spacing: 2.5}
  goal: [40, 0, 6]
perception:
  neighbors: {model: noisy, sigma_r: 0.3, sigma_azimuth: 0.05, dropout: 0.1}
)";

TEST(Simulator, BitIdenticalForOneAndTwoThreads) {
  const Scenario s = load_scenario(write_scenario("forty", kForty), {});
  ASSERT_GE(s.swarm.count, 32);  // Enough agents for the thread pool to be used.
  Simulator one(s, 1), two(s, 2);
  for (int k = 0; k < 600; ++k) {
    one.step();
    two.step();
  }
  for (int i = 0; i < s.swarm.count; ++i) {
    // Bitwise equality, not a tolerance: each agent's arithmetic is the same whoever runs it.
    EXPECT_EQ(one.state().p_W[i], two.state().p_W[i]) << "agent " << i;
    EXPECT_EQ(one.state().v_W[i], two.state().v_W[i]) << "agent " << i;
  }
}

TEST(Simulator, StepLoopDoesNotAllocateOnceWarm) {
  for (const char* model : {"ideal", "noisy"}) {
    const Scenario s =
        load_scenario(write_scenario("forty", kForty), {std::string("perception.neighbors.model=") + model});
    Simulator sim(s, 2);
    for (int k = 0; k < 300; ++k) sim.step();  // Warm-up: containers reach their working size.
    const long before = g_allocations.load();
    for (int k = 0; k < 300; ++k) sim.step();
    EXPECT_EQ(g_allocations.load() - before, 0) << model;
  }
}

TEST(Simulator, UvdarLevelsAreBitIdenticalForOneAndTwoThreads) {
  for (const char* model : {"uvdar-points", "uvdar"}) {
    const Scenario s = load_scenario(std::string(UVSWARM_SOURCE_DIR) + "/scenarios/open_4.yaml",
                                     {std::string("perception.neighbors.model=") + model,
                                      "perception.obstacles.model=known", "flight.model=kinematic"});
    Simulator one(s, 1), two(s, 2);
    for (int k = 0; k < 300; ++k) {
      one.step();
      two.step();
    }
    for (int i = 0; i < s.swarm.count; ++i) {
      EXPECT_EQ(one.state().p_W[i], two.state().p_W[i]) << model << " agent " << i;
      EXPECT_EQ(one.state().v_W[i], two.state().v_W[i]) << model << " agent " << i;
    }
    // And the UAVs did see each other through the UV pipeline.
    int tracks = 0;
    for (int i = 0; i < s.swarm.count; ++i) tracks += static_cast<int>(one.onboard(i).uvdar_filter().tracks().size());
    EXPECT_GE(tracks, s.swarm.count) << model;
  }
}

TEST(Simulator, UvdarStepLoopDoesNotAllocateOnceWarm) {
  // Alone (known obstacles, kinematic flight) and in the complete system (the shipped default).
  for (const char* model : {"uvdar-points", "uvdar"})
    for (const bool complete : {false, true}) {
      const Scenario s = load_scenario(
          std::string(UVSWARM_SOURCE_DIR) + "/scenarios/open_4.yaml",
          {std::string("perception.neighbors.model=") + model,
           complete ? "perception.obstacles.model=lidar" : "perception.obstacles.model=known",
           complete ? "flight.model=full" : "flight.model=kinematic"});
      Simulator sim(s, 2);
      // The full level takes off first (about 6 s); then swarming.
      for (int k = 0; k < (complete ? 3000 : 500); ++k) sim.step();
      const long before = g_allocations.load();
      for (int k = 0; k < 300; ++k) sim.step();
      EXPECT_EQ(g_allocations.load() - before, 0) << model << (complete ? " with lidar and full flight" : "");
    }
}

TEST(Simulator, LidarLevelIsBitIdenticalAndDoesNotAllocateOnceWarm) {
  // 40 UAVs (the pool is used) scanning trunks, a wall and each other at 20 Hz.
  const Scenario s = load_scenario(write_scenario("forty", kForty), {"perception.obstacles.model=lidar"});
  Simulator one(s, 1), two(s, 2);
  for (int k = 0; k < 300; ++k) {
    one.step();
    two.step();
  }
  for (int i = 0; i < s.swarm.count; ++i) {
    EXPECT_EQ(one.state().p_W[i], two.state().p_W[i]) << "agent " << i;
    EXPECT_EQ(one.state().v_W[i], two.state().v_W[i]) << "agent " << i;
  }
  long scans = 0, groups = 0;
  for (int i = 0; i < s.swarm.count; ++i) {
    scans += one.onboard(i).lidar_counts().scans;
    groups += one.onboard(i).lidar_counts().neighbor_groups;
  }
  EXPECT_EQ(scans, 40L * 60);  // 20 Hz over 3 s
  EXPECT_GT(groups, 0);        // They saw each other in their scans, and knew who it was.
  const long before = g_allocations.load();
  for (int k = 0; k < 300; ++k) two.step();
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(Simulator, FullFlightIsBitIdenticalAndDoesNotAllocateOnceWarm) {
  // 40 UAVs (the pool is used) with the whole flight stack: take-off, then swarming.
  const Scenario s = load_scenario(write_scenario("forty", kForty), {"flight.model=full"});
  Simulator one(s, 1), two(s, 2);
  for (int k = 0; k < 1000; ++k) {
    one.step();
    two.step();
  }
  for (int i = 0; i < s.swarm.count; ++i) {
    EXPECT_EQ(one.state().p_W[i], two.state().p_W[i]) << "agent " << i;
    EXPECT_EQ(one.state().v_W[i], two.state().v_W[i]) << "agent " << i;
    EXPECT_EQ(one.state().yaw_rad[i], two.state().yaw_rad[i]) << "agent " << i;
    EXPECT_EQ(one.flight_sim()->body(i).R_WB, two.flight_sim()->body(i).R_WB) << "agent " << i;
    // Airborne and swarming after 10 s; the sim never put the truth in the frame's own state.
    EXPECT_EQ(one.onboard(i).flight_stack()->phase(), agent::FlightPhase::kSwarm) << "agent " << i;
    EXPECT_EQ(one.sensor_frame(i).own.p_W, Vec3::Zero()) << "agent " << i;
  }
  const long before = g_allocations.load();
  for (int k = 0; k < 300; ++k) two.step();
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(Simulator, FullFlightTakesOffReachesTheGoalAndLands) {
  const char* two_uavs = R"(
name: hop
duration: 60
swarm:
  count: 2
  start: {positions: [[0, -2, 4], [0, 2, 5]]}
  goal: [15, 0, 5]
perception:
  neighbors: {model: noisy, sigma_r: 0.3, sigma_azimuth: 0.05}
flight: {model: full}
)";
  const Scenario s = load_scenario(write_scenario("hop", two_uavs), {});
  Simulator sim(s, 1);
  // Resting on the ground below the start positions.
  EXPECT_EQ(sim.state().p_W[0], Vec3(0, -2, 0));
  EXPECT_EQ(sim.state().p_W[1], Vec3(0, 2, 0));
  const RunSummary r = sim.run();
  EXPECT_EQ(r.collisions_uav_uav, 0);
  EXPECT_EQ(r.goal_reached_fraction, 1.0);
  EXPECT_EQ(r.flight.took_off, 2);
  EXPECT_EQ(r.flight.landed, 2);
  EXPECT_LT(r.flight.estimator_bias_corrected_rmse_m, 0.2);
  EXPECT_GT(r.flight.mpc_solves, 0);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(sim.onboard(i).flight_stack()->phase(), agent::FlightPhase::kLanded);
    EXPECT_TRUE(sim.flight_sim()->body(i).on_ground) << "agent " << i;
    EXPECT_LT((sim.state().p_W[i].head<2>() - s.swarm.goals_W[0].head<2>()).norm(), s.swarm.goal_radius_m + 6.0);
    // On its own pad (in its own estimate: the truth is off by the GNSS bias), 4 m apart.
    const Vec3 pad_W = s.swarm.goals_W[0] + agent::landing_pad_offset(i, s.flight.landing_pad_spacing_m);
    const Vec3 p_W = sim.onboard(i).flight_stack()->flight_estimate().p_W;
    EXPECT_LT((p_W - pad_W).head<2>().norm(), 1.0) << "agent " << i << " at " << p_W.transpose();
  }
  EXPECT_EQ(s.flight.landing_pad_spacing_m, 4.0);
}

TEST(Simulator, ALandedNeighborOnlySeparatesAUavStillFlying) {
  // UAV 0 starts at the goal and lands there first; UAV 1 comes from 25 m away. While UAV 1 flies
  // near the landed UAV 0, its model must not flock with it (its cohesion would pull UAV 1 toward the
  // ground, held up by the altitude floor, wherever UAV 1's goal is) but keeps it for the separation;
  // once UAV 1 lands itself, UAV 0 counts in full again (at UAV 1's height, so that it touches down
  // beside it).
  const char* two_uavs = R"(
name: late
duration: 60
swarm:
  count: 2
  start: {positions: [[0, 0, 5], [0, 25, 5]]}
  goal: [0, 0, 5]
perception:
  neighbors: {model: noisy, sigma_r: 0.1, sigma_azimuth: 0.02}
flight: {model: full}
)";
  const Scenario s = load_scenario(write_scenario("late", two_uavs), {});
  Simulator sim(s, 1);
  int near_while_landed = 0, listed_while_flying = 0, counted_while_landing = 0;
  while (sim.state().t_s < s.duration_s) {
    sim.step();
    const auto* a = sim.onboard(0).flight_stack();
    const auto* b = sim.onboard(1).flight_stack();
    if (a->phase() != agent::FlightPhase::kLanded) continue;
    const auto& ids = sim.onboard(1).model_neighbor_ids();
    const auto at = std::find(ids.begin(), ids.end(), 0);
    const bool listed = at != ids.end();
    const bool flocks = listed && sim.onboard(1).model_neighbors()[static_cast<std::size_t>(at - ids.begin())].flock;
    const double apart_m = (sim.state().p_W[1] - sim.state().p_W[0]).head<2>().norm();
    if (b->phase() == agent::FlightPhase::kSwarm && apart_m < s.swarm.agent.model.neighbor_radius_m) {
      ++near_while_landed;
      EXPECT_FALSE(flocks) << "t " << sim.state().t_s;
      listed_while_flying += listed;
    }
    if (b->landing() && flocks) ++counted_while_landing;
  }
  EXPECT_GT(near_while_landed, 50) << "UAV 1 must fly near the landed UAV 0 for the check to mean anything";
  EXPECT_GT(listed_while_flying, 0);  // Something not to fly into.
  EXPECT_GT(counted_while_landing, 0);
  EXPECT_EQ(sim.onboard(1).flight_stack()->phase(), agent::FlightPhase::kLanded);
}

TEST(Simulator, CountsAHeadOnCollisionOnce) {
  // Two UAVs driven at each other by their goals with no separation at all.
  const Scenario s = load_scenario(write_scenario("headon", R"(
name: headon
duration: 12
swarm:
  start: {positions: [[0, 0, 5], [10, 0, 5]]}
  goals: [[10, 0, 5]]
  goal_radius: 0.5
  model: {separation_weight: 0, cohesion_weight: 0, alignment_weight: 0}
)"),
                                   {});
  Simulator sim(s, 1);
  const RunSummary r = sim.run();
  EXPECT_EQ(r.collisions_uav_uav, 1);
  EXPECT_LT(r.min_uav_distance_m, 2 * s.swarm.body_radius_m);
}

TEST(Simulator, KinematicFlightRespectsSpeedAndAcceleration) {
  const Scenario s = load_scenario(write_scenario("solo", R"(
name: solo
duration: 10
swarm:
  start: {positions: [[0, 0, 5]]}
  goal: [100, 0, 5]
  model: {max_speed: 3}
flight: {max_speed: 2.5, max_accel: 1.0}
)"),
                                   {});
  Simulator sim(s, 1);
  Vec3 v_prev = Vec3::Zero();
  for (int k = 0; k < 1000; ++k) {
    sim.step();
    const Vec3 v = sim.state().v_W[0];
    EXPECT_LE(v.norm(), 2.5 + 1e-12);
    EXPECT_LE((v - v_prev).norm() / s.dt_s, 1.0 + 1e-9);
    v_prev = v;
  }
  EXPECT_NEAR(sim.state().v_W[0].norm(), 2.5, 1e-9);  // Cruising at the vehicle limit after 10 s.
}

}  // namespace
}  // namespace uvswarm::sim
