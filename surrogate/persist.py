"""Save and load surrogate models with skops (no pickle: loading cannot run arbitrary code).

The file holds the fitted estimator with its training-set hash (``training_hash_``,
``source_table_hash_``), training envelope (``envelope_``), calibration window and the
sweep's provenance; ``load_model`` refuses files that contain any type outside the
short allow-list below.
"""
from __future__ import annotations

from pathlib import Path

from lifepredict.errors import InputError

from surrogate.model import WearSurrogate

MODEL_FILE = "model.skops"

# Everything a WearSurrogate file may contain beyond what skops trusts by default.
TRUSTED_TYPES = [
    "surrogate.model.WearSurrogate",
    "sklearn.gaussian_process._gpr.GaussianProcessRegressor",
    "sklearn.gaussian_process.kernels.ConstantKernel",
    "sklearn.gaussian_process.kernels.Matern",
    "sklearn.gaussian_process.kernels.Product",
    "sklearn.gaussian_process.kernels.Sum",
    "sklearn.gaussian_process.kernels.WhiteKernel",
]


def model_path(path) -> Path:
    """A model file, or the model.skops inside a build directory."""
    p = Path(path)
    return p / MODEL_FILE if p.is_dir() else p


def save_model(model: WearSurrogate, path) -> Path:
    import skops.io as sio

    if not hasattr(model, "gp_"):
        raise InputError("the surrogate is not fitted; nothing to save")
    p = model_path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    sio.dump(model, p)
    return p


def load_model(path) -> WearSurrogate:
    import skops.io as sio

    p = model_path(path)
    if not p.exists():
        raise InputError(f"no surrogate model at {p} (build one with 'lifepredict surrogate build')")
    try:
        untrusted = sio.get_untrusted_types(file=p)
    except Exception as exc:  # skops raises a variety of errors for non-skops files
        raise InputError(f"{p} is not a skops surrogate file: {exc}") from None
    unknown = sorted(set(untrusted) - set(TRUSTED_TYPES))
    if unknown:
        raise InputError(f"{p} contains types outside the surrogate allow-list, refusing to load: {unknown}")
    model = sio.load(p, trusted=untrusted)
    if not isinstance(model, WearSurrogate):
        raise InputError(f"{p} holds a {type(model).__name__}, not a WearSurrogate")
    return model
