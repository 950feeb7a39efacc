"""Error types and input validation shared by every layer.

``InputError`` is what a user caused (bad number, unknown material, impossible
geometry); the CLI turns it into one line on stderr and exit code 2.
"""
from __future__ import annotations

import math
from typing import Iterable

import numpy as np


#: Where a message shows the parameter it is about: ``InputError("{param} must be > 0", param="load_n")``.
PARAM_SLOT = "{param}"


class InputError(ValueError):
    """Invalid user input. The message names the parameter and what is wrong.

    ``param`` (optional): the library's name of the parameter at fault (``"load_n"``,
    ``"mesh_size"``, ``"allow_extrapolation"``), the key by which a command line finds its flag
    (``lifepredict.cli.common.PARAM_FLAGS``, one table). The message shows the parameter at
    ``PARAM_SLOT``: ``str(exc)`` puts the library's spelling there (``spelled``; default
    ``param``, or ``param=value`` when a ``value`` is suggested: ``ci='profile'``), a command
    line its flag (:meth:`shown_as`: ``--ci profile``). No text of a message is ever searched:
    a message without the slot is shown as written (a TOML or JSON reader's messages name the
    file's key and carry no ``param``). ``suggest``: the message advises setting the parameter
    (``refine {param}``) rather than blaming its value, so a command line shows its flag whether
    or not it was given (as for a suggested ``value``).
    """

    def __init__(self, *args, param: str | None = None, value=None, spelled: str | None = None,
                 suggest: bool = False):
        super().__init__(*args)
        self.param = param
        self.value = value
        self.suggest = bool(suggest)
        if spelled is None and param is not None:
            spelled = param if value is None else f"{param}={value!r}"
        self.spelled = spelled

    @property
    def template(self) -> str:
        """The message with the parameter's slot (``PARAM_SLOT``) still open."""
        return super().__str__()

    @property
    def has_slot(self) -> bool:
        return self.param is not None and PARAM_SLOT in self.template

    def shown_as(self, flag: str) -> str:
        """The message with the parameter shown as ``flag`` (and a suggested value after it:
        ``--ci profile``; ``True`` is the switch itself: ``--force``)."""
        if self.value is not None and self.value is not True:
            flag = f"{flag} {self.value}"
        return self.template.replace(PARAM_SLOT, flag)

    def __str__(self) -> str:
        return self.template.replace(PARAM_SLOT, self.spelled) if self.param is not None else self.template


class ParamText(str):
    """A warning's text about a parameter: the ``str`` is the library's wording, ``param`` /
    ``template`` / :meth:`shown_as` as in :class:`InputError` (a command line shows its flag:
    ``load_n = 80 N overrides ...`` -> ``--load = 80 N overrides ...``)."""

    def __new__(cls, template: str, param: str, spelled: str | None = None):
        obj = super().__new__(cls, template.replace(PARAM_SLOT, spelled or param))
        obj.template, obj.param = template, param
        return obj

    def shown_as(self, flag: str) -> str:
        return self.template.replace(PARAM_SLOT, flag)

    def __reduce__(self):
        return (str, (str(self),))       # a copy / pickle is the plain text


class ConvergenceError(RuntimeError):
    """A numerical solve did not converge. Carries the iteration history."""

    def __init__(self, message: str, history: Iterable | None = None):
        super().__init__(message)
        self.history = list(history or [])


class OutOfWindowError(InputError):
    """A query lies outside the tested (calibration/training) window."""


def param_error(name: str, param: str | None, text: str) -> InputError:
    """``InputError("<name> <text>")``; with ``param`` the name is the parameter's slot (spelled ``name``)."""
    if param is None:
        return InputError(f"{name} {text}")
    return InputError(f"{PARAM_SLOT} {text}", param=param, spelled=name)


def require_finite(name: str, value, unit: str = "", *, param: str | None = None) -> float:
    """``value`` as a finite float. ``name``: the words of the message; ``param`` (optional): the
    parameter's name a command line maps to its flag (see :class:`InputError`)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise param_error(name, param, f"must be a number{_u(unit)}, got {value!r}") from None
    if not math.isfinite(v):
        raise param_error(name, param, f"must be finite{_u(unit)}, got {value!r}")
    return v


def require_positive(name: str, value, unit: str = "", *, param: str | None = None) -> float:
    v = require_finite(name, value, unit, param=param)
    if v <= 0.0:
        raise param_error(name, param, f"must be > 0{_u(unit)}, got {v:g}")
    return v


def require_nonnegative(name: str, value, unit: str = "", *, param: str | None = None) -> float:
    v = require_finite(name, value, unit, param=param)
    if v < 0.0:
        raise param_error(name, param, f"must be >= 0{_u(unit)}, got {v:g}")
    return v


def require_poisson(name: str, value) -> float:
    v = require_finite(name, value)
    if not (-1.0 < v < 0.5):
        raise InputError(f"{name} (Poisson's ratio) must lie in (-1, 0.5), got {v:g}")
    return v


def require_array(name: str, values, *, positive: bool = False, nonnegative: bool = False) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numeric") from None
    if a.size == 0:
        raise InputError(f"{name} is empty")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} contains NaN or infinite values")
    if positive and np.any(a <= 0):
        raise InputError(f"{name} must be > 0 everywhere")
    if nonnegative and np.any(a < 0):
        raise InputError(f"{name} must be >= 0 everywhere")
    return a


def _u(unit: str) -> str:
    return f" [{unit}]" if unit else ""
