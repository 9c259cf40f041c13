# The quadrotor LED layout of REFERENCE §2, equal to the built-in `quadrotor_layout()`
# (tests/uvdar/led_layout_test.cpp loads this file and compares).
# One pair of ProLight PM2B-1LLE UV LEDs (395 nm, ~120 deg cone) at each arm end, (+-0.1732, +-0.1732, 0) m
# in the body frame B (FLU), i.e. 0.245 m from the centre; arms at 45, 135, 225, 315 deg; the two
# LEDs of a pair point horizontally 45 deg either side of their arm (90 deg apart).
name: quadrotor
cone_half_angle_deg: 60      # half of the ~120 deg cone
falloff_exponent: 1          # I(theta) = cos(theta) inside the cone
body_radius_m: 0.15          # the central body, which hides LEDs behind it
leds:
  # arm at 45 deg
  - {position_m: [0.1732, 0.1732, 0.0], yaw_deg: 0, pitch_deg: 0}
  - {position_m: [0.1732, 0.1732, 0.0], yaw_deg: 90, pitch_deg: 0}
  # arm at 135 deg
  - {position_m: [-0.1732, 0.1732, 0.0], yaw_deg: 90, pitch_deg: 0}
  - {position_m: [-0.1732, 0.1732, 0.0], yaw_deg: 180, pitch_deg: 0}
  # arm at 225 deg
  - {position_m: [-0.1732, -0.1732, 0.0], yaw_deg: 180, pitch_deg: 0}
  - {position_m: [-0.1732, -0.1732, 0.0], yaw_deg: 270, pitch_deg: 0}
  # arm at 315 deg
  - {position_m: [0.1732, -0.1732, 0.0], yaw_deg: 270, pitch_deg: 0}
  - {position_m: [0.1732, -0.1732, 0.0], yaw_deg: 360, pitch_deg: 0}
