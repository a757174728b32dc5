"""Control mixer: total thrust and body moments to rotor speeds, eqs. (10)-(13).

With u_j = Omega_j^2 the rotor model is linear, [T, Ta1, Ta2, Ta3] = G u:

    T   = b (u1 + u2 + u3 + u4)          (10)
    Ta1 = d b (u4 - u2)                  (11)
    Ta2 = d b (u3 - u1)                  (12)
    Ta3 = Kd (-u1 + u2 - u3 + u4)        (13)

Rotors 1 and 3 lie on the body x axis, 2 and 4 on the body y axis
(docs/ARCHITECTURE.md).  G is inverted in closed form.

Declared strategy for infeasible requests (some u_j outside
[omega_min^2, omega_max^2]), in order of what is given up first:

1. ``"yaw_scaled"``: keep T, Ta1, Ta2 exactly; scale Ta3 by the largest
   factor in [0, 1) that fits.  Yaw is the weakest and least urgent axis.
2. ``"roll_pitch_scaled"``: if T, Ta1, Ta2 alone do not fit, drop Ta3 and
   scale Ta1 and Ta2 by one common factor (keeps the direction of the tilting
   moment), keeping T.
3. ``"thrust_clipped"``: if even T alone does not fit (T/4b outside the speed
   range), drop Ta3 and move T into the range as little as needed for the full
   Ta1, Ta2 to fit (attitude before thrust: a vehicle that cannot level
   cannot use its thrust either); if Ta1, Ta2 span more than the whole speed
   range, put T mid-range and scale Ta1, Ta2 as in 2.

The result always respects the speed limits; ``achieved`` is the wrench of
the speeds returned, so callers can report what was actually applied.
"""

from __future__ import annotations

import dataclasses
import math


class MixerError(ValueError):
    """A mixer parameter or request broke a rule; the message names it."""


@dataclasses.dataclass(frozen=True)
class MixerResult:
    rotor_speeds: tuple  # Omega_1..4, rad/s, within [omega_min, omega_max]
    saturated: bool  # the request was infeasible and the declared strategy changed it
    action: str  # "" (feasible), "yaw_scaled", "roll_pitch_scaled" or "thrust_clipped"
    achieved: tuple  # (T, Ta1, Ta2, Ta3) of rotor_speeds, N and N m
    yaw_scale: float = 1.0  # factor applied to Ta3 (0 when dropped)
    roll_pitch_scale: float = 1.0  # factor applied to Ta1 and Ta2


def _positive(value, name: str) -> float:
    if isinstance(value, bool):
        raise MixerError(f"{name}: expected a number, got {value!r}")
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise MixerError(f"{name}: expected a number, got {value!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise MixerError(f"{name}: must be finite and > 0, got {value!r}")
    return value


def _max_scale(base, direction, lo: float, hi: float) -> float:
    """Largest s in [0, 1] with lo <= base_j + s*direction_j <= hi for all j (base feasible)."""
    s = 1.0
    for u0, du in zip(base, direction):
        if du > 0.0 and u0 + du > hi:
            s = min(s, (hi - u0) / du)
        elif du < 0.0 and u0 + du < lo:
            s = min(s, (lo - u0) / du)
    return max(0.0, s)


class Mixer:
    """Inverse of the rotor model G, eqs. (10)-(13), with the declared saturation strategy."""

    def __init__(self, thrust_coefficient: float, arm_length: float, drag_coefficient: float,
                 omega_min: float, omega_max: float):
        self.b = _positive(thrust_coefficient, "thrust_coefficient")  # N s^2
        self.d = _positive(arm_length, "arm_length")  # m
        self.k_d = _positive(drag_coefficient, "drag_coefficient")  # N m s^2
        try:
            omega_min, omega_max = float(omega_min), float(omega_max)
        except (TypeError, ValueError):
            raise MixerError(f"omega_min, omega_max: expected numbers, got {omega_min!r}, {omega_max!r}") from None
        if not (math.isfinite(omega_min) and omega_min >= 0.0):
            raise MixerError(f"omega_min: must be finite and >= 0, got {omega_min!r}")
        if not (math.isfinite(omega_max) and omega_max > omega_min):
            raise MixerError(f"omega_max: must be finite and > omega_min ({omega_min!r}), got {omega_max!r}")
        self.omega_min, self.omega_max = omega_min, omega_max  # rad/s
        self._lo, self._hi = omega_min ** 2, omega_max ** 2

    @classmethod
    def from_vehicle(cls, vehicle) -> "Mixer":
        """Mixer of a :class:`~quadmanip_control.models.vehicle.NominalVehicle`."""
        low, high = vehicle.rotor_speed_limits
        return cls(vehicle.thrust_coefficient, vehicle.arm_length, vehicle.drag_coefficient, low, high)

    @property
    def thrust_range(self) -> tuple:
        """(min, max) total thrust the rotors can give, N."""
        return 4.0 * self.b * self._lo, 4.0 * self.b * self._hi

    def wrench_from_speeds(self, rotor_speeds) -> tuple:
        """(T, Ta1, Ta2, Ta3) of rotor speeds Omega_1..4, eqs. (10)-(13)."""
        if len(rotor_speeds) != 4:
            raise MixerError(f"rotor_speeds: expected 4 values, got {len(rotor_speeds)}")
        w1, w2, w3, w4 = rotor_speeds
        u1, u2, u3, u4 = float(w1) ** 2, float(w2) ** 2, float(w3) ** 2, float(w4) ** 2
        b, d = self.b, self.d
        return (b * (u1 + u2 + u3 + u4), d * b * (u4 - u2), d * b * (u3 - u1),
                self.k_d * (-u1 + u2 - u3 + u4))

    def _parts(self, thrust, ta1, ta2, ta3):
        """G^-1 split into the thrust, roll/pitch and yaw contributions to u = Omega^2."""
        t = thrust / (4.0 * self.b)
        a = ta1 / (2.0 * self.d * self.b)
        p = ta2 / (2.0 * self.d * self.b)
        y = ta3 / (4.0 * self.k_d)
        return (t, t, t, t), (-p, -a, p, a), (-y, y, -y, y)

    def speeds_from_wrench(self, thrust: float, ta1: float, ta2: float, ta3: float) -> MixerResult:
        if not (-math.inf < thrust < math.inf and -math.inf < ta1 < math.inf
                and -math.inf < ta2 < math.inf and -math.inf < ta3 < math.inf):
            for name, value in (("thrust", thrust), ("ta1", ta1), ("ta2", ta2), ("ta3", ta3)):
                if not math.isfinite(value):
                    raise MixerError(f"{name}: must be finite, got {value!r}")
        lo, hi = self._lo, self._hi
        t, rp, yaw = self._parts(thrust, ta1, ta2, ta3)
        # The feasible case (the common one) in plain floats, rotor by rotor.
        u1, u2, u3, u4 = t[0] + rp[0] + yaw[0], t[1] + rp[1] + yaw[1], t[2] + rp[2] + yaw[2], t[3] + rp[3] + yaw[3]
        if lo <= u1 <= hi and lo <= u2 <= hi and lo <= u3 <= hi and lo <= u4 <= hi:
            # "else lo" as max(lo, u) does: a -0.0 on a bound of 0 comes back +0.0
            speeds = (math.sqrt(u1 if u1 > lo else lo), math.sqrt(u2 if u2 > lo else lo),
                      math.sqrt(u3 if u3 > lo else lo), math.sqrt(u4 if u4 > lo else lo))
            return MixerResult(speeds, False, "", self.wrench_from_speeds(speeds))
        return self._saturated(t, rp, yaw)

    def _saturated(self, t, rp, yaw) -> MixerResult:
        """The declared strategy for an infeasible request (module docstring), on the parts of G^-1."""
        lo, hi = self._lo, self._hi
        action, yaw_scale, rp_scale = "", 1.0, 1.0
        base = [t[j] + rp[j] for j in range(4)]
        if min(base) >= lo and max(base) <= hi:
            action = "yaw_scaled"
            yaw_scale = _max_scale(base, yaw, lo, hi)
        else:
            yaw_scale = 0.0
            action = "roll_pitch_scaled"
            if not lo <= t[0] <= hi:
                action = "thrust_clipped"
                t_low, t_high = lo - min(rp), hi - max(rp)  # thrusts that admit the full Ta1, Ta2
                if t_low <= t_high:
                    t = (min(t_high, max(t_low, t[0])),) * 4
                else:
                    t = (0.5 * (lo + hi),) * 4
            rp_scale = _max_scale(t, rp, lo, hi)
        full = [t[j] + rp_scale * rp[j] + yaw_scale * yaw[j] for j in range(4)]
        # The scale factors put the active rotor exactly on a bound; clip the rounding.
        speeds = tuple(math.sqrt(min(hi, max(lo, u))) for u in full)
        return MixerResult(speeds, bool(action), action, self.wrench_from_speeds(speeds), yaw_scale, rp_scale)
