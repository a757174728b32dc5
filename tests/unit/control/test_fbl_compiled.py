"""The compiled FBL law (numba kernels in fbl.py and nominal_arm.py) computes exactly what the
same code computes in the interpreter, over steps that reach the tilt clamp, the integral clamps,
psi wrap-around, joint-torque limits and mixer saturation. QUADMANIP_JIT is read at import, so
each mode runs in a subprocess."""

import textwrap

from quadmanip_control.laws.fbl import load_fbl_gains
from quadmanip_control.models.vehicle import load_nominal_vehicle

STEPS = textwrap.dedent("""
    import json, math
    from quadmanip_control.laws.fbl import FBLController
    from quadmanip_control.interfaces import Measurement, Reference
    from quadmanip_common.jit import ENABLED

    fbl = FBLController.from_config()
    rows = []
    for k in range(120):
        s = 0.05 * k
        far = 3.0 if 40 <= k < 60 else 0.0  # large X/Y errors: phi_d, theta_d clamped, integrals saturate
        m = Measurement(t=0.002 * k,
                        position=(0.1 * math.sin(s), -0.2 * math.cos(s), 0.3 * s - far),
                        velocity=(0.2, -0.1 * s, 0.05), euler=(0.1 * math.sin(3 * s), -0.08, 3.1 * math.cos(s)),
                        euler_rates=(0.4, -0.3 * s, 0.2), body_rates=(0.41, -0.3 * s, 0.19),
                        joint_position=(0.5 * math.sin(s), -0.4 + 0.1 * s), joint_velocity=(1.0, -0.5 * s))
        r = Reference(position=(far, -far, 0.2 * s, -3.1, 0.3, -0.2 - 5 * far),  # psi across the wrap
                      velocity=(0.1, 0.2, -0.1, 0.3, 0.0, 0.1),
                      acceleration=(0.5, -0.4, 0.3, 0.1, 2.0 + 900 * far, -1.0),  # T_m1 clipped
                      jerk=(1.0, -2.0, 0.5, 0.0, 0.0, 0.0), snap=(-3.0, 1.0, 2.0, 0.0, 0.0, 0.0))
        out = fbl.update(m, r)
        st = out.status
        # 0-3 rotor speeds, 4-5 T_m, 6-13 wrenches, 14 mixer action, 15-30 channels, 31-36 attitude reference
        rows.append(list(out.rotor_speeds) + list(out.joint_torques) + list(st.requested_wrench)
                    + list(st.achieved_wrench) + [st.mixer_action]
                    + [v for c in st.channels.values() for v in (c.error, c.output)]
                    + [v for a in fbl.attitude_reference for v in a])
    print(json.dumps({"compiled": ENABLED, "rows": rows}))
""")


def test_compiled_fbl_equals_interpreted_bit_for_bit(run_script):
    compiled, interpreted = run_script(STEPS, "1"), run_script(STEPS, "0")
    assert compiled["compiled"] and not interpreted["compiled"]
    rows = compiled["rows"]
    assert len(rows) == 120
    # The steps do reach the clamps and the mixer's strategies (else this tests less than it says).
    max_tilt, limit = load_fbl_gains().max_tilt, load_nominal_vehicle().joint_torque_limit[0]
    assert {"yaw_scaled", "roll_pitch_scaled"} <= {row[14] for row in rows}
    assert max(abs(row[31]) for row in rows) == max_tilt and max(abs(row[34]) for row in rows) == max_tilt
    assert max(abs(row[4]) for row in rows) == limit  # T_m1 clipped
    assert max(abs(row[25]) for row in rows) > 3.0  # e_psi near +-pi: wrapped
    assert compiled["rows"] == interpreted["rows"]  # floats through JSON repr: exact
