// Unit tests of src/uvswarm/agent/health_monitor: the self-check finds a laser that returns no scan,
// or an empty one where an obstacle cannot have left its range, and a position that dead reckoning
// can no longer hold within the bound, UV cameras that lose a crowd at once and see no neighbor again
// (doubted first, late ones not at all); latched, with the time of the first failure.
#include "uvswarm/agent/health_monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <initializer_list>
#include <optional>
#include <vector>

namespace uvswarm::agent {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A fresh 1600-beam scan at t_s, every beam `value` but beam 0 (`first`).
SensorFrame scan_frame(double t_s, float value, float first) {
  SensorFrame f;
  f.t_s = t_s;
  f.scan.fresh = true;
  f.scan.t_s = t_s;
  f.scan.ranges_m.assign(1600, value);
  f.scan.ranges_m[0] = first;
  return f;
}

HealthParams params() { return {.laser_bad_scans = 3, .max_speed_mps = 2.0, .position_lost_m = 1.0}; }

// n trunks of radius 0.2 m, the nearest surface `nearest_m` away.
std::vector<ObstacleCircle> trunks(int n, double nearest_m) {
  std::vector<ObstacleCircle> c;
  for (int k = 0; k < n; ++k) c.push_back({Vec3(nearest_m + 0.2 + k, 0.5 * k, 0), 0.2});
  return c;
}
// A segment across our path 3 m ahead, `width_m` wide.
std::vector<lidar::ExtractedSegment> segment_3m(double width_m) {
  lidar::ExtractedSegment g;
  g.a_H = Vec3(3, -width_m / 2, 0);
  g.b_H = Vec3(3, width_m / 2, 0);
  g.n_H = Vec3(-1, 0, 0);
  g.p_nearest_H = Vec3(3, 0, 0);
  return {g};
}
const std::vector<lidar::ExtractedSegment> kWall3m = segment_3m(4.0);

// A scan at t = 0 with these obstacles extracted from it, then empty scans (all +inf) at `empty_t_s`:
// the failsafe after them.
Failsafe after_empty_scans(const std::vector<ObstacleCircle>& circles, const std::vector<lidar::ExtractedSegment>& segments,
                           std::initializer_list<double> empty_t_s, float first_m = 3.2f) {
  HealthMonitor h(params());
  h.update({.frame = scan_frame(0.0, kInf, first_m), .circles = circles, .segments = segments});
  for (double t : empty_t_s) h.update({.frame = scan_frame(t, kInf, kInf)});
  return h.failsafe();
}

TEST(HealthMonitor, ScansOfNothingButNaNLoseTheLaserAfterThreeInARow) {
  HealthMonitor h(params());
  h.update({.frame = scan_frame(0.0, kInf, 3.0f), .circles = trunks(1, 2.7)});
  h.update({.frame = scan_frame(0.1, kNaN, kNaN)});
  h.update({.frame = scan_frame(0.2, kNaN, kNaN)});
  EXPECT_EQ(h.failsafe(), Failsafe::kNone) << "two";
  h.update({.frame = scan_frame(0.3, kNaN, 5.0f)});
  EXPECT_EQ(h.failsafe(), Failsafe::kNone) << "one beam a range: a scan, the count restarts";
  for (double t : {0.4, 0.5, 0.6}) h.update({.frame = scan_frame(t, kNaN, kNaN)});
  EXPECT_EQ(h.failsafe(), Failsafe::kLaserLost);
  EXPECT_DOUBLE_EQ(h.failsafe_t_s(), 0.6);
  h.update({.frame = scan_frame(0.7, kInf, 3.0f), .circles = trunks(1, 2.7)});
  EXPECT_EQ(h.failsafe(), Failsafe::kLaserLost) << "latched";
}

TEST(HealthMonitor, AnEmptyScanIsAFaultOnlyWhereAnObstacleCannotHaveLeftTheRange) {
  // Open space: empty scans for ever are no fault.
  HealthMonitor open(params());
  for (int k = 0; k < 50; ++k) open.update({.frame = scan_frame(0.1 * k, kInf, kInf)});
  EXPECT_EQ(open.failsafe(), Failsafe::kNone);
  // Trunks (three circles), the nearest 3 m away, then nothing: it cannot be 14 m away 0.3 s later.
  EXPECT_EQ(after_empty_scans(trunks(3, 3.0), {}, {0.1, 0.2, 0.3}), Failsafe::kLaserLost);
  // A wall's face likewise.
  EXPECT_EQ(after_empty_scans({}, kWall3m, {0.1, 0.2, 0.3}), Failsafe::kLaserLost);
  // A segment no wider than a neighbor (the extraction's 1 m) may be one, which leaves the plane:
  // a body-fixed laser fitted 11 returns of an untracked neighbor so, 0.5 m wide.
  EXPECT_EQ(after_empty_scans({}, segment_3m(0.5), {0.1, 0.2, 0.3}), Failsafe::kNone);
  EXPECT_EQ(after_empty_scans({}, segment_3m(1.0), {0.1, 0.2, 0.3}), Failsafe::kLaserLost) << "at the bound: a wall";
  // One or two circles may be neighbors the tracks missed, which leave the plane: no fault.
  EXPECT_EQ(after_empty_scans(trunks(2, 3.0), {}, {0.1, 0.2, 0.3}), Failsafe::kNone);
  // The trunks seen, then a scan of just two: the memory is of what may leave the plane.
  HealthMonitor thinned(params());
  thinned.update({.frame = scan_frame(0.0, kInf, 3.2f), .circles = trunks(3, 3.0)});
  const auto two = trunks(2, 3.0);
  thinned.update({.frame = scan_frame(0.05, kInf, 3.2f), .circles = two});
  for (double t : {0.1, 0.2, 0.3}) thinned.update({.frame = scan_frame(t, kInf, kInf)});
  EXPECT_EQ(thinned.failsafe(), Failsafe::kNone);
  // Trunks 13 m away may have left the range (13 + 2 * 2 m/s * 0.3 s > 14 m) by the third empty scan.
  EXPECT_EQ(after_empty_scans(trunks(3, 13.0), {}, {0.1, 0.2, 0.3, 0.4, 0.5}, 13.2f), Failsafe::kNone);
  // A return but no obstacle (a neighbor's, dropped by the extraction): no fault.
  HealthMonitor neighbor(params());
  neighbor.update({.frame = scan_frame(0.0, kInf, 3.2f)});
  for (double t : {0.1, 0.2, 0.3}) neighbor.update({.frame = scan_frame(t, kInf, kInf)});
  EXPECT_EQ(neighbor.failsafe(), Failsafe::kNone);
}

// UVDAR's confirmed tracks of neighbors 0..n-1 (3 fixes confirm one), their last fixes stamped `fix_t_s`.
std::vector<uvdar::NeighborTrack> tracks(int n, double fix_t_s) {
  std::vector<uvdar::NeighborTrack> out(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) out[static_cast<std::size_t>(k)] = {.id = k, .t_s = fix_t_s, .hits = 10};
  return out;
}

// Ticks from t0 to t1 (10 ms), the tracks fixed every 0.1 s (stamps `late_s` old) while `seen`.
void fly(HealthMonitor& h, double t0, double t1, std::vector<uvdar::NeighborTrack>& tr, bool seen, double late_s = 0) {
  SensorFrame f;
  for (double t = t0; t < t1 - 1e-9; t += 0.01) {
    f.t_s = t;
    if (seen && std::fmod(t + 1e-6, 0.1) < 0.005)
      for (auto& x : tr) x.t_s = t - late_s;
    h.update({.frame = f, .tracks = tr, .confirm_hits = 3});
  }
}

TEST(HealthMonitor, TheCamerasAreDoubtedWhenACrowdGoesUnfixedAtOnceAndLostWhenNoFixFollows) {
  // Three neighbors fixed at 10 Hz, then no fix at all: doubted 0.5 s after the fresh ones aged
  // (0.3 s after the last fix), lost 1 s later.
  HealthMonitor blind(params());
  auto tr = tracks(3, 0.0);
  fly(blind, 0.0, 1.0, tr, true);   // last fix at 0.9 s, fresh until 1.2 s
  fly(blind, 1.0, 1.7, tr, false);  // the crowd unfixed at 1.21 s: in doubt from 1.71 s
  EXPECT_FALSE(blind.cameras_doubted());
  fly(blind, 1.7, 2.7, tr, false);
  EXPECT_TRUE(blind.cameras_doubted());
  EXPECT_EQ(blind.failsafe(), Failsafe::kNone) << "in doubt: not lost yet";
  fly(blind, 2.7, 2.8, tr, false);
  EXPECT_EQ(blind.failsafe(), Failsafe::kCamerasLost);
  EXPECT_NEAR(blind.failsafe_t_s(), 1.21 + 0.5 + 1.0, 0.015);
  EXPECT_EQ(blind.cameras_doubts(), 1);
  EXPECT_EQ(to_string(Failsafe::kCamerasLost), "cameras lost");

  // In doubt, then a fix arrives: the doubt ends, nothing is lost.
  HealthMonitor back(params());
  tr = tracks(2, 0.0);
  fly(back, 0.0, 1.0, tr, true);
  fly(back, 1.0, 2.2, tr, false);
  EXPECT_TRUE(back.cameras_doubted());
  fly(back, 2.2, 6.0, tr, true);
  EXPECT_FALSE(back.cameras_doubted());
  EXPECT_EQ(back.failsafe(), Failsafe::kNone);
  EXPECT_EQ(back.cameras_doubts(), 1);

  // Markers without a fix (a decoder that cannot read them for a while) keep the doubt, never the
  // verdict; once they are gone too, 1 s later, the cameras are lost.
  HealthMonitor unread(params());
  tr = tracks(2, 0.0);
  fly(unread, 0.0, 1.0, tr, true);
  SensorFrame g;
  for (double t = 1.0; t < 6.0 - 1e-9; t += 0.01) {
    g.t_s = t;
    unread.update({.frame = g, .tracks = tr, .confirm_hits = 3, .markers = 4});
  }
  EXPECT_TRUE(unread.cameras_doubted());
  EXPECT_EQ(unread.failsafe(), Failsafe::kNone);
  fly(unread, 6.0, 6.95, tr, false);
  EXPECT_EQ(unread.failsafe(), Failsafe::kNone) << "0.95 s without a marker";
  fly(unread, 6.95, 7.1, tr, false);
  EXPECT_EQ(unread.failsafe(), Failsafe::kCamerasLost);

  // Late cameras (fixes 0.5 s old, the latency fault) still see: no doubt.
  HealthMonitor late(params());
  tr = tracks(3, 0.0);
  fly(late, 0.0, 1.0, tr, true);
  fly(late, 1.0, 10.0, tr, true, 0.5);
  EXPECT_EQ(late.cameras_doubts(), 0);
  EXPECT_EQ(late.failsafe(), Failsafe::kNone);

  // They leave the view one by one: no doubt.
  HealthMonitor leaving(params());
  tr = tracks(3, 0.0);
  fly(leaving, 0.0, 1.0, tr, true);
  for (int gone = 1; gone <= 3; ++gone) {
    tr.pop_back();
    fly(leaving, gone * 1.0, gone * 1.0 + 1.0, tr, true);
  }
  fly(leaving, 4.0, 9.0, tr, false);
  EXPECT_EQ(leaving.cameras_doubts(), 0);
  EXPECT_EQ(leaving.failsafe(), Failsafe::kNone);

  // Without UVDAR (confirm_hits 0), nothing is checked.
  HealthMonitor none(params());
  SensorFrame f;
  for (int k = 0; k < 500; ++k) {
    f.t_s = 0.01 * k;
    none.update({.frame = f});
  }
  EXPECT_EQ(none.failsafe(), Failsafe::kNone);
}

TEST(HealthMonitor, ThePositionIsLostOnceDeadReckoningCanDriftPastTheBound) {
  // At the last fix the estimate's velocity std is 0.2 m/s and its accelerometer-bias std 0.02 m/s²:
  // 0.2 t + 0.01 t² reaches 1 m at t = 4.14 s.
  flight::EstimatorState e;
  for (auto& a : e.axis) {
    a.P.setZero();
    a.P(1, 1) = 0.2 * 0.2;
    a.P(3, 3) = 0.02 * 0.02;
  }
  e.axis[0].P(1, 1) = 0.1 * 0.1;  // The worse axis counts.
  HealthMonitor h(params());
  SensorFrame f;
  f.t_s = 10.0;
  f.flight.gnss_fresh = true;
  h.update({.frame = f, .estimator = &e});
  f.flight.gnss_fresh = false;
  for (double t = 10.01; t < 14.1; t += 0.01) {
    f.t_s = t;
    h.update({.frame = f, .estimator = &e});
  }
  EXPECT_EQ(h.failsafe(), Failsafe::kNone) << "4.1 s";
  for (double t = 14.1; t < 14.2; t += 0.01) {
    f.t_s = t;
    h.update({.frame = f, .estimator = &e});
  }
  EXPECT_EQ(h.failsafe(), Failsafe::kPositionLost);
  EXPECT_NEAR(h.failsafe_t_s(), 14.14, 0.011);
  // Without the estimator (the kinematic level) there is no position to lose.
  HealthMonitor k(params());
  for (double t = 0.0; t < 30.0; t += 0.5) {
    f.t_s = t;
    k.update({.frame = f});
  }
  EXPECT_EQ(k.failsafe(), Failsafe::kNone);
  EXPECT_EQ(to_string(Failsafe::kPositionLost), "position lost");
  EXPECT_EQ(to_string(Failsafe::kLaserLost), "laser lost");
}

}  // namespace
}  // namespace uvswarm::agent
