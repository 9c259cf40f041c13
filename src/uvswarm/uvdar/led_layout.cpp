// LED layouts: the emission model, the built-in airframes and the layout file; see led_layout.hpp.
#include "uvswarm/uvdar/led_layout.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>

#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::uvdar {

namespace {

constexpr double kDeg = M_PI / 180.0;

// LEDs closer than this are one marker (their images merge), m.
constexpr double kMarkerMergeDistance_m = 0.01;

// The unit emission axis for a yaw (about z_B, from x_B) and a pitch (up from the x-y plane).
Vec3 axis_from_angles(double yaw_rad, double pitch_rad) {
  return {std::cos(pitch_rad) * std::cos(yaw_rad), std::cos(pitch_rad) * std::sin(yaw_rad), std::sin(pitch_rad)};
}

// An airframe with one LED pair at each arm end `arm_ends_B` (m, in B): the two LEDs of a pair sit at
// the arm end and point horizontally at the arm's yaw -half_spread and then +half_spread.
LedLayout arm_pairs(const std::string& name, const std::vector<Vec3>& arm_ends_B, double half_spread_deg) {
  LedLayout layout;
  layout.name = name;
  for (const Vec3& p_B : arm_ends_B) {
    const double arm_yaw_rad = std::atan2(p_B.y(), p_B.x());
    for (const double sign : {-1.0, +1.0})
      layout.leds.push_back({p_B, axis_from_angles(arm_yaw_rad + sign * half_spread_deg * kDeg, 0.0)});
  }
  return layout;
}

}  // namespace

double LedLayout::relative_intensity(double cos_off_axis) const {
  // Strictly inside the cone only; cos(cone) <= 0 for a 90 deg cone, so nothing behind the LED.
  if (!(cos_off_axis > std::cos(cone_half_angle_rad)) || cos_off_axis <= 0.0) return 0.0;
  const double c = std::min(cos_off_axis, 1.0);
  if (falloff_exponent == 1.0) return c;
  if (falloff_exponent == 0.0) return 1.0;
  return std::pow(c, falloff_exponent);
}

int LedLayout::yaw_symmetry_order() const {
  constexpr double kPositionTol_m = 1e-3, kAxisTol = 1e-6;
  for (int k = 12; k >= 2; --k) {
    const double a = 2.0 * std::numbers::pi / k, c = std::cos(a), s = std::sin(a);
    const auto rot = [&](const Vec3& v) { return Vec3(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()); };
    bool maps = true;
    for (const Led& led : leds) {
      const Vec3 p = rot(led.p_B), axis = rot(led.axis_B);
      bool found = false;
      for (const Led& other : leds)
        if ((other.p_B - p).norm() < kPositionTol_m && (other.axis_B - axis).norm() < kAxisTol) {
          found = true;
          break;
        }
      if (!found) {
        maps = false;
        break;
      }
    }
    if (maps) return k;
  }
  return 1;
}

std::vector<Vec3> LedLayout::marker_points_B() const {
  std::vector<Vec3> points;
  for (const Led& led : leds) {
    bool known = false;
    for (const Vec3& p : points)
      if ((p - led.p_B).norm() < kMarkerMergeDistance_m) {
        known = true;
        break;
      }
    if (!known) points.push_back(led.p_B);
  }
  return points;
}

LedLayout quadrotor_layout() {
  // REFERENCE §2: arm ends at (+-0.1732, +-0.1732, 0) m, arms at 45, 135, 225, 315 deg; the two
  // LEDs of a pair point 45 deg either side of the arm (90 deg apart).
  constexpr double a = 0.1732;
  return arm_pairs("quadrotor", {{a, a, 0.0}, {-a, a, 0.0}, {-a, -a, 0.0}, {a, -a, 0.0}}, 45.0);
}

LedLayout hexarotor550_layout() {
  // Arm ends 0.275 m from the centre at 30, 90, ..., 330 deg; LEDs at the arm's yaw -+ 30 deg.
  constexpr double arm_m = 0.275;
  std::vector<Vec3> ends;
  for (int k = 0; k < 6; ++k) {
    const double yaw_rad = (30.0 + 60.0 * k) * kDeg;
    ends.emplace_back(arm_m * std::cos(yaw_rad), arm_m * std::sin(yaw_rad), 0.0);
  }
  return arm_pairs("hexarotor550", ends, 30.0);
}

LedLayout load_led_layout(const std::string& path) {
  const YAML::Node root = world::load_yaml_file(path);
  auto source = std::make_shared<world::YamlSource>();
  source->file = path;
  world::MapReader r(root, "", source);

  LedLayout layout;
  layout.name = r.text("name", std::filesystem::path(path).stem().string());
  layout.cone_half_angle_rad = r.number("cone_half_angle_deg", 60.0, 0.0, 90.0, /*min_exclusive=*/true) * kDeg;
  layout.falloff_exponent = r.number("falloff_exponent", 1.0, 0.0);
  layout.body_radius_m = r.number("body_radius_m", 0.15, 0.0);

  // The LEDs: each a map with a required position and an optional axis.
  std::vector<world::MapReader> items = r.map_list("leds");
  if (items.empty())
    r.fail(root["leds"].IsDefined() ? "leds" : "",
           "the layout needs at least one LED in 'leds' (e.g. - {position_m: [0.17, 0.17, 0], yaw_deg: 0})");
  for (world::MapReader& item : items) {
    if (!item.has("position_m")) item.fail("", "'" + item.path() + ".position_m' is required ([x, y, z] in m)");
    Led led;
    led.p_B = item.vec3("position_m", Vec3::Zero());
    const double yaw_rad = item.number("yaw_deg", 0.0, -360.0, 360.0) * kDeg;
    const double pitch_rad = item.number("pitch_deg", 0.0, -90.0, 90.0) * kDeg;
    led.axis_B = axis_from_angles(yaw_rad, pitch_rad);
    item.finish();
    layout.leds.push_back(led);
  }
  r.finish();
  return layout;
}

LedLayout led_layout_by_name(const std::string& name_or_path) {
  if (name_or_path == "quadrotor") return quadrotor_layout();
  if (name_or_path == "hexarotor550") return hexarotor550_layout();
  std::error_code ec;
  if (!std::filesystem::exists(name_or_path, ec))
    throw world::InputError(name_or_path +
                            ":1:1: no such LED layout: not a built-in one (quadrotor, hexarotor550) and no such file");
  return load_led_layout(name_or_path);
}

std::vector<std::vector<int>> LedLayout::leds_at_markers() const {
  const std::vector<Vec3> points = marker_points_B();
  std::vector<std::vector<int>> at(points.size());
  for (std::size_t l = 0; l < leds.size(); ++l)
    for (std::size_t j = 0; j < points.size(); ++j)
      if ((leds[l].p_B - points[j]).norm() < 0.01) {
        at[j].push_back(static_cast<int>(l));
        break;
      }
  return at;
}

}  // namespace uvswarm::uvdar
