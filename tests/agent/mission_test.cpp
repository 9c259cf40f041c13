// Unit tests of src/uvswarm/agent/mission: the goal sequence (entering with the margin, the dwell,
// moving on, the final goal) and the landing it asks for.
#include "uvswarm/agent/mission.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace uvswarm::agent {
namespace {

// Goals (10, 0, 0) then (10, 10, 2), radius 3 m.
MissionParams two_goals(double dwell_s, double margin_m = 0.0) {
  MissionParams p;
  p.goals_W = {{10, 0, 0}, {10, 10, 2}};
  p.goal_radius_m = 3.0;
  p.goal_margin_m = margin_m;
  p.goal_dwell_s = dwell_s;
  return p;
}

OwnState at(double x, double y = 0.0, double yaw = 0.0) { return OwnState{{x, y, 0}, {0, 0, 0}, yaw}; }

MissionOutput step(Mission& m, double t_s, const OwnState& own, bool landing = false) {
  return m.update({.t_s = t_s, .own = own, .landing = landing});
}

TEST(Mission, TheGoalIsGivenInWAndInH) {
  Mission m(two_goals(1.0));
  const MissionOutput out = step(m, 0.0, at(0, 0, 1.5707963267948966));  // Heading north.
  ASSERT_TRUE(out.has_goal);
  EXPECT_EQ(out.goal_W, Vec3(10, 0, 0));
  // (10, 0) east of us is to our right: (0, -10) in H.
  EXPECT_NEAR(out.goal_H.x(), 0.0, 1e-12);
  EXPECT_NEAR(out.goal_H.y(), -10.0, 1e-12);
}

TEST(Mission, DwellThenMoveOn) {
  Mission m(two_goals(0.25));
  step(m, 0.0, at(8));  // Enters, 2 m from goal 0.
  step(m, 0.2, at(8));
  EXPECT_EQ(m.goal_index(), 0);  // 0.2 s < 0.25 s.
  const MissionOutput out = step(m, 0.3, at(8));
  EXPECT_EQ(m.goal_index(), 1);  // Moved on: the output is already the next goal.
  EXPECT_EQ(out.goal_W, Vec3(10, 10, 2));
  EXPECT_FALSE(m.final_goal_reached());
}

TEST(Mission, LeavingTheRadiusRestartsTheDwell) {
  Mission m(two_goals(0.25));
  step(m, 0.0, at(8));
  step(m, 0.1, at(5));  // 5 m away: out.
  step(m, 0.2, at(8));  // Re-enters at 0.2.
  step(m, 0.4, at(8));  // 0.2 s: not yet (0.4 s since the first entry).
  EXPECT_EQ(m.goal_index(), 0);
  step(m, 0.5, at(8));
  EXPECT_EQ(m.goal_index(), 1);
}

TEST(Mission, TheMarginGatesEnteringAndTheDwellHoldsWithinTheFullRadius) {
  Mission m(two_goals(0.25, 1.0));  // Entered within 2 m, held within 3 m.
  step(m, 0.0, at(7.5));            // 2.5 m: not entered.
  step(m, 0.5, at(7.5));
  EXPECT_EQ(m.goal_index(), 0);
  step(m, 0.6, at(8.5));            // 1.5 m: entered at 0.6.
  step(m, 0.7, at(7.5));            // Back at 2.5 m: still dwelling.
  step(m, 0.9, at(7.5));
  EXPECT_EQ(m.goal_index(), 1);
  // The margin is at most half the radius: with a 2.9 m margin the goal is entered within 1.5 m.
  Mission half(two_goals(0.0, 2.9));
  step(half, 0.0, at(8.6));  // 1.4 m.
  EXPECT_EQ(half.goal_index(), 1);
}

TEST(Mission, TheDwellLastsWhileWeStillGetCloserAtMostThreeTimes) {
  Mission m(two_goals(0.3));
  step(m, 0.0, at(7.5));
  step(m, 0.1, at(7.7));
  step(m, 0.2, at(7.9));
  step(m, 0.3, at(8.1));  // 0.3 s in, but 0.2 m closer than 0.1 s ago.
  EXPECT_EQ(m.goal_index(), 0);
  step(m, 0.4, at(8.1));  // No closer for 0.1 s = dwell / 3: the dwell is over.
  EXPECT_EQ(m.goal_index(), 1);
  Mission on(two_goals(0.3));
  int k = 0;
  for (; k <= 12 && on.goal_index() == 0; ++k) step(on, 0.1 * k, at(7.05 + 0.2 * k));
  EXPECT_EQ(k - 1, 9);  // 3 x 0.3 s.
}

TEST(Mission, TheLastGoalIsReachedOnEnteringAndTheLandingFollowsTheDwell) {
  Mission m(two_goals(0.5, 1.0));
  step(m, 0.0, at(10, 0));  // Goal 0, dwell 0.5 s.
  step(m, 0.5, at(10, 0));
  ASSERT_EQ(m.goal_index(), 1);
  step(m, 1.0, at(10, 7.5));  // 3.2 m from the last goal (2.5 m horizontally, 2 m below).
  EXPECT_FALSE(m.final_goal_reached());
  step(m, 1.1, at(10, 9.5));  // sqrt(0.25 + 4) = 2.06 m: not within 2 m either.
  EXPECT_FALSE(m.final_goal_reached());
  step(m, 1.2, at(10, 10));   // 2 m (z): reached, at once.
  EXPECT_TRUE(m.final_goal_reached());
  EXPECT_FALSE(m.landing_due(1.6));
  EXPECT_TRUE(m.landing_due(1.75));
  // At the last goal the dwell is held within the margin only: 2.83 m, inside the radius but not the
  // margin, stops the landing clock.
  step(m, 1.8, at(10, 8));
  EXPECT_FALSE(m.landing_due(5.0));
  EXPECT_TRUE(m.final_goal_reached());  // Reached stays reached.
}

TEST(Mission, NoGoalWithoutGoalsOrWhileLanding) {
  Mission none(MissionParams{});
  EXPECT_FALSE(step(none, 0.0, at(0)).has_goal);
  EXPECT_FALSE(none.landing_due(100.0));
  Mission m(two_goals(0.0));
  const MissionOutput out = step(m, 0.0, at(8), true);
  EXPECT_FALSE(out.has_goal);
  EXPECT_EQ(out.goal_H, Vec3::Zero());
  EXPECT_EQ(m.goal_index(), 0);  // Not advanced while landing.
}

// While landing with a pad the goal is the pad: the final goal (10, 10, 2) + its offset, at the
// final goal's altitude, in W and in H.
TEST(Mission, WithAPadTheLandingHeadsForItAtTheFinalGoalsAltitude) {
  MissionParams p = two_goals(0.0);
  p.landing_pad_offset_W = Vec3(4, 0, 7);  // A vertical part is ignored: the pad is a spot on the ground.
  Mission m(p);
  const MissionOutput out = step(m, 0.0, at(8, 0, std::numbers::pi / 2), true);
  ASSERT_TRUE(out.has_goal);
  EXPECT_EQ(out.goal_W, Vec3(14, 10, 2));
  EXPECT_NEAR((out.goal_H - Vec3(10, -6, 2)).norm(), 0.0, 1e-12);  // Yaw 90 deg: H's x is W's y.
  EXPECT_EQ(m.goal_index(), 0);
}

// The landing descends once within landing_pad_radius_m of the pad (horizontally), and then for good;
// without a pad, at once.
TEST(Mission, TheLandingDescendsOnceOverItsPad) {
  MissionParams p = two_goals(0.0);
  p.landing_pad_offset_W = Vec3(4, 0, 0);  // The pad: (14, 10).
  p.landing_pad_radius_m = 2.0;
  Mission m(p);
  EXPECT_TRUE(m.over_pad(OwnState{{12.5, 10, 6}, {0, 0, 0}, 0.0}));
  EXPECT_TRUE(m.over_pad(OwnState{{14, 8.1, 0}, {0, 0, 0}, 0.0}));
  EXPECT_FALSE(m.over_pad(OwnState{{11, 10, 6}, {0, 0, 0}, 0.0}));
  step(m, 0.0, OwnState{{11, 10, 6}, {0, 0, 0}, 0.0}, true);
  EXPECT_FALSE(m.descending()) << "3 m from the pad";
  step(m, 0.1, OwnState{{12.5, 10, 6}, {0, 0, 0}, 0.0}, true);
  EXPECT_TRUE(m.descending());
  step(m, 0.2, OwnState{{11, 10, 6}, {0, 0, 0}, 0.0}, true);
  EXPECT_TRUE(m.descending()) << "pushed off the pad, it goes on down";
  Mission no_pad(two_goals(0.0));
  EXPECT_TRUE(no_pad.over_pad(OwnState{{-50, 0, 6}, {0, 0, 0}, 0.0}));
  step(no_pad, 0.0, at(-50), false);
  EXPECT_FALSE(no_pad.descending()) << "not landing";
  step(no_pad, 0.1, at(-50), true);
  EXPECT_TRUE(no_pad.descending());
}

// The pads: index 0 is the goal, 1-6 the first ring at one spacing, then the ring at two; any two of
// the first 61 (four rings) at least one spacing apart.
TEST(Mission, PadsAreALatticeOneSpacingApart) {
  const double s = 4.0;
  EXPECT_EQ(landing_pad_offset(0, s), Vec3::Zero());
  for (int k = 1; k <= 6; ++k) EXPECT_NEAR(landing_pad_offset(k, s).norm(), s, 1e-12) << k;
  for (int k = 7; k <= 18; ++k) {
    const double d = landing_pad_offset(k, s).norm();
    EXPECT_TRUE(std::abs(d - 2 * s) < 1e-9 || std::abs(d - std::sqrt(3.0) * s) < 1e-9) << k << ": " << d;
  }
  for (int a = 0; a < 61; ++a) {
    EXPECT_EQ(landing_pad_offset(a, s).z(), 0.0);
    for (int b = a + 1; b < 61; ++b) EXPECT_GE((landing_pad_offset(a, s) - landing_pad_offset(b, s)).norm(), s - 1e-9) << a << " " << b;
  }
}

}  // namespace
}  // namespace uvswarm::agent
