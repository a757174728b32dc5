"""The error every FMRLC part raises on a bad parameter, rule base or rule-base file."""


class FmrlcError(ValueError):
    """An FMRLC parameter, rule base or rule-base file broke a rule; the message names it."""
