"""Design of experiments for the surrogate training sweep, in dimensionless form.

The pin wear problem of the GIWM (theory §3.1) depends on the inputs FN, RP, Ec, kD and s
only through two groups (plus friction through Sarkar's law, eq. 2.36):

* ``Pi_s = sqrt(FN / (Ec^2 RP kD s))`` -- theory §4, the system parameter of the FE criterion;
* the load group ``lambda = FN / (Ec RP^2)`` -- it sets a0/RP = (3 lambda/4)^(1/3) (eq. 3.2)
  and with it how deep the pin cap is worn relative to its radius.

The Latin hypercube (``scipy.stats.qmc``, seeded) therefore samples Pi_s, lambda and the
friction coefficient mu; geometry class and the kD ratio of the bodies are carried as
inputs for the FE simulator (the GIWM twin only covers a sphere wearing against a hard
disc, kD ratio 0). Each dimensionless point is realised as one physical case on a fixed
reference pin (``ReferenceScales``); a case is one run to ``run_distance_mm``, sampled at
log-spaced output distances, so one case covers Pi_s from its end value up to
``sqrt(output_span)`` times it.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from lifepredict.errors import InputError, require_positive
from lifepredict.physics.criterion import pi_s
from lifepredict.physics.sarkar import sarkar_factor

if TYPE_CHECKING:   # annotations only; pandas is imported where a table is made
    import pandas as pd

GEOMETRIES = ("sphere", "cylinder", "tooth")

# Columns of a design table (one row per case), in the order the LHS dimensions use.
DESIGN_COLUMNS = ("pi_s", "load_group", "friction", "geometry", "kd_ratio")


def sarkar_kd(kd, friction):
    """Friction-modified Archard coefficient kD_eff = kD sqrt(1 + 3 mu^2) (eq. 2.36)."""
    return np.asarray(kd, dtype=float) * sarkar_factor(friction)


def load_group(load_n, radius_mm, ec_mpa):
    """lambda = FN / (Ec RP^2): sets a0/RP (eq. 3.2) and the worn depth per radius."""
    f, r, e = (np.asarray(v, dtype=float) for v in (load_n, radius_mm, ec_mpa))
    return f / (e * r * r)


@dataclass(frozen=True)
class DesignSpace:
    """Ranges of the dimensionless inputs. A range with lo == hi holds that input fixed.

    ``pi_s`` is Pi_s at the END of each run (its smallest value in the case) and is
    sampled log-uniformly, as is ``load_group``; ``friction`` and ``kd_ratio`` are uniform;
    ``geometry`` is a categorical choice among GEOMETRIES. The defaults keep the worn cap
    shallow (closed-form depth / RP = lambda / (sqrt(pi) Pi_s) <= 0.06) and reach from the
    elastic-dominated start (Pi_s ~ 0.3, near point A of theory §4) to Pi_s = 1e-3, well past
    point B (Pi_s = 0.009).
    """

    pi_s: tuple[float, float] = (1e-3, 3e-2)
    load_group: tuple[float, float] = (1e-7, 1e-4)
    friction: tuple[float, float] = (0.0, 1.0)
    geometry: tuple[str, ...] = ("sphere",)
    kd_ratio: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        for name in ("pi_s", "load_group"):
            lo, hi = getattr(self, name)
            require_positive(f"design {name} lower bound", lo)
            if hi < lo:
                raise InputError(f"design {name} range is reversed: [{lo:g}, {hi:g}]")
        for name in ("friction", "kd_ratio"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo < 0 or hi < lo:
                raise InputError(f"design {name} range must be finite, >= 0 and ordered, got [{lo}, {hi}]")
        if not self.geometry or any(g not in GEOMETRIES for g in self.geometry):
            raise InputError(f"design geometry must be a non-empty subset of {GEOMETRIES}, got {self.geometry}")

    def to_dict(self) -> dict:
        return {k: list(v) for k, v in asdict(self).items()}


@dataclass(frozen=True)
class ReferenceScales:
    """The physical pin on which each dimensionless case is realised.

    Defaults: the Si3N4 pin of theory §3.4 / 6.2 (RP = 0.794 mm; Ec of Si3N4 on Si3N4 from
    eq. 3.1 = 161.3 GPa) run to 100 mm. Any other choice gives the same
    dimensionless answer (only the groups above enter); the scales only set the numbers.
    ``sliding_per_cycle_mm`` (one revolution on the 3 mm track of theory §6.2) converts
    distance to cycles in the table; the GIWM twin's wear depends on distance only.
    """

    radius_mm: float = 0.794
    ec_mpa: float = 161_290.322580645  # 1/(2*(1-0.24^2)/304000), eq. 3.1
    distance_mm: float = 100.0
    sliding_per_cycle_mm: float = 2.0 * math.pi * 3.0

    def to_dict(self) -> dict:
        return asdict(self)


def unit_hypercube(n_dims: int, n_cases: int, seed: int = 0) -> np.ndarray:
    """(n_cases, n_dims) points of a seeded, scrambled Latin hypercube in the unit cube."""
    n = int(n_cases)
    if n < 1:
        raise InputError(f"number of cases must be >= 1, got {n_cases}")
    from scipy.stats import qmc

    return qmc.LatinHypercube(d=int(n_dims), seed=int(seed)).random(n)


def uniform(u, lo, hi):
    """Unit-cube coordinates ``u`` mapped linearly onto [lo, hi] (arrays broadcast)."""
    return lo + u * (hi - lo)


def log_uniform(u, lo, hi):
    """Unit-cube coordinates ``u`` mapped log-uniformly onto [lo, hi] (lo, hi > 0; arrays broadcast)."""
    return np.exp(np.log(lo) + u * (np.log(hi) - np.log(lo)))


def latin_hypercube(space: DesignSpace, n_cases: int, seed: int = 0) -> pd.DataFrame:
    """``n_cases`` points of a seeded, scrambled Latin hypercube over ``space``.

    Fixed inputs (lo == hi, one geometry) still take an LHS dimension so that the points
    of the varied inputs do not depend on which inputs are held fixed elsewhere.
    """
    u = unit_hypercube(len(DESIGN_COLUMNS), n_cases, seed)
    import pandas as pd  # here, not at import: loading a model needs no pandas (~0.5 s)

    geometry_index = np.minimum((u[:, 3] * len(space.geometry)).astype(int), len(space.geometry) - 1)
    return pd.DataFrame({
        "pi_s": log_uniform(u[:, 0], *space.pi_s),
        "load_group": log_uniform(u[:, 1], *space.load_group),
        "friction": uniform(u[:, 2], *space.friction),
        "geometry": [space.geometry[i] for i in geometry_index],
        "kd_ratio": uniform(u[:, 4], *space.kd_ratio),
    })


@dataclass(frozen=True)
class PhysicalCase:
    """One simulator run to ``run_distance_mm``: inputs in N, mm, MPa; ``kd`` is the base (Sarkar) coefficient [mm^2/N]."""

    load_n: float
    radius_mm: float
    ec_mpa: float
    kd: float
    friction: float
    run_distance_mm: float
    sliding_per_cycle_mm: float
    geometry: str = "sphere"
    kd_ratio: float = 0.0
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("extra")
        return d


def realise(design: pd.DataFrame, scales: ReferenceScales = ReferenceScales()) -> list[PhysicalCase]:
    """Physical cases for a design table: FN = lambda Ec RP^2; kD from Pi_s at the end distance.

    Inverting theory §4 at s = distance: kD_eff = FN / (Ec^2 RP s Pi_s^2); the base kD then
    follows from Sarkar's factor (eq. 2.36) so that Pi_s is that of the effective coefficient.
    """
    missing = [c for c in DESIGN_COLUMNS if c not in design.columns]
    if missing:
        raise InputError(f"design table lacks columns {missing}")
    r, e, s = scales.radius_mm, scales.ec_mpa, scales.distance_mm
    load = design["load_group"].to_numpy(float) * e * r * r
    # Pi_s ~ kD^-1/2 (eq. 3.15b): the kD that gives the target is (Pi_s at kD = 1 / target)^2,
    # through the one Pi_s function; then the base kD through the one Sarkar factor.
    kd_eff = (pi_s(load, r, e, 1.0, s) / design["pi_s"].to_numpy(float)) ** 2
    mu = design["friction"].to_numpy(float)
    kd = kd_eff / sarkar_factor(mu)
    return [PhysicalCase(float(load[i]), r, e, float(kd[i]), float(mu[i]), s, scales.sliding_per_cycle_mm,
                         str(design["geometry"].iloc[i]), float(design["kd_ratio"].iloc[i]))
            for i in range(len(design))]
