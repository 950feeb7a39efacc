"""The tested operating window and the wear calibration that carries it.

A wear coefficient identified on a pin-on-disc test is only valid inside the contact
pressure and sliding velocity window the test covered (theory §7). Every consumer
(surrogate, gear life, and the report through gear life) checks its operating points with
``OperatingWindow.check``: one guard, one tolerance (``WINDOW_RTOL``), used everywhere.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from lifepredict.errors import PARAM_SLOT, InputError, OutOfWindowError, require_positive

#: Relative tolerance of the window edges. The edges are model values stored as floats
#: (e.g. the GIWM mean pressure at the end of the calibrating test). Recomputing that state
#: elsewhere differs by ~1e-15 (round-off), but a user states the test's duration as a whole
#: number of revolutions, which moves its end by up to half a revolution: with the worn
#: pressure ~ s^-1/2 that is 0.25/N relative in pressure, 9.4e-6 for the 26 526 revolutions of
#: the shipped Si3N4 test (500 m on a 3 mm track). 1e-5 covers tests of >= 25 000 revolutions
#: and stays far below any physical uncertainty of a window (load and radius ~1e-3, the kD
#: interval ~10 %), so nothing that was not tested slips in.
WINDOW_RTOL = 1e-5


def refuse_or_flag(problems: list[str], allow_extrapolation: bool, *, subject: str | None = None,
                   refusal: str = "refusing to extrapolate; pass {param}",
                   param: str = "allow_extrapolation") -> list[str]:
    """Raise OutOfWindowError listing ``problems``, or return them flagged "EXTRAPOLATED: ..."
    when ``allow_extrapolation``; [] when there are none. The refusal/flag rule of every guard.

    The message is "[<subject> is outside the calibration window: ]<problems> (<refusal>)";
    ``refusal`` shows the switch at ``{param}`` (``lifepredict.errors.PARAM_SLOT``): the library
    spells it ``param=True``, a command line shows its flag (``param`` -> flag). A refusal without
    the slot is shown as written (``param`` still names the switch).
    """
    if problems and not allow_extrapolation:
        head = f"{subject} is outside the calibration window: " if subject else ""
        switch = dict(param=param, value=True) if PARAM_SLOT in refusal else dict(param=param)
        raise OutOfWindowError(head + "; ".join(problems) + f" ({refusal})", **switch)
    return [f"EXTRAPOLATED: {m}" for m in problems]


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
        """Boolean array: which (p, v) points lie inside (edges included, WINDOW_RTOL slack)."""
        p = np.asarray(pressure_mpa, dtype=float)
        v = np.asarray(velocity_mm_s, dtype=float)
        (plo, phi), (vlo, vhi) = self._edges()
        return (p >= plo) & (p <= phi) & (v >= vlo) & (v <= vhi)

    def _edges(self):
        """The closed ranges widened by WINDOW_RTOL: the one place the tolerance is applied."""
        t = WINDOW_RTOL
        return tuple((lo * (1.0 - t), hi * (1.0 + t)) for lo, hi in (self.pressure_mpa, self.velocity_mm_s))

    def violations(self, pressure_mpa, velocity_mm_s) -> list[str]:
        """Human-readable reasons why points fall outside, naming variable and range.

        Ranges are printed to 4 significant digits, more where that would hide how close
        to an edge a value is (1.7400 vs 1.741 looked like a rounding artefact).
        """
        p = np.atleast_1d(np.asarray(pressure_mpa, dtype=float))
        v = np.atleast_1d(np.asarray(velocity_mm_s, dtype=float))
        out = []
        for (lo_t, hi_t), (lo, hi), vals, what, unit in (
                (self._edges()[0], self.pressure_mpa, p, "contact pressure", "MPa"),
                (self._edges()[1], self.velocity_mm_s, v, "sliding velocity", "mm/s")):
            if not vals.size:
                continue
            vmin, vmax = float(vals.min()), float(vals.max())
            low, high = vmin < lo_t, vmax > hi_t
            if low or high:
                digits = 4  # more only where the violated edge and the value would print alike
                while digits < 10 and ((low and f"{vmin:.{digits}g}" == f"{lo:.{digits}g}") or
                                       (high and f"{vmax:.{digits}g}" == f"{hi:.{digits}g}")):
                    digits += 1
                g = f".{digits}g"
                out.append(f"{what} {vmin:{g}}..{vmax:{g}} {unit} is outside the tested window "
                           f"[{lo:{g}}, {hi:{g}}] {unit}")
        return out

    def check(self, pressure_mpa, velocity_mm_s, allow_extrapolation: bool = False, *, also=(),
              subject: str | None = None,
              refusal: str = "refusing to extrapolate; pass {param}",
              param: str = "allow_extrapolation") -> list[str]:
        """THE window guard (surrogate, gear life and, through life, the report use it).

        Points outside (``contains`` with the WINDOW_RTOL edges), worded by ``violations``,
        plus any problems the caller found itself (``also``: a surrogate's training
        envelope) raise OutOfWindowError, or with ``allow_extrapolation`` come back as
        "EXTRAPOLATED: ..." warnings (see :func:`refuse_or_flag` for the message).
        """
        return refuse_or_flag(list(also) + self.violations(pressure_mpa, velocity_mm_s), allow_extrapolation,
                              subject=subject, refusal=refusal, param=param)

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
        if lo > hi:   # the order first: "kD not inside" would hide that the bounds are swapped
            raise InputError(f"{PARAM_SLOT} LO:HI must have LO < HI, got {lo:g}:{hi:g}", param="kd_ci95")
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
        """Strict JSON (a NaN rmse_mm is written as null, which ``from_dict`` reads back as NaN),
        so that ``load`` reads it."""
        from lifepredict.files import to_jsonable

        Path(path).write_text(json.dumps(to_jsonable(self.to_dict()), indent=2, allow_nan=False), encoding="utf-8")

    @classmethod
    def load(cls, path) -> "WearCalibration":
        """Read a calibration JSON checked by ``lifepredict.schema.CALIBRATION`` (types, ranges,
        key names; messages name the file and the key)."""
        from lifepredict.calibration.materials import check_recorded_names
        from lifepredict.schema import check_calibration, load_json

        p = Path(path)
        where = f"calibration file {p.name}"
        return cls.from_dict(check_recorded_names(check_calibration(load_json(p, "calibration file"), where), where))


def parse_kd_ci(text: str, kd: float, flag: str = "--kd-ci") -> tuple[float, float]:
    """The ``LO:HI`` 95 % interval of a command line's kD (``report --kd-ci``), checked: two
    numbers, each a valid kD, LO < HI (named as such: a swapped pair is not "kD outside"), and
    ``kd`` inside. The one parse of the flag."""
    from lifepredict.schema import CALIBRATION, check_value

    parts = str(text).split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        lo, hi = (float(x) for x in parts)
    except ValueError:
        raise InputError(f"{flag} must look like LO:HI, got {text!r}") from None
    lo, hi = check_value(flag, [lo, hi], CALIBRATION["kd_ci95"])
    if not lo < hi:
        raise InputError(f"{flag} LO:HI must have LO < HI, got {lo:g}:{hi:g}"
                         + (" (omit it for no interval)" if lo == hi else ""))
    if not lo <= kd <= hi:
        raise InputError(f"--kd {kd:g} is not inside {flag} [{lo:g}, {hi:g}]")
    return lo, hi
