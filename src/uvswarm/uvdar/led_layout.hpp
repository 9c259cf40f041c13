// The UV LED markers a UAV carries: where they are on the airframe, where they point, and how
// their emission falls off with the angle off their axis.
//
// REFERENCE §2: ProLight PM2B-1LLE LEDs (395 nm), directional with a ~120 deg cone. On the
// quadrotor one *pair* of LEDs sits at each arm end, (+-0.1732, +-0.1732, 0) m in B, the two LEDs of
// a pair yawed 90 deg apart (45 deg either side of the arm); the 550 mm hexarotor has the same pairs
// at its six arm ends (0.275 m from the centre), yawed 60 deg apart. Seen from any side, 2 or 3 arm
// ends light up, and the two LEDs of one arm end merge into one image blob: a *marker*.
//
// Emission model (ours): radiant intensity I(theta) = cos(theta)^falloff_exponent inside the cone
// |theta| < cone_half_angle_rad, 0 outside, relative to the on-axis intensity (the renderer turns it
// into image energy). Frame B: the UAV's body frame, FLU (x forward, y left, z up), origin at the
// centre of mass.
#pragma once

#include <string>
#include <vector>

#include "uvswarm/geometry/types.hpp"

namespace uvswarm::uvdar {

using geometry::Vec3;

struct Led {
  Vec3 p_B = Vec3::Zero();       ///< Position in the body frame, m.
  Vec3 axis_B = Vec3::UnitX();   ///< Unit emission axis in B.
};

struct LedLayout {
  std::string name;                   ///< E.g. "quadrotor".
  std::vector<Led> leds;              ///< At least one.
  double cone_half_angle_rad = 1.0471975511965976;  ///< No emission beyond this angle off the axis, rad, (0, pi/2].
  double falloff_exponent = 1.0;      ///< I(theta) = cos(theta)^m inside the cone (m >= 0).
  double body_radius_m = 0.15;        ///< Radius of the central body, which hides LEDs behind it, m (>= 0).

  /// Relative intensity toward a direction at angle theta off the axis, given cos(theta):
  /// cos^m inside the cone, 0 outside. In [0, 1].
  double relative_intensity(double cos_off_axis) const;

  /// Distinct LED positions (LEDs closer than 1 cm are one marker), in order of first appearance.
  std::vector<Vec3> marker_points_B() const;

  /// The largest k (1..12) such that turning the layout by 2 pi / k about z maps every LED (position
  /// and axis) onto one of its LEDs: 4 for the quadrotor, 6 for the hexarotor. The relative yaw is
  /// then only observable modulo 2 pi / k.
  int yaw_symmetry_order() const;

  /// For each of marker_points_B(), the indices of the LEDs at that point.
  std::vector<std::vector<int>> leds_at_markers() const;
};

/// The quadrotor layout of REFERENCE §2 (4 arm ends x 2 LEDs).
LedLayout quadrotor_layout();

/// The 550 mm hexarotor of the paper (6 arm ends x 2 LEDs, arm ends 0.275 m from the centre,
/// arms at 30, 90, ..., 330 deg, the LEDs of a pair at the arm's yaw -+ 30 deg).
LedLayout hexarotor550_layout();

/// Reads a layout file (YAML):
///   name: quadrotor
///   cone_half_angle_deg: 60      # optional, default 60
///   falloff_exponent: 1          # optional, default 1
///   body_radius_m: 0.15          # optional, default 0.15
///   leds:                        # one or more
///     - {position_m: [0.1732, 0.1732, 0.0], yaw_deg: 0, pitch_deg: 0}
/// yaw_deg/pitch_deg give the emission axis (yaw about z from x, pitch up from the xy plane).
/// @throws world::InputError "path:line:col: message" for a missing file, a syntax error, an unknown
///         key or a bad value.
LedLayout load_led_layout(const std::string& path);

/// "quadrotor", "hexarotor550", or the path of a layout file.
LedLayout led_layout_by_name(const std::string& name_or_path);

}  // namespace uvswarm::uvdar
