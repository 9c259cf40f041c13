# The LED layout of the 550 mm hexarotor (the paper's f550), equal to the built-in
# `hexarotor550_layout()` (tests/uvdar/led_layout_test.cpp loads this file and compares).
# One pair of UV LEDs at each of the six arm ends, 0.275 m from the centre at 30, 90, ..., 330 deg in
# the body frame B (FLU); the two LEDs of a pair point horizontally 30 deg either side of their arm
# (60 deg apart). Positions: 0.275 (cos a, sin a) to 12 decimals.
name: hexarotor550
cone_half_angle_deg: 60      # half of the ~120 deg cone
falloff_exponent: 1          # I(theta) = cos(theta) inside the cone
body_radius_m: 0.15          # the central body, which hides LEDs behind it
leds:
  # arm at 30 deg
  - {position_m: [0.238156986041, 0.1375, 0.0], yaw_deg: 0, pitch_deg: 0}
  - {position_m: [0.238156986041, 0.1375, 0.0], yaw_deg: 60, pitch_deg: 0}
  # arm at 90 deg
  - {position_m: [0.0, 0.275, 0.0], yaw_deg: 60, pitch_deg: 0}
  - {position_m: [0.0, 0.275, 0.0], yaw_deg: 120, pitch_deg: 0}
  # arm at 150 deg
  - {position_m: [-0.238156986041, 0.1375, 0.0], yaw_deg: 120, pitch_deg: 0}
  - {position_m: [-0.238156986041, 0.1375, 0.0], yaw_deg: 180, pitch_deg: 0}
  # arm at 210 deg
  - {position_m: [-0.238156986041, -0.1375, 0.0], yaw_deg: 180, pitch_deg: 0}
  - {position_m: [-0.238156986041, -0.1375, 0.0], yaw_deg: 240, pitch_deg: 0}
  # arm at 270 deg
  - {position_m: [0.0, -0.275, 0.0], yaw_deg: 240, pitch_deg: 0}
  - {position_m: [0.0, -0.275, 0.0], yaw_deg: 300, pitch_deg: 0}
  # arm at 330 deg
  - {position_m: [0.238156986041, -0.1375, 0.0], yaw_deg: 300, pitch_deg: 0}
  - {position_m: [0.238156986041, -0.1375, 0.0], yaw_deg: 360, pitch_deg: 0}
