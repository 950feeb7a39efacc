"""Error types and input validation shared by every layer.

``InputError`` is what a user caused (bad number, unknown material, impossible
geometry); the CLI turns it into one line on stderr and exit code 2.
"""
from __future__ import annotations

import math
from typing import Iterable

import numpy as np


class InputError(ValueError):
    """Invalid user input. The message names the parameter and what is wrong.

    Library code speaks in its own parameter names; ``param`` (optional) is the exact text in
    the message that names the parameter (e.g. ``"load_n"``), so that the command line can
    show its flag there instead (``lifepredict.cli.common.guarded`` maps it; a TOML or JSON
    reader's messages name the file's key and carry no ``param``).
    """

    def __init__(self, *args, param: str | None = None):
        super().__init__(*args)
        self.param = param


class ConvergenceError(RuntimeError):
    """A numerical solve did not converge. Carries the iteration history."""

    def __init__(self, message: str, history: Iterable | None = None):
        super().__init__(message)
        self.history = list(history or [])


class OutOfWindowError(InputError):
    """A query lies outside the tested (calibration/training) window."""


def require_finite(name: str, value, unit: str = "") -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number{_u(unit)}, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite{_u(unit)}, got {value!r}")
    return v


def require_positive(name: str, value, unit: str = "") -> float:
    v = require_finite(name, value, unit)
    if v <= 0.0:
        raise InputError(f"{name} must be > 0{_u(unit)}, got {v:g}")
    return v


def require_nonnegative(name: str, value, unit: str = "") -> float:
    v = require_finite(name, value, unit)
    if v < 0.0:
        raise InputError(f"{name} must be >= 0{_u(unit)}, got {v:g}")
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
