"""Checks of a loaded model's attributes: a model file whose object tree was edited (a key of
``envelope_`` renamed, a number replaced by a string or a subtree, an attribute dropped) loads
in both skops readers, since skops checks types, not the estimator's own invariants; without
these checks its first query would fail with a KeyError or TypeError far from the file.

``surrogate.persist`` calls the estimator's ``_validate_loaded()`` after every load (either
reader) and turns what it raises (TypeError, ValueError, InputError) into one InputError that
names the file. The FittedGPs are checked by ``FittedGP.validate`` (surrogate.persist); here
only their feature dimension against the model's.

Layer: ``surrogate`` (numpy only; no import of the estimators, which import this lazily).
"""
from __future__ import annotations

import math
from numbers import Integral, Real

import numpy as np


def real(value, what: str, *, lo: float | None = None, positive: bool = False) -> float:
    """A finite real number (int or float, not bool), >= ``lo`` / > 0 if asked."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, Real):
        raise TypeError(f"{what} is a {type(value).__name__}, not a number")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{what} = {v!r} is not finite")
    if positive and not v > 0 or lo is not None and not v >= lo:
        raise ValueError(f"{what} = {v!r} is out of range")
    return v


def integer(value, what: str, *, optional: bool = False) -> None:
    """An int (not bool); None too if ``optional``."""
    if value is None and optional:
        return
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, Integral):
        raise TypeError(f"{what} is a {type(value).__name__}, not an integer")


def flag(value, what: str) -> None:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{what} is a {type(value).__name__}, not True/False")


def text(value, what: str) -> None:
    if not isinstance(value, str):
        raise TypeError(f"{what} is a {type(value).__name__}, not a string")


def texts(value, what: str) -> None:
    """A list or tuple of strings."""
    if not isinstance(value, (list, tuple)):
        raise TypeError(f"{what} is a {type(value).__name__}, not a list of names")
    for i, v in enumerate(value):
        text(v, f"{what}[{i}]")


def numbers(value, what: str, n: int, *, positive: bool = False) -> list[float]:
    """A list or tuple of ``n`` finite numbers (> 0 if ``positive``)."""
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise TypeError(f"{what} is not a list of {n} numbers")
    return [real(v, f"{what}[{i}]", positive=positive) for i, v in enumerate(value)]


def interval(value, what: str, *, positive: bool = False) -> None:
    """[lo, hi]: a list or tuple of two finite numbers with lo <= hi."""
    lo, hi = numbers(value, what, 2, positive=positive)
    if not lo <= hi:
        raise ValueError(f"{what} = [{lo!r}, {hi!r}] has lo > hi")


def mapping(value, what: str, keys=None, *, subset: bool = False) -> dict:
    """A dict; with ``keys``: exactly those keys (``subset``: no others)."""
    if not isinstance(value, dict):
        raise TypeError(f"{what} is a {type(value).__name__}, not a dict")
    if keys is not None:
        have, want = set(value), set(keys)
        if have - want or not subset and want - have:
            raise ValueError(f"{what} has the keys {sorted(map(str, have))}, expected {sorted(want)}")
    return value


def required(model, names) -> None:
    """Every attribute in ``names`` is present (a renamed or dropped attribute is refused)."""
    missing = [n for n in names if not hasattr(model, n)]
    if missing:
        raise ValueError(f"the model lacks the attributes {missing}")


def gp_dimension(gp, n_features: int, what: str) -> None:
    """A FittedGP (or None) trained on ``n_features`` features, the number the model builds."""
    if gp is None:
        return
    X = getattr(gp, "X_train", None)
    if not isinstance(X, np.ndarray) or X.ndim != 2 or X.shape[1] != n_features:
        raise ValueError(f"{what} was not trained on the model's {n_features} features")


def check_wear_surrogate(model) -> None:
    """The attributes of a loaded ``surrogate.model.WearSurrogate`` that its queries use."""
    required(model, ("band_sigma", "allow_extrapolation", "calibration_window", "geometry", "kd_ratio_range",
                     "simulator", "pressure", "gp_", "envelope_", "n_training_points_", "training_hash_"))
    real(model.band_sigma, "band_sigma", lo=0.0)
    integer(getattr(model, "n_restarts_optimizer", 0), "n_restarts_optimizer")
    integer(getattr(model, "random_state", None), "random_state", optional=True)
    flag(model.allow_extrapolation, "allow_extrapolation")
    if model.calibration_window is not None:
        from lifepredict.calibration.window import OperatingWindow

        OperatingWindow.from_dict(mapping(model.calibration_window, "calibration_window"))
    texts(model.geometry, "geometry")
    interval(model.kd_ratio_range, "kd_ratio_range")
    text(model.simulator, "simulator")
    text(model.pressure, "pressure")
    real(getattr(model, "friction_gap_", 0.0), "friction_gap_", lo=0.0)
    if hasattr(model, "band_scale_"):
        numbers(model.band_scale_, "band_scale_", 2, positive=True)   # (without, with friction)
    env = mapping(model.envelope_, "envelope_", ("pi_s", "load_group", "friction", "geometry", "kd_ratio"))
    for k in ("pi_s", "load_group"):
        interval(env[k], f"envelope_[{k!r}]", positive=True)
    for k in ("friction", "kd_ratio"):
        interval(env[k], f"envelope_[{k!r}]")
    texts(env["geometry"], "envelope_['geometry']")
    low = getattr(model, "low_fidelity_", None)
    if low is not None:
        text(mapping(low, "low_fidelity_").get("training_hash"), "low_fidelity_['training_hash']")
    integer(model.n_training_points_, "n_training_points_")
    integer(getattr(model, "n_features_in_", 0), "n_features_in_")
    text(model.training_hash_, "training_hash_")
    text(getattr(model, "source_table_hash_", ""), "source_table_hash_")
    provenance(model)
    gp_dimension(model.gp_, 3, "gp_")
    gp_dimension(getattr(model, "gp_low_", None), 3, "gp_low_")


def provenance(model) -> None:
    """``provenance_`` (if present) a dict, as the builds write it."""
    if hasattr(model, "provenance_"):
        mapping(model.provenance_, "provenance_")
