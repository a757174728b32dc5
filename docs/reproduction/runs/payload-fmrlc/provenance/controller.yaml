# FMRLC parameters (paper section V, Table II; Layne & Passino 1993;
# Passino & Yurkovich, "Fuzzy Control", 1998, ch. 6).
#
# Units: e, y_e in the channel's units (m for Z, rad for the angles), c, y_c in
# those units per second; g_e = 1/(error at the edge of the universe), g_c
# likewise; g_u and g_p in the plant input's units (N for Z -> thrust T, N m
# for phi -> Ta1, theta -> Ta2, psi -> Ta3, theta1/theta2 -> joint torques);
# tau_c, T_a in s.
#
# `use` picks the set the controller loads. `paper` is Table II verbatim;
# `retuned` differs from it in Z's inverse-model gains and in the theta1 and
# theta2 inverse models and learning rate (both notes below). The
# floors (e_floor, c_floor: the least max|e|, max|c| the auto-tuner divides
# by, so g_e <= 1/e_floor, g_c <= 1/c_floor) are ours, the paper has none:
# 1 % of each input's initial universe (1/g_e, 1/g_c of Table II).
#
# Why `retuned` (measured in process on our plant, both sets with
# center_limit 1.0): Table II's Z inverse model spans +-60 m and +-60 m/s
# (g_ye = g_yc = 1/60, sized for the 60 m operating region), so with the 1 %
# dead-band the Z learning is off whenever |y_e + y_c| < 0.6 m, i.e. almost
# always in a 1 m manoeuvre. Starting from the all-zero rule base (zero
# thrust) the vehicle then falls 4.79 m before the weight is learned, and the
# hover ends in a thrust relay (-8..33 N requested) that saturates the mixer
# in 60 % of the steps while holding the payload. With g_ye = g_yc = 1/6:
#   payload          fall 4.79 -> 1.05 m; holding (30-40 s) max |e| Y 0.032 -> 0.014 m,
#                    psi 0.026 -> 0.006 rad; mixer saturated 60 % -> 24 %;
#                    after placing (50-60 s) Y 0.13 -> 0.010 m
#   operating_region climbing Z error 5.3 -> 2.8 m (the tau_c = 1.5 s model alone
#                    lags 2.8 m at 1.9 m/s); holding at 60 m (65-80 s) X 0.029 -> 0.006 m,
#                    mixer saturated 64 % -> 3 %; theta2 transient 0.13 -> 0.21 rad (worse)
#
# Why theta1/theta2 in `retuned` are g_ye 1, g_yc 0.1, g_p 0.0188 (Table II:
# theta1 1/12.5, 1/12.5, 0.0047; theta2 1/6.2, 1/6.2, 0.0188), tuned on the
# nominal part of `payload` (0-20 s) only: holding theta1 at 1 rad needs 0.218 N m
# against gravity (DFLC's steady torque; 23 % of g_u, so neither center_limit nor
# the 10 N m torque limit binds, and the body's roll stays < 1 mrad, so coupling
# is not it). With Table II the learning cannot supply it: (a) the dead-band
# |p| < 0.01 g_p is |g_ye y_e + g_yc y_c| < 0.01, i.e. no learning while |y_e| <
# 0.01/g_ye = 0.125 rad (theta2: 0.062 rad); (b) a held rule integrates at most
# g_p g_ye / T = 0.19 N m/(rad s) (theta2: 1.5), so the torque lagged: theta1 error
# 0.45 rad at 10 s; (c) once |e| < e_floor = 0.06 rad the auto-tuner pins g_e at
# 16.7 and the inner rules fire, which never learned (center rule 0 N m after 20 s;
# only rows e >= 0.8 held 0.1-0.39 N m), so theta1 settled near e_floor: 0.385 rad
# at 12 s, 0.19 rad at 15-20 s, 0.06 rad at 19 s. With g_ye = 1 the dead-band is
# 0.01 rad and the center rules learn; g_p 0.0188 is theta2's Table II rate. g_yc =
# g_ye = 1 also fixed the error but learned a large derivative action (torque
# chatter at 105-125 Hz, std 0.29 N m about its 0.22 N m mean, and Y up to 0.011
# m); g_yc 0.1 keeps the chatter at Table II's level (std 0.08 N m). Measured,
# payload: theta1 max |e| 10-12 s 0.45 -> 0.028, 12-20 s 0.385 -> 0.021, 15-20 s
# 0.19 -> 0.012 rad; theta2 0-10 s 0.080 -> 0.024, 12-20 s 0.014 -> 0.002 rad.
# Measured afterwards, not tuned on: holding (30-40 s) theta1 0.14 -> 0.011 rad
# but Y 0.014 -> 0.026 m, psi 0.007 -> 0.010 rad; after placing (45-60 s) Y 0.007
# -> 0.15 m with the mixer saturated 20 % -> 57 % (a regression, left as measured);
# operating_region holding (65-80 s) theta1 0.025 -> 0.0015 rad.
use: retuned

# Shared by every channel and set.
common:
  d: 1               # steps back the knowledge-base modifier looks (Passino: 1)
  deadband: 0.01     # |p| < deadband * g_p -> no rule change (Passino: 0.01)
  # Output-set centers are kept in the output universe [-1, 1] (paper V.A: all
  # universes are [-1, 1]); null = unbounded, as in Passino's code. Why: unbounded,
  # the attitude rules wind up while the mixer saturates (paper set: theta centers
  # reached 2.35, i.e. 6.8 N m asked of a 2.1 N m axis, after 90 s of
  # operating_region); bounded, the X error while holding at 60 m (75-90 s) fell
  # from 0.076 to 0.041 m.
  center_limit: 1.0
  auto_tune: true    # paper eq. (20); false = the standard FMRLC with fixed g_e, g_c

# FLCx and FLCy are the DFLC's, unchanged: their gains, tilt limit and
# error-rate choice are read from this file (same directory).
position_flc: dflc.yaml

sets:
  paper:
    Z:      {g_e: 0.2,    g_c: 0.1, g_u: 45.9, g_ye: 0.0166666667, g_yc: 0.0166666667, g_p: 0.45,   tau_c: 1.5,   T_a: 0.1,  e_floor: 0.05,  c_floor: 0.1}
    phi:    {g_e: 2.0,    g_c: 1.0, g_u: 2.9,  g_ye: 0.3333333333, g_yc: 0.3333333333, g_p: 0.029,  tau_c: 0.001, T_a: 0.05, e_floor: 0.005, c_floor: 0.01}
    theta:  {g_e: 2.0,    g_c: 1.0, g_u: 2.9,  g_ye: 0.3333333333, g_yc: 0.3333333333, g_p: 0.029,  tau_c: 0.001, T_a: 0.05, e_floor: 0.005, c_floor: 0.01}
    psi:    {g_e: 1.0,    g_c: 100, g_u: 0.19, g_ye: 1.0,          g_yc: 10.0,         g_p: 0.0038, tau_c: 0.01,  T_a: 0.05, e_floor: 0.01,  c_floor: 0.0001}
    theta1: {g_e: 0.1666666667, g_c: 1.0, g_u: 0.94, g_ye: 0.08,   g_yc: 0.08,         g_p: 0.0047, tau_c: 0.1,   T_a: 0.05, e_floor: 0.06,  c_floor: 0.01}
    theta2: {g_e: 0.1666666667, g_c: 1.0, g_u: 0.94, g_ye: 0.1612903226, g_yc: 0.1612903226, g_p: 0.0188, tau_c: 0.1, T_a: 0.05, e_floor: 0.06, c_floor: 0.01}
  retuned:  # Table II except Z g_ye = g_yc = 1/6 (was 1/60) and the theta1/theta2 inverse models: see the notes at the top
    Z:      {g_e: 0.2,    g_c: 0.1, g_u: 45.9, g_ye: 0.1666666667, g_yc: 0.1666666667, g_p: 0.45,   tau_c: 1.5,   T_a: 0.1,  e_floor: 0.05,  c_floor: 0.1}
    phi:    {g_e: 2.0,    g_c: 1.0, g_u: 2.9,  g_ye: 0.3333333333, g_yc: 0.3333333333, g_p: 0.029,  tau_c: 0.001, T_a: 0.05, e_floor: 0.005, c_floor: 0.01}
    theta:  {g_e: 2.0,    g_c: 1.0, g_u: 2.9,  g_ye: 0.3333333333, g_yc: 0.3333333333, g_p: 0.029,  tau_c: 0.001, T_a: 0.05, e_floor: 0.005, c_floor: 0.01}
    psi:    {g_e: 1.0,    g_c: 100, g_u: 0.19, g_ye: 1.0,          g_yc: 10.0,         g_p: 0.0038, tau_c: 0.01,  T_a: 0.05, e_floor: 0.01,  c_floor: 0.0001}
    theta1: {g_e: 0.1666666667, g_c: 1.0, g_u: 0.94, g_ye: 1.0,    g_yc: 0.1,          g_p: 0.0188, tau_c: 0.1,   T_a: 0.05, e_floor: 0.06,  c_floor: 0.01}
    theta2: {g_e: 0.1666666667, g_c: 1.0, g_u: 0.94, g_ye: 1.0,    g_yc: 0.1,          g_p: 0.0188, tau_c: 0.1,   T_a: 0.05, e_floor: 0.06,  c_floor: 0.01}
