// Unit tests of src/uvswarm/agent/neighbor_perception: direct-localization detections become tracks
// in W and, at a model step, the model's neighbors in H with their IDs; the full flight level's rules
// about neighbors on the ground.
#include "uvswarm/agent/neighbor_perception.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

namespace uvswarm::agent {
namespace {

void expect_near(const Vec3& actual, const Vec3& expected, double tol) {
  EXPECT_NEAR((actual - expected).norm(), 0.0, tol) << "actual " << actual.transpose() << ", expected "
                                                    << expected.transpose();
}

// One agent's neighbor perception with the ring of its own states, fed by hand.
struct Agent {
  explicit Agent(swarm::ModelParams model = {}) : perception(NeighborPerceptionParams{}, model) {}

  // A tick at t_s in state `own`, with these detections (p_H relative to the state at det.t_s).
  void tick(double t_s, const OwnState& own, std::vector<NeighborDetection> detections, bool swarming = false) {
    SensorFrame f;
    f.t_s = t_s;
    f.own = own;
    f.neighbors_updated = !detections.empty();
    f.neighbors = std::move(detections);
    own_state.push(t_s, own);
    perception.update({.frame = f, .own = own_state, .swarming = swarming});
  }
  const NeighborList& list(double t_s, bool full_flight = false, bool landing = false) {
    return perception.list({.t_s = t_s, .own = own_state.own(), .full_flight = full_flight, .landing = landing});
  }

  OwnStateStage own_state{OwnStateParams{.history_s = 1.0, .base_rate_hz = 100.0}};
  NeighborPerception perception;
};

TEST(NeighborPerception, DirectLocalizationGivesTracksInWAndNeighborsInHWithTheirIds) {
  Agent a;
  // Heading north (x_H = y_W): a neighbor 6 m ahead is at (1, 8, 0) in W.
  a.tick(0.0, OwnState{{1, 2, 0}, {0, 0, 0}, std::numbers::pi / 2}, {NeighborDetection{7, {6, 0, 0}, 0.0}});
  const NeighborList& l = a.list(0.0);
  ASSERT_EQ(l.neighbors.size(), 1u);
  EXPECT_EQ(l.ids, std::vector<int>{7});
  expect_near(l.neighbors[0].x_m, {6, 0, 0}, 1e-12);
  // Turned east without a new detection: the track stayed in W, so in H it is now on our left.
  a.tick(0.1, OwnState{{1, 2, 0}, {0, 0, 0}, 0.0}, {});
  expect_near(a.list(0.1).neighbors[0].x_m, {0, 6, 0}, 1e-12);
  EXPECT_EQ(&a.perception.last_list(), &a.list(0.1));
  EXPECT_EQ(a.perception.uvdar_pipeline(), nullptr);
}

TEST(NeighborPerception, ADelayedDetectionIsPlacedWithTheOwnStateAtItsMeasurementTime) {
  // We fly at 1 m/s along x; the neighbor rests at (5, 1, 0); its detection arrives 50 ms late.
  Agent a;
  auto own = [](double t) { return OwnState{{t, 0, 0}, {1, 0, 0}, 0.0}; };
  for (int k = 0; k <= 10; ++k) a.tick(k / 100.0, own(k / 100.0), {});
  a.tick(0.11, own(0.11), {NeighborDetection{1, Vec3(5, 1, 0) - own(0.06).p_W, 0.06}});
  expect_near(a.list(0.11).neighbors[0].x_m, Vec3(5, 1, 0) - own(0.11).p_W, 1e-12);
}

TEST(NeighborPerception, TracksArePredictedAlongTheirVelocity) {
  Agent a;
  a.tick(0.0, OwnState{}, {NeighborDetection{1, {4, 0, 0}, 0.0}});
  a.tick(0.1, OwnState{}, {NeighborDetection{1, {4.1, 0, 0}, 0.1}});  // 1 m/s (the first update takes it whole).
  a.tick(0.3, OwnState{}, {});
  const NeighborList& l = a.list(0.3);
  expect_near(l.neighbors[0].x_m, {4.3, 0, 0}, 1e-9);
  expect_near(l.neighbors[0].v_mps, {1, 0, 0}, 1e-9);
  // The laser's view: predicted to the scan's time, for direct localization at most 1 s ahead.
  std::vector<Vec3> p_H;
  a.perception.predict_H(0.2, OwnState{}, p_H);
  ASSERT_EQ(p_H.size(), 1u);
  expect_near(p_H[0], {4.2, 0, 0}, 1e-9);
  a.perception.predict_H(5.0, OwnState{}, p_H);
  expect_near(p_H[0], {5.1, 0, 0}, 1e-9);
}

TEST(NeighborPerception, ThePrintedReadingSubtractsTwiceTheOwnVelocity) {
  swarm::ModelParams printed;
  printed.neighbor_velocity = swarm::NeighborVelocity::kPrinted;
  Agent a(printed);
  a.tick(0.0, OwnState{{0, 0, 0}, {1, 0, 0}, 0.0}, {NeighborDetection{1, {3, 1, 0}, 0.0}});
  expect_near(a.list(0.0).neighbors[0].v_mps, {-2, 0, 0}, 1e-12);  // Track velocity 0 - 2 (1, 0, 0).
}

TEST(NeighborPerception, FullFlightALowNeighborOnlySeparatesAfterTheTakeOffWindow) {
  // We fly at 5 m; a neighbor is 0.5 m above the ground 4 m away (landed, or held at the floor). We
  // started swarming at t = 0.
  Agent a;
  const OwnState own{{0, 0, 5}, {0, 0, 0}, 0.0};
  auto seen = [](double t) { return std::vector<NeighborDetection>{{3, {4, 0, -4.5}, t}}; };
  a.tick(0.0, own, seen(0.0), true);
  a.tick(5.0, own, seen(5.0), true);
  ASSERT_EQ(a.list(5.0, true).neighbors.size(), 1u);
  EXPECT_TRUE(a.list(5.0, true).neighbors[0].flock) << "within the take-off window: about to climb";
  a.tick(10.5, own, seen(10.5), true);
  ASSERT_EQ(a.list(10.5, true).neighbors.size(), 1u) << "after it: still one not to fly into";
  EXPECT_FALSE(a.list(10.5, true).neighbors[0].flock) << "but no one to flock with";
  ASSERT_EQ(a.list(10.5, false).neighbors.size(), 1u);
  EXPECT_TRUE(a.list(10.5, false).neighbors[0].flock) << "the kinematic level has no such rule";
}

TEST(NeighborPerception, FullFlightWhileLandingNeighborsCountAtOurHeightAndLandedOnesAreRemembered) {
  Agent a;
  const OwnState own{{0, 0, 3}, {0, 0, 0}, 0.0};
  a.tick(0.0, own, {NeighborDetection{3, {4, 0, -2.5}, 0.0}, NeighborDetection{4, {0, 5, 1}, 0.0}}, true);
  a.list(0.0, true);  // Seen low: 3 is remembered.
  // Landing: both count, at our own height.
  const NeighborList& l = a.list(0.0, true, true);
  ASSERT_EQ(l.neighbors.size(), 2u);
  expect_near(l.neighbors[0].x_m, {4, 0, 0}, 1e-12);
  expect_near(l.neighbors[1].x_m, {0, 5, 0}, 1e-12);
  // Both lost (tracker timeout 1 s): the landed one is still there, where it was seen; the other is gone.
  a.tick(2.0, own, {}, true);
  const NeighborList& later = a.list(2.0, true, true);
  ASSERT_EQ(later.neighbors.size(), 1u);
  EXPECT_EQ(later.ids, std::vector<int>{3});
  expect_near(later.neighbors[0].x_m, {4, 0, 0}, 1e-12);
  EXPECT_EQ(later.neighbors[0].v_mps, Vec3::Zero());
  // Not while flying, and not at the kinematic level.
  EXPECT_TRUE(a.list(2.0, true, false).neighbors.empty());
  EXPECT_TRUE(a.list(2.0, false, true).neighbors.empty());
}

TEST(NeighborPerception, FullFlightALandingNeighborLostBelowStaysRememberedUntilSeenFlying) {
  // We fly at 6 m; neighbor 3, 3 m away, descends from 5 m at 0.5 m/s to 3 m, hovers there a second (a
  // landing UAV's track can look level), then leaves our view below (it lands there, unseen).
  Agent a;
  const OwnState own{{0, 0, 6}, {0, 0, 0}, 0.0};
  double t = 0.0;
  for (; t < 4.0 + 1e-9; t += 0.1) {
    a.tick(t, own, {NeighborDetection{3, {3, 0, 5.0 - 0.5 * t - 6.0}, t}}, true);
    a.list(t, true);
  }
  for (; t < 5.0 + 1e-9; t += 0.1) {
    a.tick(t, own, {NeighborDetection{3, {3, 0, -3.0}, t}}, true);
    a.list(t, true);
  }
  a.tick(t + 2.0, own, {}, true);  // Its track is gone (tracker timeout 1 s).
  const NeighborList& landing = a.list(t + 2.0, true, true);
  ASSERT_EQ(landing.ids, std::vector<int>{3}) << "seen level at 3 m is not seen flying: still remembered";
  expect_near(landing.neighbors[0].x_m, {3, 0, 0}, 0.1);
  // Seen again at our altitude: it flies, and is forgotten.
  t += 2.0;
  for (int k = 0; k < 5; ++k, t += 0.1) {
    a.tick(t, own, {NeighborDetection{3, {3, 0, 0}, t}}, true);
    a.list(t, true);
  }
  a.tick(t + 2.0, own, {}, true);
  EXPECT_TRUE(a.list(t + 2.0, true, true).neighbors.empty());
}

TEST(NeighborPerception, FullFlightADipAtOurAltitudeIsNotALanding) {
  // Neighbor 3 at our altitude sinks 0.4 m at 0.4 m/s (a flock's vertical jostle), then is lost.
  Agent a;
  const OwnState own{{0, 0, 6}, {0, 0, 0}, 0.0};
  double t = 0.0;
  for (; t < 1.0 + 1e-9; t += 0.1) {
    a.tick(t, own, {NeighborDetection{3, {3, 0, -0.4 * t}, t}}, true);
    a.list(t, true);
  }
  a.tick(t + 2.0, own, {}, true);
  EXPECT_TRUE(a.list(t + 2.0, true, true).neighbors.empty());
}

TEST(NeighborPerception, TheGroundBoundsARangedFixBelowIt) {
  const Vec3 own(0, 0, 2.7);
  // A UAV on the ground 2.5 m away seen twice too far: 2.7 m beneath the ground.
  const Vec3 too_far = own + 2.0 * (Vec3(2.5, 0, 0.0) - own);
  const Vec3 bounded = bound_by_ground(own, too_far);
  EXPECT_NEAR(bounded.x(), 2.5, 1e-12);
  EXPECT_NEAR(bounded.y(), 0.0, 1e-12);
  EXPECT_NEAR(bounded.z(), 0.0, 1e-12);
  EXPECT_EQ(bound_by_ground(own, Vec3(3, 1, 0.4)), Vec3(3, 1, 0.4));       // Above the ground: as it is.
  EXPECT_EQ(bound_by_ground(Vec3(0, 0, -0.1), Vec3(3, 1, -0.5)), Vec3(3, 1, -0.5));  // Our own height unknown.
}

}  // namespace
}  // namespace uvswarm::agent
