# Gains of the feedback-linearization PID law (quadmanip_control.laws.fbl), the
# paper's baseline. The paper's ref. [7] holds its gains and could not be found,
# so these were chosen here, on the nominal plant without payload.
#
# How they were chosen (pole placement). After the nominal model is cancelled,
# each loop is a double integrator e_ddot = -v_fb, so
#   PID: closed loop s^3 + kd s^2 + kp s + ki = (s + lam)^3
#        -> kd = 3 lam, kp = 3 lam^2, ki = lam^3   (triple real pole, no overshoot)
#   PD (X, Y): s^2 + kd s + kp = (s + lam)^2 -> kd = 2 lam, kp = lam^2 (critically damped)
# Bandwidths lam, from the inside out, each loop well inside the one it drives:
#   attitude phi, theta  lam = 15 rad/s  (lam * period = 0.03 at 500 Hz; a 0.1 rad step
#                                         asks about 0.5 N m, a third of the ~1.4 N m
#                                         roll/pitch authority around hover)
#   joints theta1, theta2 lam = 10 rad/s (torques far below the 10 N m limit)
#   yaw psi              lam = 6 rad/s   (yaw authority around hover is only ~0.24 N m)
#   altitude Z           lam = 4 rad/s
#   position X, Y (PD)   lam = 2 rad/s   (7.5 x below the attitude loop it drives through
#                                         phi_d, theta_d: ~23 deg of attitude-loop lag at 2 rad/s)
# The trajectories carry feedforward (acceleration, jerk and snap), so the loops
# only have to reject model error; these bandwidths were checked on the
# no-payload flight of the `payload` scenario, first 20 s, on the full plant
# (tests/unit/control/test_fbl_flight.py): max error 6e-5 m on X Y Z,
# 2e-5 rad on theta1 theta2, peak tilt 0.006 rad, no mixer saturation.
#
# integral_limit: anti-windup clamp on the integral's share of the loop output,
# in the output's unit (Z: N of thrust; angles: N m; joints: N m), converted
# with the loop's nominal inertia (Z: body + arm mass). Set to about half of the actuator authority
# around hover (thrust 34.7 N max, roll/pitch ~1.4 N m, yaw ~0.24 N m, joints 10 N m),
# not tuned on any payload.
gains:
  X:      {kp: 4.0, kd: 4.0}                                       # lam = 2
  Y:      {kp: 4.0, kd: 4.0}                                       # lam = 2
  Z:      {kp: 48.0, ki: 64.0, kd: 12.0, integral_limit: 5.0}      # lam = 4, N
  phi:    {kp: 675.0, ki: 3375.0, kd: 45.0, integral_limit: 0.7}   # lam = 15, N m
  theta:  {kp: 675.0, ki: 3375.0, kd: 45.0, integral_limit: 0.7}   # lam = 15, N m
  psi:    {kp: 108.0, ki: 216.0, kd: 18.0, integral_limit: 0.12}   # lam = 6, N m
  theta1: {kp: 300.0, ki: 1000.0, kd: 30.0, integral_limit: 5.0}   # lam = 10, N m
  theta2: {kp: 300.0, ki: 1000.0, kd: 30.0, integral_limit: 5.0}   # lam = 10, N m
max_tilt: 0.6              # rad, bound on phi_d and theta_d (~34 deg)
min_vertical_accel: 1.0    # m/s^2, floor on A_z in (16): never ask for less than ~0.1 g of lift
