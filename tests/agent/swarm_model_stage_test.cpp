// Unit tests of src/uvswarm/agent/swarm_model_stage: the model's schedule (whole multiples of
// 1/lambda after the first step) and its trace; the circulation side's memory across steps; the landing model.
#include "uvswarm/agent/swarm_model_stage.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace uvswarm::agent {
namespace {

const swarm::StepOutput& run(SwarmModelStage& m, double t_s, std::span<const swarm::Neighbor> nb,
                             std::span<const swarm::VirtualParticle> particles, const Vec3& goal_H, bool has_goal,
                             bool landing = false) {
  const Vec3 p_W = Vec3::Zero();
  return m.run({.t_s = t_s, .p_W = p_W, .neighbors = nb, .particles = particles, .goal_H = goal_H, .has_goal = has_goal,
                .landing = landing});
}

TEST(SwarmModelStage, StepsAfterTheFirstFallOnWholeMultiplesOfThePeriod) {
  SwarmModelStage m(swarm::ModelParams{});  // lambda = 10 Hz.
  EXPECT_TRUE(m.due(0.037));                 // Nothing run yet: due at once.
  run(m, 0.037, {}, {}, Vec3::Zero(), false);
  EXPECT_FALSE(m.due(0.099));
  EXPECT_TRUE(m.due(0.1));                   // Not 0.137.
  run(m, 0.1, {}, {}, Vec3::Zero(), false);
  EXPECT_FALSE(m.due(0.19));
  EXPECT_TRUE(m.due(0.2));
  run(m, 0.35, {}, {}, Vec3::Zero(), false);  // Late (a UAV that stopped swarming, say): from now on.
  EXPECT_FALSE(m.due(0.44));
  EXPECT_TRUE(m.due(0.45));
}

TEST(SwarmModelStage, TheOutputIsTheModelsAndTheTraceKeepsIt) {
  const swarm::ModelParams p;
  SwarmModelStage m(p);
  const std::vector<swarm::Neighbor> nb{{{6, 0, 0}, Vec3::Zero()}, {{0, -3, 0}, Vec3::Zero()}};
  const std::vector<swarm::VirtualParticle> none;
  const Vec3 goal_H{10, 0, 0};
  const swarm::StepOutput& out = run(m, 0.5, nb, none, goal_H, true);
  const swarm::StepOutput expected = swarm::step(nb, none, goal_H, true, p, 0);  // No obstacle: side 0.
  EXPECT_EQ(out.v_mps, expected.v_mps);
  EXPECT_EQ(out.f, expected.f);
  EXPECT_EQ(m.trace().t_s, 0.5);
  EXPECT_EQ(m.trace().neighbors, 2);
  EXPECT_EQ(m.trace().obstacles, 0);
}

TEST(SwarmModelStage, TheCirculationSideIsHeldWhileTheObstacleStays) {
  // circulation_side kGoal: the first choice follows the goal's side of the obstacle, then it is held
  // while the obstacle stays within R_o, even when the goal moves to the other side.
  swarm::ModelParams p;
  p.circulation_side = swarm::CirculationSide::kGoal;
  p.obstacle_circulation_weight = 1.0;
  SwarmModelStage held(p), fresh(p);
  const std::vector<swarm::VirtualParticle> wall{swarm::circle_particle({3, 0, 0}, 0.5, Vec3::Zero())};
  run(held, 0.0, {}, wall, Vec3(10, -5, 0), true);        // Goal clearly right of the obstacle.
  const Vec3 left_goal{10, 5, 0};
  const swarm::StepOutput a = run(held, 0.1, {}, wall, left_goal, true);
  const swarm::StepOutput b = run(fresh, 0.1, {}, wall, left_goal, true);
  EXPECT_NE(a.v_mps, b.v_mps) << "the side chosen first is kept, so the two differ";
}

TEST(SwarmModelStage, WhileLandingOnlySeparationWithinThePairSpacingActs) {
  const swarm::ModelParams p = swarm::ModelParams::tuned();
  const double spacing_m = swarm::pair_equilibrium_spacing_m(p);  // 4 m.
  ASSERT_GT(spacing_m, 3.0);
  const std::vector<swarm::VirtualParticle> none;
  // A neighbor beyond the spacing, flying past: in flight cohesion and alignment move us; landing, nothing.
  const std::vector<swarm::Neighbor> far{{{spacing_m + 1.0, 0, 0}, {0, 1, 0}}};
  SwarmModelStage flying(p), landing(p);
  EXPECT_GT(run(flying, 0.0, far, none, Vec3::Zero(), false).v_mps.norm(), 0.1);
  EXPECT_EQ(run(landing, 0.0, far, none, Vec3::Zero(), false, true).v_mps, Vec3::Zero());
  // Inside the spacing: straight away from the neighbor, however it moves.
  const std::vector<swarm::Neighbor> near{{{spacing_m - 1.0, 0, 0}, {0, 1, 0}}};
  const Vec3 v = run(landing, 0.1, near, none, Vec3::Zero(), false, true).v_mps;
  EXPECT_LT(v.x(), -0.1);
  EXPECT_NEAR(v.y(), 0.0, 1e-12);
  EXPECT_EQ(landing.landing_params().cohesion_weight, 0.0);
  EXPECT_EQ(landing.landing_params().neighbor_radius_m, spacing_m);
  EXPECT_EQ(landing.landing_params().separation_weight, p.separation_weight);
}

}  // namespace
}  // namespace uvswarm::agent
