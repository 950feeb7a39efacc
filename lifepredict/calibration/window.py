"""The tested operating window and the wear calibration that carries it.

A wear coefficient identified on a pin-on-disc test is only valid inside the contact
pressure and sliding velocity window the test covered (theory §7). Every consumer
(surrogate, gear life, and the report through gear life) checks its operating points with
``OperatingWindow.check``: one guard, one tolerance (``WINDOW_RTOL``), used everywhere.

The window policy, also one (``swept_window``): the window is the set of (p, v) states the tests
swept. A test's pressure sweeps from its unworn Hertz peak down to its worn mean pressure at the
end of the test (the GIWM, theory §3.1; a flat pin: FN/A throughout); its speeds are the recorded
ones, widened by the velocity tolerance (``tolerance_band``: x/ ``velocity_tolerance``, default
``DEFAULT_VELOCITY_TOLERANCE``); the window is the union of the tests' boxes. No other code
widens a window.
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

#: The velocity tolerance of a test (``lifepredict fit --velocity-tolerance``): a test covers its
#: recorded speeds v_lo..v_hi widened to v_lo/f..v_hi*f. Why a factor and why 2: a pin-on-disc
#: test at one speed says nothing about another speed, but kD of a dry ceramic contact moves
#: with speed through the flash temperature, which rises like v^(1/2) to v (Peclet number of
#: order one for the Si3N4 tests: a ~ 0.1 mm, 400 mm/s, kappa ~ 10 mm^2/s); a factor 2 in speed
#: changes it by 41-100 %, the scatter of kD between nominally equal tests (+-40-60 %, theory
#: §8.10). A wider factor is the user's stated choice (recorded in the calibration); f = 1 keeps
#: only the recorded speeds and is refused for a test that ran at one speed (a zero-width window).
DEFAULT_VELOCITY_TOLERANCE = 2.0
VELOCITY_TOLERANCE_RULE = ("each test covers the contact pressures it swept (unworn Hertz p_max down to the "
                           "worn mean pressure at its end) at its recorded speeds v_lo..v_hi widened to "
                           "v_lo/f..v_hi*f (f = velocity_tolerance); the window is the union over the tests")


def tolerance_band(v_lo: float, v_hi: float, factor: float) -> tuple[float, float]:
    """The speeds a test at v_lo..v_hi [mm/s] covers with the velocity tolerance ``factor``:
    (v_lo/factor, v_hi*factor). THE widening rule of a velocity window (docs/calibration.md)."""
    f = float(factor)
    if not (f >= 1.0) or f != f or f == float("inf"):
        raise InputError(f"{PARAM_SLOT} must be a factor >= 1, got {factor!r}", param="velocity_tolerance")
    return float(v_lo) / f, float(v_hi) * f


@dataclass(frozen=True)
class SweptStates:
    """The (p, v) states one test swept: ``pressure_mpa`` (worn mean at the end, unworn Hertz peak)
    and ``velocity_mm_s`` (the recorded speed range, before the tolerance)."""

    label: str
    pressure_mpa: tuple[float, float]
    velocity_mm_s: tuple[float, float]

    def to_dict(self) -> dict:
        return {"label": self.label, "pressure_mpa": list(self.pressure_mpa), "velocity_mm_s": list(self.velocity_mm_s)}


def swept_window(sweeps, velocity_tolerance: float = DEFAULT_VELOCITY_TOLERANCE) -> "OperatingWindow":
    """THE window policy: the union over ``sweeps`` (``SweptStates``) of each test's pressure sweep
    times its speeds widened by ``tolerance_band``. Refuses a zero-width velocity band (a test at
    one speed with ``velocity_tolerance`` 1): never a silent window of one speed."""
    sweeps = list(sweeps)
    if not sweeps:
        raise InputError("a window needs at least one test")
    boxes = []
    for sw in sweeps:
        vlo, vhi = tolerance_band(*sw.velocity_mm_s, velocity_tolerance)
        if not vhi > vlo:
            raise InputError(f"{sw.label}: ran at one speed ({sw.velocity_mm_s[0]:g} mm/s) and {PARAM_SLOT} is "
                             f"{velocity_tolerance:g}: its velocity window would have zero width; give a factor > 1 "
                             f"(default {DEFAULT_VELOCITY_TOLERANCE:g})", param="velocity_tolerance")
        boxes.append(((min(sw.pressure_mpa), max(sw.pressure_mpa)), (vlo, vhi)))
    return OperatingWindow.union(boxes)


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
    """Closed ranges of contact pressure [MPa] and sliding velocity [mm/s] that were tested.

    ``boxes``: for a campaign whose tests' states do not fill one rectangle, the tests' (p, v)
    boxes ((p_lo, p_hi), (v_lo, v_hi)); the window is their union and ``pressure_mpa`` /
    ``velocity_mm_s`` its bounding ranges. Empty: the window is the one rectangle."""

    pressure_mpa: tuple[float, float]
    velocity_mm_s: tuple[float, float]
    boxes: tuple = ()

    @classmethod
    def union(cls, boxes) -> "OperatingWindow":
        """The union of (p, v) boxes: one rectangle when that is what they fill (a box inside
        another is dropped; boxes of equal speeds whose pressures overlap merge), else their list."""
        bs = sorted({((float(a), float(b)), (float(c), float(d))) for (a, b), (c, d) in boxes})
        merged = True
        while merged and len(bs) > 1:
            merged = False
            for i in range(len(bs)):
                for j in range(len(bs)):
                    if i == j:
                        continue
                    (p1, v1), (p2, v2) = bs[i], bs[j]
                    inside = p1[0] >= p2[0] and p1[1] <= p2[1] and v1[0] >= v2[0] and v1[1] <= v2[1]
                    same_v = v1 == v2 and p1[0] <= p2[1] and p2[0] <= p1[1]
                    same_p = p1 == p2 and v1[0] <= v2[1] and v2[0] <= v1[1]
                    if inside or same_v or same_p:
                        new = ((min(p1[0], p2[0]), max(p1[1], p2[1])), (min(v1[0], v2[0]), max(v1[1], v2[1])))
                        bs = [b for k, b in enumerate(bs) if k not in (i, j)] + [new]
                        merged = True
                        break
                if merged:
                    break
        p = (min(b[0][0] for b in bs), max(b[0][1] for b in bs))
        v = (min(b[1][0] for b in bs), max(b[1][1] for b in bs))
        return cls(p, v, tuple(sorted(bs)) if len(bs) > 1 else ())

    def __post_init__(self):
        for name, (lo, hi), unit in (("pressure", self.pressure_mpa, "MPa"),
                                     ("velocity", self.velocity_mm_s, "mm/s")):
            require_positive(f"window {name} lower bound", lo, unit)
            require_positive(f"window {name} upper bound", hi, unit)
            if hi < lo:
                raise InputError(f"window {name} range is reversed: [{lo:g}, {hi:g}] {unit}")
        object.__setattr__(self, "pressure_mpa", (float(self.pressure_mpa[0]), float(self.pressure_mpa[1])))
        object.__setattr__(self, "velocity_mm_s", (float(self.velocity_mm_s[0]), float(self.velocity_mm_s[1])))
        boxes = tuple(((float(a), float(b)), (float(c), float(d))) for (a, b), (c, d) in self.boxes)
        for (a, b), (c, d) in boxes:
            if not (self.pressure_mpa[0] <= a <= b <= self.pressure_mpa[1]
                    and self.velocity_mm_s[0] <= c <= d <= self.velocity_mm_s[1]):
                raise InputError(f"window box [{a:g}, {b:g}] MPa x [{c:g}, {d:g}] mm/s is not inside the window's "
                                 "ranges (or is reversed)")
        object.__setattr__(self, "boxes", boxes)

    def contains(self, pressure_mpa, velocity_mm_s) -> np.ndarray:
        """Boolean array: which (p, v) points lie inside (edges included, WINDOW_RTOL slack)."""
        p = np.asarray(pressure_mpa, dtype=float)
        v = np.asarray(velocity_mm_s, dtype=float)
        out = np.zeros(np.broadcast(p, v).shape, dtype=bool)
        for (plo, phi), (vlo, vhi) in self._box_edges():
            out |= (p >= plo) & (p <= phi) & (v >= vlo) & (v <= vhi)
        return out

    def _edges(self):
        """The closed ranges widened by WINDOW_RTOL: the one place the tolerance is applied."""
        return self._widen((self.pressure_mpa, self.velocity_mm_s))

    @staticmethod
    def _widen(box):
        t = WINDOW_RTOL
        return tuple((lo * (1.0 - t), hi * (1.0 + t)) for lo, hi in box)

    def _box_edges(self):
        """Every box of the union (the one rectangle when ``boxes`` is empty), WINDOW_RTOL-widened."""
        return [self._widen(b) for b in (self.boxes or ((self.pressure_mpa, self.velocity_mm_s),))]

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
        if not out and self.boxes:
            pp, vv = np.broadcast_arrays(p, v)
            miss = ~self.contains(pp, vv)
            if np.any(miss):
                k = int(np.flatnonzero(miss)[0])
                tested = "; ".join(f"{a:.4g}..{b:.4g} MPa at {c:.4g}..{d:.4g} mm/s" for (a, b), (c, d) in self.boxes)
                out.append(f"(contact pressure, sliding velocity) = ({pp.flat[k]:.4g} MPa, {vv.flat[k]:.4g} mm/s) "
                           f"lies between the tested states ({tested})")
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
        d = {"pressure_mpa": list(self.pressure_mpa), "velocity_mm_s": list(self.velocity_mm_s)}
        if self.boxes:
            d["boxes"] = [{"pressure_mpa": list(p), "velocity_mm_s": list(v)} for p, v in self.boxes]
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "OperatingWindow":
        try:
            boxes = tuple((tuple(b["pressure_mpa"]), tuple(b["velocity_mm_s"])) for b in d.get("boxes") or ())
            return cls(tuple(d["pressure_mpa"]), tuple(d["velocity_mm_s"]), boxes)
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
