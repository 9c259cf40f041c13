// The random forest generator: every placed trunk respects the spec (rectangle, radius range,
// spacing, keep-out areas), the result is a pure function of (spec, seed), and `requested` is
// round(density * area).
#include <gtest/gtest.h>

#include <cmath>

#include "uvswarm/world/random.hpp"
#include "uvswarm/world/world.hpp"

namespace uvswarm::world {
namespace {

ForestSpec sample_spec() {
  ForestSpec spec;
  spec.min_W = {-10.0, -5.0};
  spec.max_W = {20.0, 25.0};
  spec.density_per_m2 = 0.05;  // 45 trunks in 900 m^2: room enough at 3 m spacing.
  spec.min_spacing_m = 3.0;
  spec.radius_min_m = 0.15;
  spec.radius_max_m = 0.35;
  spec.height_m = 12.0;
  spec.keep_out = {{{0.0, 0.0}, 4.0}, {{15.0, 20.0}, 2.5}};
  return spec;
}

bool same_trunks(const Forest& a, const Forest& b) {
  if (a.trunks.size() != b.trunks.size()) return false;
  for (std::size_t i = 0; i < a.trunks.size(); ++i)
    if (a.trunks[i].center_W != b.trunks[i].center_W || a.trunks[i].radius_m != b.trunks[i].radius_m ||
        a.trunks[i].height_m != b.trunks[i].height_m)
      return false;
  return true;
}

TEST(Forest, RequestedIsTheRoundedDensityTimesArea) {
  ForestSpec spec = sample_spec();
  EXPECT_EQ(generate_forest(spec, 1).requested, 45);  // 0.05 * 30 * 30
  spec.min_W = {0.0, 0.0};
  spec.max_W = {10.0, 10.0};
  spec.keep_out.clear();
  spec.density_per_m2 = 0.034;  // 3.4 -> 3
  EXPECT_EQ(generate_forest(spec, 1).requested, 3);
  spec.density_per_m2 = 0.036;  // 3.6 -> 4
  EXPECT_EQ(generate_forest(spec, 1).requested, 4);
  spec.density_per_m2 = 0.004;  // 0.4 -> 0: no trunk at all
  const Forest none = generate_forest(spec, 1);
  EXPECT_EQ(none.requested, 0);
  EXPECT_TRUE(none.trunks.empty());
}

TEST(Forest, EveryTrunkRespectsTheSpec) {
  const ForestSpec spec = sample_spec();
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Forest f = generate_forest(spec, seed);
    // Sparse enough that dart throwing always reaches the request.
    EXPECT_EQ(static_cast<int>(f.trunks.size()), f.requested);
    for (std::size_t i = 0; i < f.trunks.size(); ++i) {
      const Cylinder& c = f.trunks[i];
      // Centre inside the rectangle.
      EXPECT_GE(c.center_W.x(), spec.min_W.x());
      EXPECT_LE(c.center_W.x(), spec.max_W.x());
      EXPECT_GE(c.center_W.y(), spec.min_W.y());
      EXPECT_LE(c.center_W.y(), spec.max_W.y());
      // Radius in range, height as given.
      EXPECT_GE(c.radius_m, spec.radius_min_m);
      EXPECT_LE(c.radius_m, spec.radius_max_m);
      EXPECT_EQ(c.height_m, spec.height_m);
      // The trunk's surface stays out of every keep-out disc.
      for (const KeepOut& k : spec.keep_out)
        EXPECT_GE((c.center_W - k.center_W).norm(), k.radius_m + c.radius_m)
            << "trunk " << i << " at " << c.center_W.transpose() << " enters a keep-out area";
      // Centre-to-centre spacing.
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_GE((c.center_W - f.trunks[j].center_W).norm(), spec.min_spacing_m) << "trunks " << j << ", " << i;
    }
  }
}

TEST(Forest, TrunksSpreadOverTheWholeRectangle) {
  // Uniform placement: each half of the rectangle gets a fair share (45 trunks; a split worse
  // than 10/35 is far outside what a uniform placement gives).
  const ForestSpec spec = sample_spec();
  const Forest f = generate_forest(spec, 3);
  const double mid_x = 0.5 * (spec.min_W.x() + spec.max_W.x());
  int left = 0;
  for (const Cylinder& c : f.trunks) left += c.center_W.x() < mid_x ? 1 : 0;
  EXPECT_GT(left, 10);
  EXPECT_LT(left, static_cast<int>(f.trunks.size()) - 10);
}

TEST(Forest, SameSeedSameForestOtherSeedOtherForest) {
  const ForestSpec spec = sample_spec();
  const Forest a = generate_forest(spec, 7);
  const Forest b = generate_forest(spec, 7);
  const Forest c = generate_forest(spec, 8);
  EXPECT_TRUE(same_trunks(a, b));
  EXPECT_FALSE(same_trunks(a, c));
  ASSERT_FALSE(a.trunks.empty());
  ASSERT_FALSE(c.trunks.empty());
  EXPECT_NE(a.trunks.front().center_W, c.trunks.front().center_W);
}

TEST(Forest, TooDenseForTheSpacingPlacesFewerThanRequested) {
  ForestSpec spec;
  spec.min_W = {0.0, 0.0};
  spec.max_W = {10.0, 10.0};
  spec.density_per_m2 = 1.0;  // 100 requested; at 3 m spacing at most ~16 fit.
  spec.min_spacing_m = 3.0;
  const Forest f = generate_forest(spec, 1);
  EXPECT_EQ(f.requested, 100);
  EXPECT_GT(f.trunks.size(), 0u);
  EXPECT_LT(f.trunks.size(), 20u);
  for (std::size_t i = 0; i < f.trunks.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GE((f.trunks[i].center_W - f.trunks[j].center_W).norm(), spec.min_spacing_m);
  // Still deterministic.
  EXPECT_TRUE(same_trunks(f, generate_forest(spec, 1)));
}

TEST(Forest, AKeepOutCoveringEverythingLeavesNoTrunk) {
  ForestSpec spec;
  spec.min_W = {0.0, 0.0};
  spec.max_W = {10.0, 10.0};
  spec.keep_out = {{{5.0, 5.0}, 10.0}};  // Covers the whole square.
  const Forest f = generate_forest(spec, 1);
  EXPECT_EQ(f.requested, 5);
  EXPECT_TRUE(f.trunks.empty());
}

TEST(Forest, NearestObstacleDistanceMeasuresToTheSurface) {
  World w;
  EXPECT_TRUE(std::isinf(nearest_obstacle_distance(w, {0, 0, 1})));
  w.cylinders.push_back({{3.0, 0.0}, 0.5, 10.0});
  w.walls.push_back({{-4.0, -5.0}, {-4.0, 5.0}, 0.4, 10.0});
  EXPECT_NEAR(nearest_obstacle_distance(w, {0, 0, 1}), 2.5, 1e-12);   // Trunk surface at x = 2.5.
  EXPECT_NEAR(nearest_obstacle_distance(w, {-2, 0, 1}), 1.8, 1e-12);  // Wall face at x = -3.8.
}

// The darts are checked against the trunks of the neighbouring cells only (since fuzz_scenario found
// forest_3 at density 1.23, 4 m spacing taking seconds: 380 000 darts each against every trunk); the
// forest is the one that checking every trunk gives, dart for dart.
TEST(Forest, CrowdedForestIsTheOneCheckingEveryTrunkGives) {
  ForestSpec spec;
  spec.min_W = {-39.0, -2.0};
  spec.max_W = {4.0, 34.0};
  spec.density_per_m2 = 1.23;
  spec.min_spacing_m = 4.0;
  spec.radius_min_m = 0.1;
  spec.radius_max_m = 0.25;
  spec.height_m = 10.0;
  spec.keep_out = {{{0.0, 10.0}, 6.0}};
  const Forest f = generate_forest(spec, 5);
  Forest every;
  every.requested = f.requested;
  Rng rng(5, 0, kStreamForest);
  const Vec2 size = spec.max_W - spec.min_W;
  for (int a = 0; a < 200 * every.requested && static_cast<int>(every.trunks.size()) < every.requested; ++a) {
    const Vec2 c{spec.min_W.x() + rng.uniform() * size.x(), spec.min_W.y() + rng.uniform() * size.y()};
    const double r = spec.radius_min_m + rng.uniform() * (spec.radius_max_m - spec.radius_min_m);
    bool ok = (c - spec.keep_out[0].center_W).norm() >= spec.keep_out[0].radius_m + r;
    for (const Cylinder& t : every.trunks) ok = ok && (c - t.center_W).norm() >= spec.min_spacing_m;
    if (ok) every.trunks.push_back({c, r, spec.height_m});
  }
  EXPECT_EQ(f.requested, 1904);  // 1.23 * 43 * 36
  EXPECT_GT(f.trunks.size(), 60u) << "crowded: pairs at the spacing across cells";
  EXPECT_TRUE(same_trunks(f, every));
}

}  // namespace
}  // namespace uvswarm::world
