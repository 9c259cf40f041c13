// LED layouts: the built-in quadrotor and hexarotor against REFERENCE §2 and the paper's airframe,
// the emission model, markers, the layout files in config/leds/ (equal to the built-ins), and the
// loader's located error messages.
#include "uvswarm/uvdar/led_layout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../world/test_files.hpp"

namespace uvswarm::uvdar {
namespace {

using test::error_of;
using test::ScratchDir;

constexpr double kDeg = M_PI / 180.0;

// Yaw of a horizontal vector, deg in [0, 360).
double yaw_deg(const Vec3& v) {
  const double a = std::atan2(v.y(), v.x()) / kDeg;
  return a < 0.0 ? a + 360.0 : a;
}

// Smallest difference between two angles, deg.
double angle_diff_deg(double a, double b) { return std::abs(std::remainder(a - b, 360.0)); }

// The two layouts are equal: same name, cone, exponent, body and LEDs (positions to 1 nm: the
// files write 12 decimals; axes to 1e-12).
void expect_same_layout(const LedLayout& a, const LedLayout& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_NEAR(a.cone_half_angle_rad, b.cone_half_angle_rad, 1e-12);
  EXPECT_DOUBLE_EQ(a.falloff_exponent, b.falloff_exponent);
  EXPECT_DOUBLE_EQ(a.body_radius_m, b.body_radius_m);
  ASSERT_EQ(a.leds.size(), b.leds.size());
  for (std::size_t i = 0; i < a.leds.size(); ++i) {
    EXPECT_LT((a.leds[i].p_B - b.leds[i].p_B).norm(), 1e-9) << "LED " << i;
    EXPECT_LT((a.leds[i].axis_B - b.leds[i].axis_B).norm(), 1e-12) << "LED " << i;
  }
}

// ---- Built-in layouts ---------------------------------------------------------------------------

TEST(LedLayout, QuadrotorHasAPairAtEachArmEndOfReference) {
  const LedLayout q = quadrotor_layout();
  EXPECT_EQ(q.name, "quadrotor");
  ASSERT_EQ(q.leds.size(), 8u);
  EXPECT_NEAR(q.cone_half_angle_rad, 60.0 * kDeg, 1e-12);  // ~120 deg cone
  const double arm_yaws_deg[] = {45.0, 135.0, 225.0, 315.0};
  for (int arm = 0; arm < 4; ++arm) {
    for (int k = 0; k < 2; ++k) {
      const Led& led = q.leds[static_cast<std::size_t>(2 * arm + k)];
      // Position (+-0.1732, +-0.1732, 0), 0.245 m from the centre, on the arm's yaw.
      EXPECT_NEAR(std::abs(led.p_B.x()), 0.1732, 1e-12);
      EXPECT_NEAR(std::abs(led.p_B.y()), 0.1732, 1e-12);
      EXPECT_EQ(led.p_B.z(), 0.0);
      EXPECT_NEAR(yaw_deg(led.p_B), arm_yaws_deg[arm], 1e-9);
      // Axis: horizontal unit vector at the arm's yaw -45 deg (first) and +45 deg (second).
      EXPECT_NEAR(led.axis_B.norm(), 1.0, 1e-12);
      EXPECT_NEAR(led.axis_B.z(), 0.0, 1e-12);
      EXPECT_NEAR(angle_diff_deg(yaw_deg(led.axis_B), arm_yaws_deg[arm] + (k == 0 ? -45.0 : 45.0)), 0.0, 1e-9);
    }
    // The two LEDs of a pair are 90 deg apart.
    const auto& a = q.leds[static_cast<std::size_t>(2 * arm)].axis_B;
    const auto& b = q.leds[static_cast<std::size_t>(2 * arm + 1)].axis_B;
    EXPECT_NEAR(a.dot(b), 0.0, 1e-12);
  }
  // One marker per arm end, in arm order.
  const auto markers = q.marker_points_B();
  ASSERT_EQ(markers.size(), 4u);
  for (const Vec3& m : markers) EXPECT_NEAR(m.norm(), 0.1732 * std::sqrt(2.0), 1e-12);
}

TEST(LedLayout, Hexarotor550HasAPairAtEachOfSixArmEnds) {
  const LedLayout h = hexarotor550_layout();
  EXPECT_EQ(h.name, "hexarotor550");
  ASSERT_EQ(h.leds.size(), 12u);
  for (int arm = 0; arm < 6; ++arm) {
    const double arm_yaw = 30.0 + 60.0 * arm;
    for (int k = 0; k < 2; ++k) {
      const Led& led = h.leds[static_cast<std::size_t>(2 * arm + k)];
      EXPECT_NEAR(led.p_B.head<2>().norm(), 0.275, 1e-12);
      EXPECT_EQ(led.p_B.z(), 0.0);
      EXPECT_NEAR(angle_diff_deg(yaw_deg(led.p_B), arm_yaw), 0.0, 1e-9);
      EXPECT_NEAR(led.axis_B.norm(), 1.0, 1e-12);
      EXPECT_NEAR(led.axis_B.z(), 0.0, 1e-12);
      EXPECT_NEAR(angle_diff_deg(yaw_deg(led.axis_B), arm_yaw + (k == 0 ? -30.0 : 30.0)), 0.0, 1e-9);
    }
  }
  EXPECT_EQ(h.marker_points_B().size(), 6u);
}

// ---- Emission model and markers ----------------------------------------------------------------

TEST(LedLayout, RelativeIntensityIsCosPowerInsideTheConeOnly) {
  LedLayout l = quadrotor_layout();  // 60 deg cone, exponent 1
  EXPECT_DOUBLE_EQ(l.relative_intensity(1.0), 1.0);
  EXPECT_DOUBLE_EQ(l.relative_intensity(std::cos(30.0 * kDeg)), std::cos(30.0 * kDeg));
  EXPECT_NEAR(l.relative_intensity(std::cos(59.9 * kDeg)), std::cos(59.9 * kDeg), 1e-15);
  EXPECT_EQ(l.relative_intensity(std::cos(60.1 * kDeg)), 0.0);  // outside the cone
  EXPECT_EQ(l.relative_intensity(0.0), 0.0);
  EXPECT_EQ(l.relative_intensity(-0.5), 0.0);  // behind the LED
  l.falloff_exponent = 2.0;
  EXPECT_NEAR(l.relative_intensity(0.8), 0.64, 1e-15);
  l.falloff_exponent = 0.0;  // flat inside the cone
  EXPECT_DOUBLE_EQ(l.relative_intensity(0.9), 1.0);
  EXPECT_EQ(l.relative_intensity(0.1), 0.0);
  // A 90 deg cone: everything in front, nothing at or behind 90 deg.
  l.cone_half_angle_rad = M_PI / 2.0;
  EXPECT_DOUBLE_EQ(l.relative_intensity(0.01), 1.0);
  EXPECT_EQ(l.relative_intensity(0.0), 0.0);
}

TEST(LedLayout, LedsWithinOneCentimetreAreOneMarker) {
  LedLayout l;
  l.leds = {{Vec3(1.0, 0.0, 0.0), Vec3::UnitX()},
            {Vec3(1.0, 0.009, 0.0), Vec3::UnitY()},  // 9 mm away: same marker
            {Vec3(1.0, 0.02, 0.0), Vec3::UnitX()},   // 2 cm: a new one
            {Vec3(1.0, 0.0, 0.0), -Vec3::UnitY()}};
  const auto m = l.marker_points_B();
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], Vec3(1.0, 0.0, 0.0));  // first appearance
  EXPECT_EQ(m[1], Vec3(1.0, 0.02, 0.0));
}

// ---- Layout files --------------------------------------------------------------------------------

TEST(LedLayoutFile, ConfigFilesEqualTheBuiltIns) {
  const std::string dir = UVSWARM_SOURCE_DIR "/config/leds/";
  expect_same_layout(load_led_layout(dir + "quadrotor.yaml"), quadrotor_layout());
  expect_same_layout(load_led_layout(dir + "hexarotor550.yaml"), hexarotor550_layout());
}

TEST(LedLayoutFile, ReadsValuesAndDefaults) {
  ScratchDir dir;
  const std::string path = dir.write("tri.yaml",
                                     "name: tri\n"
                                     "cone_half_angle_deg: 45\n"
                                     "falloff_exponent: 2.5\n"
                                     "body_radius_m: 0.1\n"
                                     "leds:\n"
                                     "  - {position_m: [0.2, 0.0, 0.01], yaw_deg: 0, pitch_deg: 0}\n"
                                     "  - {position_m: [-0.1, 0.17, 0.0], yaw_deg: 90, pitch_deg: 30}\n"
                                     "  - position_m: [-0.1, -0.17, 0.0]\n");
  const LedLayout l = load_led_layout(path);
  EXPECT_EQ(l.name, "tri");
  EXPECT_NEAR(l.cone_half_angle_rad, 45.0 * kDeg, 1e-15);
  EXPECT_EQ(l.falloff_exponent, 2.5);
  EXPECT_EQ(l.body_radius_m, 0.1);
  ASSERT_EQ(l.leds.size(), 3u);
  EXPECT_EQ(l.leds[0].p_B, Vec3(0.2, 0.0, 0.01));
  EXPECT_LT((l.leds[0].axis_B - Vec3::UnitX()).norm(), 1e-15);
  EXPECT_LT((l.leds[1].axis_B - Vec3(0.0, std::cos(30 * kDeg), std::sin(30 * kDeg))).norm(), 1e-15);
  EXPECT_LT((l.leds[2].axis_B - Vec3::UnitX()).norm(), 1e-15);  // yaw and pitch default to 0

  // Only the LEDs given: name from the file's stem, 60 deg, exponent 1, 0.15 m body.
  const std::string minimal = dir.write("solo.yaml", "leds:\n  - {position_m: [0.3, 0, 0]}\n");
  const LedLayout m = load_led_layout(minimal);
  EXPECT_EQ(m.name, "solo");
  EXPECT_NEAR(m.cone_half_angle_rad, 60.0 * kDeg, 1e-15);
  EXPECT_EQ(m.falloff_exponent, 1.0);
  EXPECT_EQ(m.body_radius_m, 0.15);
}

TEST(LedLayoutFile, UnknownKeysAreLocated) {
  ScratchDir dir;
  const std::string top = dir.write("top.yaml",
                                    "name: x\n"
                                    "leds:\n"
                                    "  - {position_m: [0.2, 0, 0]}\n"
                                    "colour: violet\n");
  EXPECT_EQ(error_of([&] { load_led_layout(top); }), top + ":4:1: unknown key 'colour'");

  // Inside an LED, with a hint for a near miss.
  const std::string line = "  - {position_m: [0.2, 0, 0], yaw_dg: 10}";
  const std::string inner = dir.write("inner.yaml", "leds:\n" + line + "\n");
  const std::string col = std::to_string(line.find("yaw_dg") + 1);
  EXPECT_EQ(error_of([&] { load_led_layout(inner); }),
            inner + ":2:" + col + ": unknown key 'leds.0.yaw_dg' (did you mean 'leds.0.yaw_deg'?)");
}

TEST(LedLayoutFile, NeedsAtLeastOneLed) {
  ScratchDir dir;
  const std::string hint = "the layout needs at least one LED in 'leds' (e.g. - {position_m: [0.17, 0.17, 0], yaw_deg: 0})";
  const std::string empty = dir.write("empty.yaml", "name: none\nleds: []\n");
  EXPECT_EQ(error_of([&] { load_led_layout(empty); }), empty + ":2:7: " + hint);
  const std::string missing = dir.write("missing.yaml", "name: none\n");
  EXPECT_EQ(error_of([&] { load_led_layout(missing); }), missing + ":1:1: " + hint);
  const std::string no_position = dir.write("nopos.yaml", "leds:\n  - {yaw_deg: 10}\n");
  EXPECT_EQ(error_of([&] { load_led_layout(no_position); }),
            no_position + ":2:5: 'leds.0.position_m' is required ([x, y, z] in m)");
}

TEST(LedLayoutFile, RejectsBadValues) {
  ScratchDir dir;
  const std::string wide = dir.write("wide.yaml", "cone_half_angle_deg: 95\nleds:\n  - {position_m: [0.2, 0, 0]}\n");
  EXPECT_EQ(error_of([&] { load_led_layout(wide); }), wide + ":1:22: 'cone_half_angle_deg' must be in (0, 90], got 95");
  const std::string zero = dir.write("zero.yaml", "cone_half_angle_deg: 0\nleds:\n  - {position_m: [0.2, 0, 0]}\n");
  EXPECT_EQ(error_of([&] { load_led_layout(zero); }), zero + ":1:22: 'cone_half_angle_deg' must be in (0, 90], got 0");
  const std::string exponent = dir.write("exp.yaml", "falloff_exponent: -1\nleds:\n  - {position_m: [0.2, 0, 0]}\n");
  EXPECT_EQ(error_of([&] { load_led_layout(exponent); }), exponent + ":1:19: 'falloff_exponent' must be >= 0, got -1");
  // Errors inside an LED point at the value (column of its first character).
  const std::string short_line = "  - {position_m: [0.2, 0]}";
  const std::string position = dir.write("pos.yaml", "leds:\n" + short_line + "\n");
  EXPECT_EQ(error_of([&] { load_led_layout(position); }),
            position + ":2:" + std::to_string(short_line.find('[') + 1) + ": 'leds.0.position_m' must be a list [x, y, z]");
  const std::string pitch_line = "  - {position_m: [0.2, 0, 0], pitch_deg: 91}";
  const std::string pitch = dir.write("pitch.yaml", "leds:\n" + pitch_line + "\n");
  EXPECT_EQ(error_of([&] { load_led_layout(pitch); }),
            pitch + ":2:" + std::to_string(pitch_line.find("91") + 1) + ": 'leds.0.pitch_deg' must be in [-90, 90], got 91");
  const std::string path = (dir.path() / "nope.yaml").string();
  EXPECT_EQ(error_of([&] { load_led_layout(path); }), path + ":1:1: cannot read the file (no such file)");
}

TEST(LedLayoutFile, ByNameGivesBuiltInsOrAFile) {
  expect_same_layout(led_layout_by_name("quadrotor"), quadrotor_layout());
  expect_same_layout(led_layout_by_name("hexarotor550"), hexarotor550_layout());
  expect_same_layout(led_layout_by_name(UVSWARM_SOURCE_DIR "/config/leds/quadrotor.yaml"), quadrotor_layout());
  EXPECT_EQ(error_of([] { led_layout_by_name("octorotor"); }),
            "octorotor:1:1: no such LED layout: not a built-in one (quadrotor, hexarotor550) and no such file");
}

TEST(LedLayout, YawSymmetryOrderOfTheBuiltInsAndOfABrokenOne) {
  EXPECT_EQ(quadrotor_layout().yaw_symmetry_order(), 4);
  EXPECT_EQ(hexarotor550_layout().yaw_symmetry_order(), 6);
  LedLayout odd = quadrotor_layout();
  const Vec3 a = odd.leds[0].axis_B;  // One LED turned by 0.2 rad.
  odd.leds[0].axis_B = Vec3(std::cos(0.2) * a.x() - std::sin(0.2) * a.y(), std::sin(0.2) * a.x() + std::cos(0.2) * a.y(), a.z());
  EXPECT_EQ(odd.yaw_symmetry_order(), 1);
}

}  // namespace
}  // namespace uvswarm::uvdar
