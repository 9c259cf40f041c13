# The paper's 550 mm hexarotor ("f550"), equal to the built-in flight::f550()
# (tests/flight/airframe_test.cpp loads this file and compares). Numbers: REFERENCE §3 (CTU-MRS).
# Six motors on a 0.27 m circle in the body frame B (FLU) at 30, 90, ..., 330 deg (the arm ends of
# config/leds/hexarotor550.yaml), spins alternating, motor 0 counter-clockwise seen from above.
name: f550
mass_kg: 2.3
arm_length_m: 0.27
body_height_m: 0.10
motors: 6
first_motor_yaw_deg: 30
inertia_kgm2: [0.0438, 0.0438, 0.0838]     # ~ a solid cylinder r = 0.27 m, h = 0.10 m
thrust_coefficient_N_per_rpm2: 1.2216e-7   # 10.0 N per motor at rpm_max; hover ~ 0.54 throttle
rpm_min: 1360
rpm_max: 9068
motor_time_constant_s: 0.03
yaw_torque_coefficient_m: 0.023            # MRS: k_m * 3 * r_p = 0.07 * 3 * 0.11
drag_coefficient: 0.30                     # drag force c_d pi l^2 |v|^2 against v
drag_length_m: 0.27
