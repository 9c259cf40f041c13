# The x500 quadrotor, equal to the built-in flight::x500() (tests/flight/airframe_test.cpp compares).
# REFERENCE §3 gives mass, arm, k_f and the rpm range; the rest is ours, as the f550's: J is the solid
# cylinder r = 0.25 m, h = 0.10 m (as the f550's J is), motor lag, c_tau and c_d equal the f550's,
# drag length = the arm. Motors at 45, 135, 225, 315 deg in B (FLU), spins alternating.
name: x500
mass_kg: 2.0
arm_length_m: 0.25
body_height_m: 0.10
motors: 4
first_motor_yaw_deg: 45
inertia_kgm2: [0.0329166666667, 0.0329166666667, 0.0625]
thrust_coefficient_N_per_rpm2: 2.7087e-7   # 16.5 N per motor at rpm_max; hover ~ 0.47 throttle
rpm_min: 1170
rpm_max: 7800
motor_time_constant_s: 0.03
yaw_torque_coefficient_m: 0.023
drag_coefficient: 0.30
drag_length_m: 0.25
