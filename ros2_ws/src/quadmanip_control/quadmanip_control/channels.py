"""Channel order shared by setpoints, references and tracking metrics.

Every 6-vector of a setpoint (``quadmanip_msgs/Setpoint``) and of a
:class:`~quadmanip_control.interfaces.Reference` is ordered X Y Z psi theta1
theta2, the six outputs the paper tracks (section VI).
"""

X, Y, Z, PSI, THETA1, THETA2 = range(6)

SETPOINT_CHANNELS = ("X", "Y", "Z", "psi", "theta1", "theta2")
