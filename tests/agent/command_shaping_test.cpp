// Unit tests of src/uvswarm/agent/command_shaping: each limit on the model's velocity binds, and
// they apply in the documented order (yield, approach cap, altitude band, floor; r_d of all four).
#include "uvswarm/agent/command_shaping.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace uvswarm::agent {
namespace {

// The model asks for `v_H` (r_d = v_H / lambda, lambda = 10 Hz, v_m = 2 m/s).
swarm::StepOutput model_output(const Vec3& v_H) {
  swarm::StepOutput out{};
  out.v_mps = v_H;
  out.r_d_m = v_H / 10.0;
  return out;
}

struct Case {
  ShapingParams params;
  swarm::ModelParams model;  // lambda 10 Hz, v_m 2 m/s.
  OwnState own{{0, 0, 5}, {0, 0, 0}, 0.0};
  std::vector<ObstacleCircle> circles;
  std::vector<swarm::Neighbor> neighbors;
  bool has_goal = false;
  double goal_z_m = 0.0;
  bool landing = false;
  std::optional<Yield> yield;

  Command shape(const Vec3& v_H) const {
    const swarm::StepOutput out = model_output(v_H);
    const Vec3 v_own_H = Vec3::Zero();
    Command cmd;
    CommandShaping(params, model)
        .shape({.model = out, .own = own, .v_own_H = v_own_H, .circles = circles, .lines = {}, .neighbors = neighbors,
                .has_goal = has_goal, .goal_z_m = goal_z_m, .landing = landing, .yield = yield},
               cmd);
    return cmd;
  }
};

TEST(CommandShaping, NoLimitPassesTheModelThroughRotatedToW) {
  Case c;
  c.own.yaw_rad = std::numbers::pi / 2;
  c.own.p_W = {1, 2, 3};
  const Command cmd = c.shape({1, 0, 0.5});
  EXPECT_NEAR(cmd.v_ref_W.x(), 0.0, 1e-12);
  EXPECT_NEAR(cmd.v_ref_W.y(), 1.0, 1e-12);
  EXPECT_EQ(cmd.v_ref_W.z(), 0.5);
  EXPECT_NEAR((cmd.p_ref_W - Vec3(1, 2.1, 3.05)).norm(), 0.0, 1e-12);  // r_k = own + r_d.
  EXPECT_EQ(cmd.yaw_ref_rad, c.own.yaw_rad);
}

TEST(CommandShaping, TheApproachCapBindsTowardAnObstacleAndShortensRd) {
  Case c;
  c.params.approach_decel_mps2 = 1.0;  // Latency 0.3 s, clearance 0.8 m.
  c.circles = {{{2.3, 0, 0}, 0.5}};    // Surface 1.8 m ahead: room 1 m.
  const Command cmd = c.shape({1.5, 1.0, 0});
  const double s_max = -0.3 + std::sqrt(0.09 + 2.0);
  EXPECT_NEAR(cmd.v_ref_W.x(), s_max, 1e-12);
  EXPECT_NEAR(cmd.v_ref_W.y(), 1.0, 1e-12);
  EXPECT_NEAR(cmd.p_ref_W.x(), s_max / 10.0, 1e-12);  // r_d of the capped velocity.
  // Off (approach_decel_mps2 = 0): the model's velocity.
  c.params.approach_decel_mps2 = 0.0;
  EXPECT_EQ(c.shape({1.5, 1.0, 0}).v_ref_W, Vec3(1.5, 1.0, 0));
}

TEST(CommandShaping, TheAltitudeBandBindsAroundTheGoalsAltitude) {
  Case c;
  c.params.altitude_band_m = 0.5;
  c.has_goal = true;
  c.goal_z_m = 5.2;  // dz = -0.2: 0.7 m of room up, 0.3 m down.
  EXPECT_NEAR(c.shape({0, 0, 2.0}).v_ref_W.z(), 0.7, 1e-12);
  EXPECT_NEAR(c.shape({0, 0, -2.0}).v_ref_W.z(), -0.3, 1e-12);
  EXPECT_EQ(c.shape({0, 0, 0.1}).v_ref_W.z(), 0.1);  // Within what the room allows: untouched.
  c.goal_z_m = 4.0;                                   // 1 m above the band: back down.
  EXPECT_NEAR(c.shape({0, 0, 0.0}).v_ref_W.z(), -0.5, 1e-12);
  c.has_goal = false;                                 // No goal: no band.
  EXPECT_EQ(c.shape({0, 0, 2.0}).v_ref_W.z(), 2.0);
  // The band binds the setpoint too: r_d = v / lambda of the shaped velocity (0.7 m/s up at 10 Hz).
  c.has_goal = true;
  c.goal_z_m = 5.2;
  EXPECT_NEAR(c.shape({0, 0, 2.0}).p_ref_W.z(), 5.0 + 0.07, 1e-12);
}

TEST(CommandShaping, TheFloorBindsExceptWhileLanding) {
  Case c;
  c.params.min_altitude_m = 4.8;  // 0.2 m of room.
  EXPECT_NEAR(c.shape({0, 0, -2.0}).v_ref_W.z(), -0.2, 1e-12);
  c.own.p_W.z() = 4.0;            // Below it: back up.
  EXPECT_NEAR(c.shape({0, 0, -2.0}).v_ref_W.z(), 0.8, 1e-12);
  EXPECT_NEAR(c.shape({0, 0, -2.0}).p_ref_W.z(), 4.0 + 0.08, 1e-12);  // And the setpoint.
  c.landing = true;
  EXPECT_EQ(c.shape({0, 0, -2.0}).v_ref_W.z(), -2.0);
}

TEST(CommandShaping, TheYieldSlowsAndClimbsAndSwitchesTheBandOff) {
  Case c;
  c.params.altitude_band_m = 0.25;
  c.has_goal = true;
  c.goal_z_m = 5.0;
  c.yield = Yield{.slow_factor = 0.5, .z_m = 6.0};
  const Command cmd = c.shape({2.0, 0, 0});
  EXPECT_EQ(cmd.v_ref_W, Vec3(1.0, 0, 1.0));  // Half the speed; 1 m below the yield altitude: 1 m/s up.
  EXPECT_NEAR(cmd.p_ref_W.z(), 5.1, 1e-12);   // r_d of the yielding velocity.
  c.yield = Yield{.slow_factor = 0.5, .z_m = 20.0};
  EXPECT_EQ(c.shape({2.0, 0, 0}).v_ref_W.z(), 2.0);  // The climb bounded by v_m.
}

TEST(CommandShaping, TheYieldComesBeforeTheApproachCap) {
  // A neighbor 2 m straight above: the yield's climb toward it is capped (room 0.4 m).
  Case c;
  c.params.approach_decel_mps2 = 1.0;
  c.neighbors = {{{0, 0, 2.0}, Vec3::Zero()}};
  c.yield = Yield{.slow_factor = 1.0, .z_m = 20.0};
  const double s_max = -0.3 + std::sqrt(0.09 + 0.8);  // stopping_speed(0.4)
  const double vz = c.shape({0, 0, 0}).v_ref_W.z();
  EXPECT_LT(vz, 2.0);
  EXPECT_NEAR(vz, s_max, 1e-12);  // A still neighbor leaves us the whole s_max.
}

TEST(CommandShaping, TheFloorComesAfterTheBand) {
  // Both bind, in opposite directions: the goal's band (0.25 m around z = 1) asks down, the floor
  // (2 m) up; the floor is applied last and wins.
  Case c;
  c.own.p_W.z() = 1.5;
  c.params.altitude_band_m = 0.25;
  c.params.min_altitude_m = 2.0;
  c.has_goal = true;
  c.goal_z_m = 1.0;
  EXPECT_NEAR(c.shape({0, 0, 0}).v_ref_W.z(), 0.5, 1e-12);
  c.params.min_altitude_m = 0.0;  // The band alone: down.
  EXPECT_NEAR(c.shape({0, 0, 0}).v_ref_W.z(), -0.25, 1e-12);
}

}  // namespace
}  // namespace uvswarm::agent
