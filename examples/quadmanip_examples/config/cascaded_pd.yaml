# Gains of the cascaded PD example law (quadmanip_examples.cascaded_pd; the
# equations are in its module docstring).
# Loop gains are accelerations per error (kp 1/s^2, kd 1/s, ki 1/s^3),
# multiplied by the loop's nominal inertia: m + m1 + m2 for X Y Z, Ix Iy Iz
# for the angles, each joint's inertia with the arm at home. An integral
# limit bounds that integral's share of the output (N for Z, N m otherwise).
# All keys are required; gains must be >= 0 (kp, kd > 0).
#
# Tuned by hand on the nominal plant (in-process runner, scenario payload),
# no payload knowledge. Measured with these values: after settling (12-20,
# 30-40, 45-60 s) every channel within 4e-4 m/rad; transients after the
# pick (place) at most Z 0.037 (0.036) m, theta2 0.034 (0.032) rad, below
# 0.005 within 2.0 s; no mixer saturation; mean |rotor speed change| 0.0033
# rad/s per step.
position:
  kp_xy: 6.0              # 1/s^2   (about 2.5 rad/s, well below the tilt loop)
  kd_xy: 4.5              # 1/s     (damping about 0.9)
  kp_z: 16.0              # 1/s^2
  kd_z: 8.0               # 1/s
  ki_z: 20.0              # 1/s^3   holds the unknown payload weight (0.98 N) without a Z offset
  z_integral_limit: 3.0   # N       about 0.3 kg of unmodelled weight
  max_tilt: 0.4           # rad     bound on phi_d and theta_d
  min_vertical_accel: 1.0 # m/s^2   floor on g + a_z (keeps the thrust and the tilt defined)
attitude:
  kp_tilt: 600.0          # 1/s^2   roll and pitch, about 24 rad/s
  kd_tilt: 45.0           # 1/s
  ki_tilt: 2000.0         # 1/s^3   takes up the payload's pitch moment (X offset 0.011 m at the pick; 800 gave 0.024)
  tilt_integral_limit: 0.5  # N m
  kp_yaw: 100.0           # 1/s^2
  kd_yaw: 20.0            # 1/s
joints:
  kp: 2500.0              # 1/s^2   50 rad/s on the nominal arm (25 rad/s with the payload's 4x inertia on joint 2)
  kd: 100.0               # 1/s
  ki: 5000.0              # 1/s^3   takes up the payload's gravity torque
  integral_limit: 1.0     # N m
