"""Laws that break the Controller contract on purpose, for the tests of how the bench names them.

Importable as ``faulty_laws:ClassName`` once this folder is on PYTHONPATH (the
tests put it there, for their own process and the nodes they start).
"""

from quadmanip_control import Controller
from quadmanip_control.laws.dflc import DFLCController

FAIL_AT_S = 0.5  # sim s: the laws below fly DFLC until then


class RaisingLaw(DFLCController):
    """DFLC whose update raises from FAIL_AT_S on: a bug in a user's law."""

    name = "raising_law"

    def update(self, measurement, reference):
        if measurement.t >= FAIL_AT_S:
            raise ZeroDivisionError("the law divided by zero")
        return super().update(measurement, reference)


class NanLaw(DFLCController):
    """DFLC whose rotor speeds turn NaN from FAIL_AT_S on."""

    name = "nan_law"

    def update(self, measurement, reference):
        output = super().update(measurement, reference)
        if measurement.t >= FAIL_AT_S:
            output.rotor_speeds = (float("nan"),) * 4
        return output


class NotALaw:
    """Has the methods, but is not a Controller."""

    @classmethod
    def from_config(cls, config, vehicle, period_s):
        return cls()

    def reset(self):
        pass

    def update(self, measurement, reference):
        return None


class IncompleteLaw(Controller):
    """A Controller without update."""

    @classmethod
    def from_config(cls, config, vehicle, period_s):
        return cls(period_s)

    def reset(self):
        pass


class WrongFactoryLaw(DFLCController):
    """from_config returns something that is not a Controller."""

    @classmethod
    def from_config(cls, config, vehicle, period_s):
        return "a string"
