"""The tested operating window and the wear calibration that carries it.

A wear coefficient identified on a pin-on-disc test is only valid inside the contact
pressure and sliding velocity window the test covered (theory §7). Every consumer
(surrogate, gear life) checks its operating points with ``OperatingWindow.check``:
one guard, used everywhere.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from lifepredict.errors import InputError, OutOfWindowError, require_positive


@dataclass(frozen=True)
class OperatingWindow:
    """Closed ranges of contact pressure [MPa] and sliding velocity [mm/s] that were tested."""

    pressure_mpa: tuple[float, float]
    velocity_mm_s: tuple[float, float]

    def __post_init__(self):
        for name, (lo, hi), unit in (("pressure", self.pressure_mpa, "MPa"),
                                     ("velocity", self.velocity_mm_s, "mm/s")):
            require_positive(f"window {name} lower bound", lo, unit)
            require_positive(f"window {name} upper bound", hi, unit)
            if hi < lo:
                raise InputError(f"window {name} range is reversed: [{lo:g}, {hi:g}] {unit}")
        object.__setattr__(self, "pressure_mpa", (float(self.pressure_mpa[0]), float(self.pressure_mpa[1])))
        object.__setattr__(self, "velocity_mm_s", (float(self.velocity_mm_s[0]), float(self.velocity_mm_s[1])))

    def contains(self, pressure_mpa, velocity_mm_s) -> np.ndarray:
        """Boolean array: which (p, v) points lie inside (bounds included, 1e-9 relative slack)."""
        p = np.asarray(pressure_mpa, dtype=float)
        v = np.asarray(velocity_mm_s, dtype=float)
        (plo, phi), (vlo, vhi) = self.pressure_mpa, self.velocity_mm_s
        eps = 1e-9
        return ((p >= plo * (1 - eps)) & (p <= phi * (1 + eps))
                & (v >= vlo * (1 - eps)) & (v <= vhi * (1 + eps)))

    def violations(self, pressure_mpa, velocity_mm_s) -> list[str]:
        """Human-readable reasons why points fall outside, naming variable and range."""
        p = np.atleast_1d(np.asarray(pressure_mpa, dtype=float))
        v = np.atleast_1d(np.asarray(velocity_mm_s, dtype=float))
        out = []
        (plo, phi), (vlo, vhi) = self.pressure_mpa, self.velocity_mm_s
        if p.size and (p.min() < plo * (1 - 1e-9) or p.max() > phi * (1 + 1e-9)):
            out.append(f"contact pressure {p.min():.4g}..{p.max():.4g} MPa is outside the tested "
                       f"window [{plo:.4g}, {phi:.4g}] MPa")
        if v.size and (v.min() < vlo * (1 - 1e-9) or v.max() > vhi * (1 + 1e-9)):
            out.append(f"sliding velocity {v.min():.4g}..{v.max():.4g} mm/s is outside the tested "
                       f"window [{vlo:.4g}, {vhi:.4g}] mm/s")
        return out

    def check(self, pressure_mpa, velocity_mm_s, allow_extrapolation: bool = False) -> list[str]:
        """Raise OutOfWindowError for points outside, or return warnings if extrapolation is allowed."""
        problems = self.violations(pressure_mpa, velocity_mm_s)
        if problems and not allow_extrapolation:
            raise OutOfWindowError("; ".join(problems) + " (refusing to extrapolate; pass allow_extrapolation)")
        return [f"EXTRAPOLATED: {m}" for m in problems]

    def to_dict(self) -> dict:
        return {"pressure_mpa": list(self.pressure_mpa), "velocity_mm_s": list(self.velocity_mm_s)}

    @classmethod
    def from_dict(cls, d: dict) -> "OperatingWindow":
        try:
            return cls(tuple(d["pressure_mpa"]), tuple(d["velocity_mm_s"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"window needs pressure_mpa [lo, hi] and velocity_mm_s [lo, hi]: {exc}") from None


@dataclass
class WearCalibration:
    """A fitted wear coefficient with its uncertainty and the window it was fitted in.

    ``kd`` [mm^3/(N*mm) = mm^2/N]; ``kd_ci95`` 95 % interval; ``model`` "archard" or
    "sarkar" (then ``sarkar`` holds A, b, c_m of mu(s) = A exp(-s/c) + b); ``rmse_mm``
    fit residual. ``to_dict`` gives the JSON of ``lifepredict fit``, which
    ``lifepredict report --calibration`` reads back with ``load``.
    """

    kd: float
    kd_ci95: tuple[float, float]
    window: OperatingWindow
    model: str = "archard"
    rmse_mm: float = float("nan")
    n_points: int = 0
    warnings: list[str] = field(default_factory=list)
    ci_method: str = ""
    load_n: float | None = None
    sarkar: dict | None = None
    source: str = ""
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        require_positive("kD", self.kd, "mm^2/N")
        lo, hi = self.kd_ci95
        require_positive("kD CI lower bound", lo, "mm^2/N")
        require_positive("kD CI upper bound", hi, "mm^2/N")
        if not lo <= self.kd <= hi:
            raise InputError(f"kD {self.kd:g} is not inside its CI [{lo:g}, {hi:g}]")
        self.kd_ci95 = (float(lo), float(hi))

    def to_dict(self) -> dict:
        d = {
            "kd": self.kd,
            "kd_ci95": list(self.kd_ci95),
            "rmse_mm": self.rmse_mm,
            "n_points": self.n_points,
            "window": self.window.to_dict(),
            "warnings": list(self.warnings),
            "model": self.model,
            "ci_method": self.ci_method,
            "load_n": self.load_n,
            "sarkar": self.sarkar,
            "source": self.source,
        }
        d.update(self.extra)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "WearCalibration":
        known = {"kd", "kd_ci95", "rmse_mm", "n_points", "window", "warnings", "model", "ci_method",
                 "load_n", "sarkar", "source"}
        try:
            return cls(
                kd=float(d["kd"]),
                kd_ci95=tuple(float(x) for x in d["kd_ci95"]),
                window=OperatingWindow.from_dict(d["window"]),
                model=d.get("model", "archard"),
                rmse_mm=float(d.get("rmse_mm", float("nan")) if d.get("rmse_mm") is not None else float("nan")),
                n_points=int(d.get("n_points", 0)),
                warnings=list(d.get("warnings", [])),
                ci_method=d.get("ci_method", ""),
                load_n=d.get("load_n"),
                sarkar=d.get("sarkar"),
                source=d.get("source", ""),
                extra={k: v for k, v in d.items() if k not in known},
            )
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, InputError):
                raise
            raise InputError(f"calibration is missing or has a bad field: {exc}") from None

    def save(self, path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=2), encoding="utf-8")

    @classmethod
    def load(cls, path) -> "WearCalibration":
        p = Path(path)
        try:
            d = json.loads(p.read_text(encoding="utf-8"))
        except OSError as exc:
            raise InputError(f"cannot read calibration file {p}: {exc.strerror}") from None
        except json.JSONDecodeError as exc:
            raise InputError(f"calibration file {p} is not JSON: {exc}") from None
        return cls.from_dict(d)
