// Unit tests of src/uvswarm/agent/own_state_stage: the own state of the tick, and the ring that
// places a delayed detection with where the UAV was when it was measured.
#include "uvswarm/agent/own_state_stage.hpp"

#include <gtest/gtest.h>

namespace uvswarm::agent {
namespace {

OwnState at_x(double x) { return OwnState{{x, 0, 0}, {1, 0, 0}, 0.0}; }

TEST(OwnStateStage, PushReturnsTheStateAndOwnAtFindsTheOneAtMeasurementTime) {
  OwnStateStage s(OwnStateParams{.history_s = 0.1, .base_rate_hz = 100.0});
  for (int k = 0; k <= 5; ++k) {
    const OwnState& o = s.push(k / 100.0, at_x(k));
    EXPECT_EQ(o.p_W.x(), k);
    EXPECT_EQ(s.own().p_W.x(), k);
  }
  EXPECT_EQ(s.own_at(0.03).p_W.x(), 3);   // Exactly at a stored time.
  EXPECT_EQ(s.own_at(0.034).p_W.x(), 3);  // Between two: the newest not after it.
  EXPECT_EQ(s.own_at(1.0).p_W.x(), 5);    // In the future: the newest.
  EXPECT_EQ(s.own_at(-1.0).p_W.x(), 0);   // Before everything kept: the oldest.
}

TEST(OwnStateStage, TheRingKeepsHistorySecondsAndForgetsOlderStates) {
  // 0.1 s at 100 Hz: ceil(10) + 2 = 12 states kept.
  OwnStateStage s(OwnStateParams{.history_s = 0.1, .base_rate_hz = 100.0});
  for (int k = 0; k < 30; ++k) s.push(k / 100.0, at_x(k));
  EXPECT_EQ(s.own_at(0.20).p_W.x(), 20);  // 0.09 s ago: kept.
  EXPECT_EQ(s.own_at(0.18).p_W.x(), 18);  // The oldest of the 12 (k = 18..29).
  EXPECT_EQ(s.own_at(0.05).p_W.x(), 18);  // Older than the ring: the oldest kept.
}

}  // namespace
}  // namespace uvswarm::agent
