"""biogrowth's exception family: each says what went wrong, where, and what to try.

* :class:`InvalidInputError` -- a parameter, a scene key or a protocol breaks a rule;
* :class:`NoEquilibriumError` -- no equilibrium exists for the load asked for (a limit point);
* :class:`SolverError` -- the time integration or a Newton solve cannot go on;
  :class:`GrowthRunawayError` -- a special case: growth itself ran away (MODEL.md §11, §13).

The two run-time errors carry ``time`` and, when raised during a run, ``history``: every state
accepted before the failure (never discarded); ``last_state`` is the last of them.

The small ``check_*`` helpers below are the one place where "a finite number, not a bool",
"a whole number in a range" and "a true/false flag" are decided, for the Python constructors
and the scene reader alike.
"""
from __future__ import annotations

import itertools
import math
import numbers
import reprlib
import sys


class BiogrowthError(Exception):
    """Base of every error biogrowth raises on purpose.

    ``time`` is where a run stopped (None for input errors), ``history`` what it recorded up to
    there (None when nothing was recorded).
    """

    time = None
    history = None

    @property
    def last_state(self):
        """The last accepted :class:`~biogrowth.history.State` before the failure, or None."""
        h = self.history
        if h is None or len(h) == 0:
            return None
        return h.state(len(h) - 1)


class InvalidInputError(BiogrowthError, ValueError):
    """A parameter, a scene key or a protocol breaks a rule (the message names the key and the rule).

    ``key`` is the parameter's name when one parameter is at fault, so that a scene reader can
    prefix its path (``layers.0.elastic.mu``).
    """

    def __init__(self, message, *, key=None):
        super().__init__(message)
        self.key = key


class InvalidTypeError(InvalidInputError, TypeError):
    """An argument of the wrong kind (e.g. a number where a function is needed); also a TypeError."""


class InvalidKeyError(InvalidInputError, KeyError):
    """A name that is not one of those known (``history["nope"]``); also a KeyError."""

    __str__ = Exception.__str__                     # the message, not KeyError's repr of it


class NoEquilibriumError(BiogrowthError):
    """No equilibrium exists for the requested load (e.g. beyond the limit point).

    ``requested`` and ``largest`` are the asked-for and the largest reachable internal pressure
    (kPa) when the cause is a limit point; ``time`` is when it was asked for; ``history`` the
    states accepted before (when raised during a run).
    """

    def __init__(self, message, *, requested=None, largest=None, time=None, history=None):
        super().__init__(message)
        self.requested, self.largest, self.time, self.history = requested, largest, time, history


class SolverError(BiogrowthError):
    """The time integration cannot go on; ``time`` is where it stopped and ``history`` what it kept.

    In a batch of variants, ``variants`` lists the ones known to have failed (None: not known which).
    """

    def __init__(self, message, *, time=None, history=None, variants=None):
        super().__init__(message)
        self.time, self.history, self.variants = time, history, variants


class GrowthRunawayError(SolverError):
    """Growth ran away: a growth factor collapses towards 0 or grows without bound, or the lumen
    widens without bound (MODEL.md §11's radial instability, §13's runaway past a fold).

    Not a numerical failure: the model has no bounded grown state from there. ``time`` and
    ``history`` as for :class:`SolverError`; ``quantity`` names what ran away (``"g_r"``, ``"r_i"``, ...).
    """

    def __init__(self, message, *, time=None, history=None, variants=None, quantity=None):
        super().__init__(message, time=time, history=history, variants=variants)
        self.quantity = quantity


# ---------------------------------------------------------------------------- input checks
#: a repr that stops early (a list of a million numbers, a long string) instead of writing it all
_REPR = reprlib.Repr()
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 12
_REPR.maxstring = _REPR.maxother = _REPR.maxlong = 120
_REPR.maxlevel = 3


def short_repr(value, limit=80) -> str:
    """``repr(value)`` on one line, at most ``limit`` characters (and computed only so far)."""
    try:
        text = one_line(_REPR.repr(value))
    except ValueError:                                # an integer of more than 4300 digits has no repr
        digits = int(abs(value).bit_length() * math.log10(2)) + 1 if isinstance(value, int) else None
        text = f"<an integer of about {digits} digits>" if digits else f"<a {type(value).__name__}>"
    return text if len(text) <= limit else text[:limit - 5] + " ...)"


def is_bool(value) -> bool:
    return isinstance(value, bool) or type(value).__name__ == "bool_"      # numpy.bool_ too


def plain(value):
    """A numpy number or array as the Python number or (nested) list it holds; anything else as it is.

    The one place where numpy input meets the rules below: ``np.float64(3)``, ``np.array(3.0)`` and
    ``np.array([[0, 1], [5, 2]])`` are read as ``3.0`` and ``[[0, 1], [5, 2]]``, whether they come
    to a constructor or inside a scene mapping."""
    tolist = getattr(value, "tolist", None)
    if not (callable(tolist) and hasattr(value, "dtype")) or getattr(value, "size", 0) > PLAIN_SIZE:
        return value                                # a huge array stays one, to be refused by its size
    return tolist()


#: the largest array :func:`plain` turns into a list
PLAIN_SIZE = 100_000


def check_items(value, key, *, most, what="a list", noun="items") -> list:
    """``value`` -- a list, a tuple, an array or any iterable but a string or a mapping -- as a list of at
    most ``most`` items (an endless generator is refused after ``most + 1``, not consumed)."""
    value = plain(value)
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__iter__") or getattr(value, "ndim", 1) == 0:
        raise InvalidTypeError(f"{key} must be {what}; got {short_repr(value)}", key=key)
    items = list(itertools.islice(value, most + 1))
    if len(items) > most:
        raise InvalidInputError(f"{key} holds more than {most} {noun} (at most {most} {noun} are accepted)", key=key)
    return items


def check_number(value, key, *, gt=None, ge=None, lt=None, le=None, unit="", hint="") -> float:
    """``value`` as a float: a real number (never a bool or a string), finite, within the bounds.

    Raises :class:`InvalidInputError` naming ``key``, the rule, the value and ``hint`` (what to try).
    """
    tail = f"; {hint}" if hint else ""
    value = plain(value)
    if is_bool(value) or not isinstance(value, numbers.Real):
        raise InvalidInputError(f"{key} must be a number; got {short_repr(value)}{tail}", key=key)
    try:
        x = float(value)
    except (OverflowError, ValueError, TypeError):
        raise InvalidInputError(f"{key} must be a finite number; got {short_repr(value)}{tail}", key=key) from None
    if not math.isfinite(x):
        raise InvalidInputError(f"{key} must be a finite number; got {x!r}{tail}", key=key)
    rules = [(gt, lambda b: x > b, "> {:g}"), (ge, lambda b: x >= b, ">= {:g}"),
             (lt, lambda b: x < b, "< {:g}"), (le, lambda b: x <= b, "<= {:g}")]
    if any(b is not None and not ok(b) for b, ok, _ in rules):
        wanted = " and ".join(fmt.format(b) for b, _, fmt in rules if b is not None)
        u = f" {unit}" if unit else ""
        raise InvalidInputError(f"{key} must be {wanted}{u}; got {x:g}{u}{tail}", key=key)
    return x


def check_integer(value, key, *, lo=None, hi=None, hint="") -> int:
    """``value`` as an int (a whole number, never a bool) within ``[lo, hi]``."""
    value = plain(value)
    if is_bool(value) or not isinstance(value, numbers.Real):
        raise InvalidInputError(f"{key} must be a whole number; got {short_repr(value)}", key=key)
    if isinstance(value, numbers.Integral):
        n = int(value)
    else:
        x = float(value)
        if not (math.isfinite(x) and x.is_integer()):
            raise InvalidInputError(f"{key} must be a whole number; got {short_repr(value)}", key=key)
        n = int(x)
    if (lo is not None and n < lo) or (hi is not None and n > hi):
        span = f"in [{lo}, {hi}]" if lo is not None and hi is not None else (
            f">= {lo}" if lo is not None else f"<= {hi}")
        raise InvalidInputError(f"{key} must be {span}; got {short_repr(n)}{'; ' + hint if hint else ''}", key=key)
    return n


#: an integer written with more digits than this is beyond every finite number (|x| <= 1.8e308)
MAX_DIGITS = 400


def integer_text(text) -> int:
    """The integer written ``text`` (decimal, ``0o`` octal or ``0x`` hex, with a sign), refusing one
    beyond every finite number before it is converted (Python refuses 4,300 digits with a ValueError
    that names no key): a ValueError saying so, for the reader to place."""
    digits = text.strip().lstrip("+-")
    beyond = ValueError(f"a {len(digits)}-digit integer is beyond the range of numbers (|x| <= 1.8e308)")
    if len(digits) > MAX_DIGITS:
        raise beyond
    base = {"0o": 8, "0x": 16}.get(digits[:2], 10)
    value = int(digits[2:] if base != 10 else digits, base) * (-1 if text.strip().startswith("-") else 1)
    if abs(value) > sys.float_info.max:
        raise beyond
    return value


def check_bool(value, key) -> bool:
    """``value`` as a bool: only ``True``/``False`` (not 0/1, not a string)."""
    if not is_bool(value):
        raise InvalidInputError(f"{key} must be true or false; got {short_repr(value)}", key=key)
    return bool(value)


def check_pairs(points, key, *, max_points=10_000, value_rule=None):
    """``[[t0, v0], [t1, v1], ...]`` (or one number, held from t = 0) as a tuple of float pairs.

    Times increase strictly; every entry is a finite number; at most ``max_points`` pairs.
    ``value_rule`` is a dict of bounds for the values (``check_number`` keywords).
    """
    points = plain(points)
    if is_bool(points) or isinstance(points, numbers.Real):
        points = [[0.0, points]]
    if isinstance(points, (str, bytes, dict)) or not hasattr(points, "__len__"):
        raise InvalidInputError(f"{key} must be a number or a list of [time, value] pairs; "
                                f"got {short_repr(points)}", key=key)
    if len(points) == 0:
        raise InvalidInputError(f"{key} needs at least one [time, value] pair", key=key)
    if len(points) > max_points:
        raise InvalidInputError(f"{key} has {len(points)} pairs; at most {max_points} are accepted", key=key)
    out = []
    for k, pair in enumerate(points):
        pair = plain(pair)
        if isinstance(pair, (str, bytes, dict)) or not hasattr(pair, "__len__") or len(pair) != 2:
            raise InvalidInputError(f"{key}[{k}] must be a [time, value] pair; got {short_repr(pair)}", key=key)
        t = check_number(pair[0], f"{key}[{k}] time")
        v = check_number(pair[1], f"{key}[{k}] value", **(value_rule or {}))
        if out and t <= out[-1][0]:
            raise InvalidInputError(f"{key} times must increase strictly; [{k}] time {t:g} follows "
                                    f"{out[-1][0]:g} (sort the pairs, drop duplicates)", key=key)
        out.append((t, v))
    return tuple(out)


def key_path(parts) -> str:
    """``layers.0.elastic.mu`` from location parts; odd keys (spaces, control characters) as repr."""
    def show(p):
        text = str(p)
        return text if isinstance(p, int) or (text and text.isprintable() and " " not in text) else repr(p)
    return ".".join(show(p) for p in parts)


def one_line(text) -> str:
    """``text`` on one line (newlines and runs of spaces become single spaces)."""
    return " ".join(str(text).split())
