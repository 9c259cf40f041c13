// Unit tests of src/uvswarm/lidar/extraction: circles and segments from synthetic scans (cast by the
// scanner model with its noise), precision and recall over random trunks, the fit against the
// L/sqrt(3) rule, merging, neighbors' bodies, the ground under a tilted plane, and garbage scans.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "uvswarm/lidar/extraction.hpp"
#include "uvswarm/lidar/scanner.hpp"
#include "uvswarm/world/random.hpp"

namespace {

using namespace uvswarm::lidar;  // NOLINT: the module under test.
using uvswarm::geometry::Cylinder;
using uvswarm::geometry::Wall;
using uvswarm::world::Rng;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// A scan of trunks, walls, bodies and the ground from `pose`, with the default noise (RPLiDAR A3).
struct Scene {
  std::vector<Cylinder> trunks;
  std::vector<Wall> walls;
  std::vector<Vec3> bodies_W;
  ScannerParams params;
  LaserScan scan(const ScanPose& pose, Rng& rng) const {
    const Scanner scanner(params);
    LaserScan s;
    scanner.init_scan(s);
    auto cast = scanner.begin(pose, s.ranges_m);
    for (const auto& t : trunks) cast.add(t);
    for (const auto& w : walls) cast.add(w);
    for (const auto& b : bodies_W) cast.add_body(b, 0.3, 0.25);
    cast.add_ground();
    measure(params, rng, s.ranges_m);
    s.fresh = true;
    s.roll_rad = pose.roll_rad;
    s.pitch_rad = pose.pitch_rad;
    return s;
  }
};

TEST(Extraction, OneTrunkIsOneFittedCircle) {
  Scene scene;
  scene.trunks = {{{4.0, 1.0}, 0.3, 20.0}};
  Rng rng(1, 0, 4);
  Extractor ex;
  const auto& st = ex.extract(scene.scan({{0, 0, 2}, 0, 0, 0}, rng), 2.0, {});
  EXPECT_FALSE(st.garbage);
  ASSERT_EQ(ex.circles().size(), 1u);
  EXPECT_TRUE(ex.segments().empty());
  const auto& c = ex.circles()[0];
  EXPECT_TRUE(c.fitted);
  EXPECT_NEAR(c.c_H.x(), 4.0, 0.03);  // sigma 0.01 m over ~100 points
  EXPECT_NEAR(c.c_H.y(), 1.0, 0.03);
  EXPECT_NEAR(c.radius_m, 0.3, 0.03);
  EXPECT_EQ(c.c_H.z(), 0.0);
  // Its points: labelled, and on its circle.
  int labelled = 0;
  for (std::size_t i = 0; i < ex.points().size(); ++i) {
    if (ex.labels()[i].kind != PointLabel::kCircle) continue;
    ++labelled;
    EXPECT_NEAR((ex.points()[i].p_H - c.c_H.head<2>()).norm(), c.radius_m, 0.05);
  }
  EXPECT_EQ(labelled, c.points);
  EXPECT_GT(c.points, 30);  // 2 asin(0.3 / 4.12) / (2 pi / 1600) = 37 beams, less the dropouts
}

TEST(Extraction, HeadingFrameFollowsTheYaw) {
  Scene scene;
  scene.trunks = {{{0.0, 5.0}, 0.2, 20.0}};  // North; UAV heading north: the trunk is ahead in H.
  Rng rng(2, 0, 4);
  Extractor ex;
  ex.extract(scene.scan({{0, 0, 2}, M_PI / 2, 0, 0}, rng), 2.0, {});
  ASSERT_EQ(ex.circles().size(), 1u);
  EXPECT_NEAR(ex.circles()[0].c_H.x(), 5.0, 0.05);
  EXPECT_NEAR(ex.circles()[0].c_H.y(), 0.0, 0.05);
}

TEST(Extraction, WallIsOneSegmentWithItsNormalAndNearestPoint) {
  Scene scene;
  scene.walls = {{{3.0, -4.0}, {3.0, 4.0}, 0.2, 20.0}};  // Face at x = 2.9.
  Rng rng(3, 0, 4);
  Extractor ex;
  ex.extract(scene.scan({{0, 0, 2}, 0, 0, 0}, rng), 2.0, {});
  ASSERT_EQ(ex.segments().size(), 1u);
  const auto& s = ex.segments()[0];
  EXPECT_NEAR(s.n_H.x(), -1.0, 1e-3);  // From the wall toward the UAV.
  EXPECT_NEAR(s.p_nearest_H.x(), 2.9, 0.01);
  EXPECT_NEAR(s.p_nearest_H.y(), 0.0, 0.05);
  // End points at the face's ends (the rounded ends may add up to a thickness/2).
  EXPECT_NEAR(std::min(s.a_H.y(), s.b_H.y()), -4.0, 0.2);
  EXPECT_NEAR(std::max(s.a_H.y(), s.b_H.y()), 4.0, 0.2);
  EXPECT_LT(s.rms_m, 0.02);
  for (const auto& c : ex.circles()) EXPECT_LT(c.radius_m, 0.2) << "only the wall's rounded ends may be circles";
}

TEST(Extraction, CornerSplitsIntoTwoSegments) {
  Scene scene;
  scene.walls = {{{4.0, -3.0}, {4.0, 2.0}, 0.1, 20.0}, {{4.0, 2.0}, {-1.0, 2.0}, 0.1, 20.0}};
  Rng rng(4, 0, 4);
  Extractor ex;
  ex.extract(scene.scan({{0, 0, 2}, 0, 0, 0}, rng), 2.0, {});
  ASSERT_EQ(ex.segments().size(), 2u);
  int facing_x = 0, facing_y = 0;
  for (const auto& s : ex.segments()) {
    if (std::abs(s.n_H.x() + 1.0) < 0.01) ++facing_x;
    if (std::abs(s.n_H.y() + 1.0) < 0.01) ++facing_y;
  }
  EXPECT_EQ(facing_x, 1);
  EXPECT_EQ(facing_y, 1);
}

TEST(Extraction, SegmentsSplitByDropoutsMerge) {
  // A wall with 6 consecutive beams lost in its middle: two groups, one segment after merging.
  Scene scene;
  scene.walls = {{{3.0, -4.0}, {3.0, 4.0}, 0.2, 20.0}};
  scene.params.sigma_m = 0.0;
  scene.params.dropout = 0.0;
  Rng rng(5, 0, 4);
  LaserScan s = scene.scan({{0, 0, 2}, 0, 0, 0}, rng);
  for (int k = 795; k < 801; ++k) s.ranges_m[k] = kNaN;
  Extractor ex;
  ex.extract(s, 2.0, {});
  ASSERT_EQ(ex.segments().size(), 1u);
  EXPECT_GT(ex.segments()[0].points, 400);
}

TEST(Extraction, GrazingWallStaysOneSegment) {
  // A wall 1.2 m to the side, seen up to 14 m away: points 0.5 m apart at the far end.
  Scene scene;
  scene.walls = {{{-1.2, 4.0}, {-1.2, 14.0}, 0.3, 20.0}};
  Rng rng(6, 0, 4);
  Extractor ex;
  ex.extract(scene.scan({{0, 0, 2}, 0, 0, 0}, rng), 2.0, {});
  ASSERT_EQ(ex.segments().size(), 1u);
  EXPECT_GT(std::max(ex.segments()[0].a_H.y(), ex.segments()[0].b_H.y()), 12.5);
}

// Random trunks (0.1-0.35 m, >= 3 m apart) around the UAV: recall and precision within 10 m.
TEST(Extraction, RandomForestsPrecisionAndRecall) {
  Rng rng(11, 0, 4);
  long truths = 0, found = 0, outputs = 0, good = 0;
  double fit_err = 0, chord_err = 0;
  long fit_n = 0, chord_n = 0;
  ExtractorParams chord_params;
  chord_params.circle_method = CircleMethod::kChord;
  Extractor ex, chord(chord_params);
  for (int trial = 0; trial < 40; ++trial) {
    Scene scene;
    while (scene.trunks.size() < 20) {
      const Vec2 c(-12 + 24 * rng.uniform(), -12 + 24 * rng.uniform());
      bool ok = c.norm() > 1.5;
      for (const auto& t : scene.trunks) ok = ok && (t.center_W - c).norm() > 3.0;
      if (ok) scene.trunks.push_back({c, 0.1 + 0.25 * rng.uniform(), 20.0});
    }
    const LaserScan s = scene.scan({{0, 0, 2}, 0, 0, 0}, rng);
    ex.extract(s, 2.0, {});
    chord.extract(s, 2.0, {});
    // Truth: trunks within 10 m not hidden behind others (>= 5 beams hit them).
    const Scanner scanner(ScannerParams{});
    for (const auto& t : scene.trunks) {
      if (t.center_W.norm() - t.radius_m > 10.0) continue;
      LaserScan alone, all;
      scanner.init_scan(alone);
      scanner.init_scan(all);
      scanner.begin({{0, 0, 2}, 0, 0, 0}, alone.ranges_m).add(t);
      {
        auto cast = scanner.begin({{0, 0, 2}, 0, 0, 0}, all.ranges_m);
        for (const auto& u : scene.trunks) cast.add(u);
      }
      int beams = 0;
      for (int k = 0; k < 1600; ++k) beams += alone.ranges_m[k] < kInf && alone.ranges_m[k] == all.ranges_m[k];
      if (beams < 5) continue;
      ++truths;
      auto match = [&](const std::vector<ExtractedCircle>& cs, double& err, long& n) {
        for (const auto& c : cs)
          if ((c.c_H.head<2>() - t.center_W).norm() < 0.2 && std::abs(c.radius_m - t.radius_m) < 0.1) {
            err += (c.c_H.head<2>() - t.center_W).norm();
            ++n;
            return true;
          }
        return false;
      };
      if (match(ex.circles(), fit_err, fit_n)) ++found;
      match(chord.circles(), chord_err, chord_n);
    }
    for (const auto& c : ex.circles()) {
      if (c.c_H.norm() - c.radius_m > 10.0 || c.points < 5) continue;
      ++outputs;
      for (const auto& t : scene.trunks)
        if ((c.c_H.head<2>() - t.center_W).norm() < 0.2 && std::abs(c.radius_m - t.radius_m) < 0.1) { ++good; break; }
    }
    EXPECT_TRUE(ex.segments().empty() || ex.segments().size() < 3) << "trial " << trial;
  }
  ASSERT_GT(truths, 200);
  EXPECT_GE(static_cast<double>(found) / truths, 0.95) << found << " / " << truths;
  EXPECT_GE(static_cast<double>(good) / outputs, 0.95) << good << " / " << outputs;
  // The least-squares fit beats obstacle_detector's L/sqrt(3) rule on trunks (its centre lies r/2
  // behind the chord's midpoint, the chord of a visible half circle passing near the true centre).
  ASSERT_GT(fit_n, 100);
  ASSERT_GT(chord_n, 50);
  EXPECT_LT(fit_err / fit_n, 0.02);
  EXPECT_LT(fit_err / fit_n, 0.5 * chord_err / chord_n) << "fit " << fit_err / fit_n << " chord " << chord_err / chord_n;
}

TEST(Extraction, TrackedNeighborsBodiesAreNotObstacles) {
  Scene scene;
  scene.trunks = {{{0.0, -4.0}, 0.25, 20.0}};
  scene.bodies_W = {{3.0, 0.0, 2.0}};
  Rng rng(7, 0, 4);
  const LaserScan s = scene.scan({{0, 0, 2}, 0, 0, 0}, rng);
  Extractor ex;
  ex.extract(s, 2.0, {});
  EXPECT_EQ(ex.circles().size(), 2u);  // Unknown neighbor: an obstacle.
  const std::vector<Vec3> estimates = {{3.3, 0.4, 0.2}};  // A noisy UVDAR estimate of it.
  const auto& st = ex.extract(s, 2.0, estimates);
  EXPECT_EQ(st.neighbor_groups, 1);
  ASSERT_EQ(ex.circles().size(), 1u);
  EXPECT_NEAR(ex.circles()[0].c_H.y(), -4.0, 0.05);  // The trunk stays.
  // An estimate far above (another altitude) explains nothing.
  ex.extract(s, 2.0, std::vector<Vec3>{{3.0, 0.0, 3.0}});
  EXPECT_EQ(ex.circles().size(), 2u);
}

TEST(Extraction, TiltedPlaneGroundIsDropped) {
  // Pitched 0.2 rad nose down at 1 m: the ground is a straight line 5 m ahead in the scan.
  Scene scene;
  Rng rng(8, 0, 4);
  const LaserScan s = scene.scan({{0, 0, 1}, 0, 0, 0.2}, rng);
  Extractor ex;
  const auto& st = ex.extract(s, 1.0, {});
  EXPECT_GT(st.ground, 500);
  EXPECT_TRUE(ex.segments().empty());
  EXPECT_TRUE(ex.circles().empty());
  // Without the height (no ground filter) the ground would be a wall.
  ex.extract(s, std::numeric_limits<double>::infinity(), {});
  EXPECT_FALSE(ex.segments().empty());
}

TEST(Extraction, TiltedPlaneStillSeesTrunksWhereTheyStand) {
  Scene scene;
  scene.trunks = {{{4.0, -1.0}, 0.3, 20.0}};
  Rng rng(9, 0, 4);
  Extractor ex;
  ex.extract(scene.scan({{0, 0, 3}, 0, 0.08, -0.06}, rng), 3.0, {});
  ASSERT_EQ(ex.circles().size(), 1u);
  EXPECT_NEAR(ex.circles()[0].c_H.x(), 4.0, 0.05);  // Hits projected on H's xy plane.
  EXPECT_NEAR(ex.circles()[0].c_H.y(), -1.0, 0.05);
}

LaserScan filled(float value) {
  LaserScan s;
  Scanner(ScannerParams{}).init_scan(s);
  std::fill(s.ranges_m.begin(), s.ranges_m.end(), value);
  return s;
}

TEST(Extraction, GarbageScansAreSurvivedAndFlagged) {
  Extractor ex;
  for (float v : {kNaN, 14.0f, 1e30f, -kInf, 0.0f, -3.0f}) {
    const auto& st = ex.extract(filled(v), 2.0, {});
    EXPECT_TRUE(st.garbage) << v;
    EXPECT_TRUE(ex.circles().empty() && ex.segments().empty()) << v;
    EXPECT_EQ(st.points, 0) << v;
  }
  // Open sky (+inf everywhere) is not garbage, just nothing.
  const auto& sky = ex.extract(filled(kInf), 2.0, {});
  EXPECT_FALSE(sky.garbage);
  EXPECT_EQ(sky.no_return, 1600);
  // Broken headers.
  LaserScan bad = filled(3.0f);
  bad.angle_increment_rad = 0.0;
  EXPECT_TRUE(ex.extract(bad, 2.0, {}).garbage);
  bad.angle_increment_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(ex.extract(bad, 2.0, {}).garbage);
  LaserScan empty;
  EXPECT_TRUE(ex.extract(empty, 2.0, {}).garbage);
  // Random garbage mixed into a real scan of one trunk: no crash, no obstacle from the NaNs.
  Scene scene;
  scene.trunks = {{{3.0, 0.0}, 0.3, 20.0}};
  Rng rng(10, 0, 4);
  for (int trial = 0; trial < 50; ++trial) {
    LaserScan s = scene.scan({{0, 0, 2}, 0, 0, 0}, rng);
    for (auto& r : s.ranges_m) {
      const double u = rng.uniform();
      if (u < 0.1) r = kNaN;
      else if (u < 0.15) r = -kInf;
      else if (u < 0.2) r = static_cast<float>(-100.0 * rng.uniform());
      else if (u < 0.25) r = 1e38f;
    }
    const auto& st = ex.extract(s, 2.0, {});
    EXPECT_FALSE(st.garbage);
    for (const auto& c : ex.circles()) {
      EXPECT_TRUE(c.c_H.allFinite() && std::isfinite(c.radius_m));
      EXPECT_LT((c.c_H.head<2>() - Vec2(3.0, 0.0)).norm(), 0.5) << "trial " << trial << ": an invented circle";
    }
    for (const auto& l : ex.segments()) EXPECT_TRUE(l.n_H.allFinite() && l.p_nearest_H.allFinite());
  }
}

TEST(Extraction, InsideATrunkIsGarbage) {
  Scene scene;
  scene.trunks = {{{0.0, 0.0}, 0.5, 20.0}};
  Rng rng(12, 0, 4);
  Extractor ex;
  const auto& st = ex.extract(scene.scan({{0, 0, 2}, 0, 0, 0}, rng), 2.0, {});
  EXPECT_TRUE(st.garbage);
  EXPECT_EQ(st.too_close + st.nan, 1600);  // 0 m everywhere (1 % dropouts: NaN)
  EXPECT_TRUE(ex.circles().empty() && ex.segments().empty());
}

}  // namespace
