"""The learning parts of the FMRLC (paper section V, Fig. 6), one file each.

The parts appear in the order Passino's method defines them (Layne & Passino
1993; Passino & Yurkovich, "Fuzzy Control", 1998, ch. 6):

- ``fuzzy_controller``: the direct fuzzy controller whose rule base is learned;
- ``reference_model``: the first-order reference model, eq. (19);
- ``inverse_model``: the fuzzy inverse model, y_e, y_c -> p;
- ``knowledge_base``: the knowledge-base modifier, shifting the rules fired d steps ago;
- ``auto_tuner``: the auto-tuning of the input gains, eq. (20);
- ``channel``: ``LearningChannel`` wires them together for one plant output y
  (Z, phi, theta, psi, theta1 or theta2) and one plant input u;
- ``channel_bank``: several channels stepped by one compiled call;
- ``layout``: the state and parameter arrays the step kernels share.

All universes of discourse are normalised to [-1, 1] (paper V.A): 11 uniform
triangular sets per input, centers -1, -0.8, ..., 1, half-width 0.2, the
outer two saturating beyond +-1. With 50 % overlap at most two sets per input
are active, so at most four rules fire and every step is O(1). The fuzzy
inference is the shared engine's (``quadmanip_control.fuzzy``).
"""

from quadmanip_control.learning.auto_tuner import AutoTuner
from quadmanip_control.learning.channel import LearningChannel
from quadmanip_control.learning.channel_bank import ChannelBank
from quadmanip_control.learning.errors import FmrlcError
from quadmanip_control.learning.fuzzy_controller import FuzzyController
from quadmanip_control.learning.inverse_model import InverseModel
from quadmanip_control.learning.knowledge_base import KnowledgeBaseModifier
from quadmanip_control.learning.layout import N_SETS
from quadmanip_control.learning.reference_model import ReferenceModel

__all__ = ["AutoTuner", "ChannelBank", "FmrlcError", "FuzzyController", "InverseModel", "KnowledgeBaseModifier",
           "LearningChannel", "N_SETS", "ReferenceModel"]
