"""biogrowth's exception family: each says what went wrong, where, and what to try."""
from __future__ import annotations


class BiogrowthError(Exception):
    """Base of every error biogrowth raises on purpose."""


class InvalidInputError(BiogrowthError, ValueError):
    """A parameter, a scene key or a protocol breaks a rule (the message names the key and the rule).

    ``key`` is the parameter's name when one parameter is at fault, so that a scene reader can
    prefix its path (``layers.0.elastic.mu``).
    """

    def __init__(self, message, *, key=None):
        super().__init__(message)
        self.key = key


class NoEquilibriumError(BiogrowthError):
    """No equilibrium exists for the requested load (e.g. beyond the limit point).

    ``requested`` and ``largest`` are the asked-for and the largest reachable internal pressure
    (kPa) when the cause is a limit point; ``time`` is when it was asked for.
    """

    def __init__(self, message, *, requested=None, largest=None, time=None):
        super().__init__(message)
        self.requested, self.largest, self.time = requested, largest, time


class SolverError(BiogrowthError):
    """The time integration cannot go on; ``time`` is where it stopped and ``history`` what it kept."""

    def __init__(self, message, *, time=None, history=None):
        super().__init__(message)
        self.time, self.history = time, history
