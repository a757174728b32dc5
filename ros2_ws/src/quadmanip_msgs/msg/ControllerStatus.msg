# Diagnostics of a controller for one step: per-channel tracking error and the
# law's internal quantities, for plots and for watching learning in a bag.
# The per-channel arrays are parallel to `channels`; a value is NaN where the law has none.

std_msgs/Header header        # stamp: sim time of the state answered
uint64 step                   # step index of the State answered
string controller             # control law name ("fbl", "dflc", "fmrlc")
string[] channels             # channel names: X Y Z phi theta psi theta1 theta2
float64[] error               # reference minus measurement: m for X Y Z, rad for angles
float64[] output              # the channel's control output u (N for Z, N m for moments/torques, rad for X Y -> theta_d phi_d)
float64[] g_e                 # FMRLC error scaling gain (1/channel unit)
float64[] g_c                 # FMRLC change-of-error scaling gain (s/channel unit)
float64[] reference_model_output  # FMRLC reference-model output y_m (channel unit)
float64[] y_e                 # FMRLC y_m - y (channel unit)
float64[] p                   # FMRLC knowledge-base modification p(k) (output unit)
float64[4] requested_wrench   # T (N), Ta1 Ta2 Ta3 (N m, body frame) asked of the mixer
float64[4] achieved_wrench    # T (N), Ta1 Ta2 Ta3 (N m) of the rotor speeds actually commanded
bool mixer_saturated          # true when the request was infeasible and the mixer's strategy acted
string mixer_action           # what that strategy did ("" when feasible)
