"""Simulators that turn one training case into wear depth at a few output distances.

``giwm`` (low fidelity): the Global Incremental Wear Model of theory §3.1,
``lifepredict.physics.giwm.pin_wear``, soft spherical pin on a hard disc (wear on the pin only).
Friction enters through Sarkar's law (eq. 2.36) as kD_eff = kD sqrt(1 + 3 mu^2);
for a constant mu that is exactly the friction-modified GIWM.

``fe`` (high fidelity, the default of ``lifepredict surrogate build``): the FE wear
processor, ``fem.wear_scenes.simulate_pin_wear`` (local Archard wear, theory §5 / eq. 4.9, on the
scikit-fem contact core). Which FE model answers a case is fem's choice: the 2D axisymmetric
one at friction 0, the 3D half model with Coulomb friction in gross sliding at friction > 0
(about 0.3-1.5 s per case at the shipped settings). The local wear law is Sarkar's (eq. 2.36)
applied pointwise, dh/ds = kD sqrt(1 + 3 mu^2) p: in gross sliding mu is the same at every
contact node, so the FE is passed kD_eff for the pin and kD ratio x kD_eff for the disc, as
the GIWM twin is. The FE adds what friction does to the pressure field (the Coulomb traction's
normal-tangential coupling); for the sweep's two bodies of one material that coupling is nil
(Dundurs beta = 0, theory §6.3), so the frictional FE differs from the frictionless one
only by Sarkar's factor and by the 3D model's discretisation (docs/surrogate.md).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from lifepredict.errors import InputError

from lifepredict.physics.criterion import pi_s
from surrogate.doe import PhysicalCase, sarkar_kd

# Columns every simulator returns, one row per output distance (units in the names).
OUTPUT_COLUMNS = ("distance_mm", "cycles", "wear_depth_mm", "pi_s", "contact_radius_mm",
                  "mean_pressure_mpa", "elastic_displacement_mm")


@dataclass(frozen=True)
class SolverSettings:
    """Numerical settings of a sweep (part of every case's cache hash and the provenance).

    ``n_steps``: GIWM sliding increments per run (step = distance / n_steps);
    ``pressure``: GIWM pressure variant, "mean" (eq. 3.4) or "max" (1.5x);
    ``n_outputs`` output distances, log-spaced over ``output_span`` (end / first);
    ``fe_mesh_size`` (element / contact radius) is the axisymmetric FE's; the 3D frictional
    model runs at fem's own default (``WearScene.mesh_size_3d``); ``fe_tolerance`` is both's.
    """

    n_steps: int = 4000
    pressure: str = "mean"
    n_outputs: int = 12
    output_span: float = 100.0
    fe_mesh_size: float = 0.1
    fe_tolerance: float = 0.03
    fe_poisson: float = 0.24

    def __post_init__(self):
        if int(self.n_steps) < 10:
            raise InputError(f"n_steps must be >= 10, got {self.n_steps}")
        if self.pressure not in ("mean", "max"):
            raise InputError(f"pressure must be 'mean' or 'max', got {self.pressure!r}")
        if int(self.n_outputs) < 2:
            raise InputError(f"n_outputs must be >= 2, got {self.n_outputs}")
        if not self.output_span > 1.0:
            raise InputError(f"output_span must be > 1, got {self.output_span}")
        for name in ("fe_mesh_size", "fe_tolerance"):
            if not 0.0 < getattr(self, name) < 1.0:
                raise InputError(f"{name} must lie in (0, 1), got {getattr(self, name)}")
        if not 0.0 <= self.fe_poisson < 0.5:
            raise InputError(f"fe_poisson must lie in [0, 0.5), got {self.fe_poisson}")
        if self.n_steps < 10 * self.output_span:
            raise InputError(f"n_steps {self.n_steps} too small: the first output (distance/"
                             f"{self.output_span:g}) needs >= 10 increments")

    def to_dict(self) -> dict:
        return asdict(self)


def output_steps(settings: SolverSettings) -> np.ndarray:
    """Increment indices of the output distances: log-spaced, on the GIWM step grid (exact, no interpolation)."""
    first = settings.n_steps / settings.output_span
    idx = np.unique(np.rint(np.geomspace(first, settings.n_steps, settings.n_outputs)).astype(int))
    return idx


def run_giwm(case: PhysicalCase, settings: SolverSettings) -> pd.DataFrame:
    """One GIWM pin-wear run (theory §3.1), sampled at the output distances of ``settings``."""
    if case.geometry != "sphere":
        raise InputError(f"the GIWM simulator covers geometry 'sphere' only (pin on disc), got "
                         f"{case.geometry!r}; cylinder and tooth need the FE simulator")
    if case.kd_ratio != 0.0:
        raise InputError("the GIWM pin-wear model assumes a hard disc that does not wear (theory §3.1): "
                         f"kD ratio must be 0, got {case.kd_ratio:g}")
    from lifepredict.physics.giwm import pin_wear

    kd_eff = float(sarkar_kd(case.kd, case.friction))
    step = case.run_distance_mm / settings.n_steps
    curve = pin_wear(case.load_n, case.radius_mm, case.ec_mpa, kd_eff, case.run_distance_mm,
                     step_mm=step, pressure=settings.pressure)
    s_all = np.asarray(curve.distance_mm, dtype=float)
    want = output_steps(settings) * step
    # The curve is on the uniform step grid; pick the nearest stored point and insist it matches.
    pos = np.clip(np.searchsorted(s_all, want - 0.5 * step), 0, s_all.size - 1)
    if not np.allclose(s_all[pos], want, rtol=1e-9, atol=1e-9 * case.run_distance_mm):
        raise RuntimeError("GIWM curve is not on the requested step grid")  # contract broken
    out = pd.DataFrame({
        "distance_mm": s_all[pos],
        "wear_depth_mm": np.asarray(curve.wear_depth_mm, dtype=float)[pos],
        "contact_radius_mm": np.asarray(curve.contact_radius_mm, dtype=float)[pos],
        "mean_pressure_mpa": np.asarray(curve.mean_pressure_mpa, dtype=float)[pos],
        "elastic_displacement_mm": np.asarray(curve.elastic_displacement_mm, dtype=float)[pos],
    })
    out["cycles"] = out["distance_mm"] / case.sliding_per_cycle_mm
    out["pi_s"] = pi_s(case.load_n, case.radius_mm, case.ec_mpa, kd_eff, out["distance_mm"])
    return out[list(OUTPUT_COLUMNS)]


def fe_output_indices(settings: SolverSettings) -> tuple[int, np.ndarray]:
    """(n_out, indices): the FE processor records ``n_out`` equally spaced distances from 0;
    the log-spaced outputs (end/first = output_span, as for the GIWM) are picked from them."""
    span = int(round(settings.output_span))
    idx = np.unique(np.rint(np.geomspace(1, span, settings.n_outputs)).astype(int))
    return span + 1, idx


def fe_material(ec_mpa: float, nu: float):
    """An elastic body that, paired with itself, has the case's Ec (eq. 3.1:
    1/Ec = 2 (1 - nu^2)/E, so E = 2 (1 - nu^2) Ec). The GIWM and the closed forms see only Ec;
    the FE also sees nu, fixed by the settings (Si3N4's 0.24 by default)."""
    from lifepredict.physics.materials import Material

    return Material("surrogate-body", 2.0 * (1.0 - nu * nu) * float(ec_mpa), float(nu), source="surrogate sweep")


def run_fe_wear_processor(case: PhysicalCase, settings: SolverSettings) -> pd.DataFrame:
    """One FE pin-on-disc wear run (``fem.wear_scenes.simulate_pin_wear``), sampled at log-spaced distances.

    Both bodies get the case's Ec (``fe_material``); the pin's local Archard coefficient is
    Sarkar's kD_eff (eq. 2.36, module doc), the disc's kD ratio x the pin's (ratio 0: a hard disc,
    its wear not tracked); the wear-track radius is the one that gives
    the case's sliding per cycle. Mean pressure follows from the FE contact radius
    (FN / (pi a^2)); the elastic displacement is not an FE output (NaN).
    """
    if case.geometry != "sphere":
        raise InputError(f"the FE pin-on-disc simulator covers geometry 'sphere' only, got {case.geometry!r}")
    from fem.wear_scenes import simulate_pin_wear

    n_out, idx = fe_output_indices(settings)
    body = fe_material(case.ec_mpa, settings.fe_poisson)
    kd_eff = float(sarkar_kd(case.kd, case.friction))  # exactly case.kd at friction 0
    # The contact core divides nodal forces by nodal areas, which are 0 on the axis of the
    # axisymmetric model (numpy warns; those nodes carry no area in any integral). The
    # outputs are checked for finiteness below instead.
    with np.errstate(divide="ignore", invalid="ignore"):
        frame = simulate_pin_wear(case.load_n, case.radius_mm, body, body, kd_eff, kd_eff * case.kd_ratio,
                                  case.friction, case.run_distance_mm, n_out=n_out,
                                  track_radius_mm=case.sliding_per_cycle_mm / (2.0 * np.pi),
                                  mesh_size=settings.fe_mesh_size, tolerance=settings.fe_tolerance)
    rows = frame.iloc[idx].reset_index(drop=True)
    a = rows["contact_radius_mm"].to_numpy(float)
    out = pd.DataFrame({
        "distance_mm": rows["distance_mm"].to_numpy(float),
        "wear_depth_mm": rows["pin_wear_mm"].to_numpy(float),
        "contact_radius_mm": a,
        "mean_pressure_mpa": case.load_n / (np.pi * a * a),
        "elastic_displacement_mm": np.full(len(rows), np.nan),
        "max_pressure_mpa": rows["max_pressure_mpa"].to_numpy(float),
        "disc_wear_mm": rows["disc_wear_mm"].to_numpy(float),
    })
    if not (np.all(np.isfinite(out[["wear_depth_mm", "contact_radius_mm"]].to_numpy())) and np.all(out["wear_depth_mm"] > 0)):
        raise RuntimeError("FE wear processor returned a non-finite or non-positive pin wear at an output distance")
    out["cycles"] = out["distance_mm"] / case.sliding_per_cycle_mm
    out["pi_s"] = pi_s(case.load_n, case.radius_mm, case.ec_mpa, kd_eff, out["distance_mm"])
    return out[list(OUTPUT_COLUMNS) + ["max_pressure_mpa", "disc_wear_mm"]]


SIMULATORS = {"giwm": run_giwm, "fe": run_fe_wear_processor}


def get_simulator(name: str):
    try:
        return SIMULATORS[name]
    except KeyError:
        raise InputError(f"unknown simulator {name!r}; known: {', '.join(SIMULATORS)}") from None
