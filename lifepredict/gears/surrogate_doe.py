"""Training data for the gear wear surrogate: a seeded design in dimensionless gear groups,
realised as spur meshes and run through the Winkler and the FE flank wear (docs/gears.md,
"Gear surrogate"; theory §8.11).

Dimensional analysis of one mesh stage (eqs. 8.29-8.31). Archard's law is linear in kD and
in the number of meshes, the contact and the tooth are linear elastic, and all lengths of
geometrically similar teeth scale with the module m. So the deepest wear H = h/m of a flank
after N input revolutions depends on the inputs only through

* the wear time tau = kD P' n1 N / m (eq. 8.29; P' the normal load per face width, n1 the
  meshes of a gear-1 flank per input revolution), the one place kD, N and the load level
  enter together;
* the load group Pi_P = P' / (Ec m) (eq. 8.30): the Hertz band over the module
  (b/m ~ sqrt(Pi_P)) and the tooth deflection over the module (delta/m ~ Pi_P), against
  which the wear depth H competes (wear over deflection H / Pi_P decides how the load
  sharing between pairs moves, the -1.5 % vs -39 % FE-vs-Winkler difference of
  docs/gears.md);
* the tooth geometry: teeth z1, ratio u = z2/z1, profile shifts x1, x2, internal or
  external mesh, with the pressure angle (20 deg) and the basic rack (1 / 1.25 m) held fixed;
* the mesh frequency ratio q = (n2 z2) / (n1 z1) (eq. 8.31): 1 for a pair, 1/N for a sun
  and N for a ring of N planets, since a ring tooth meets every planet;
* Poisson's ratio (the same material on both gears: E1 = E2, nu1 = nu2).

Speed does not enter (wear per mesh; the kD window is checked separately) and neither does
the face width (it only turns torque into P'). A design point is realised on a 1 mm module
pair (``realise``): every other scale gives the same (tau, H) curve, which
tests/test_gear_surrogate.py checks on the Winkler path by realising one point at two
modules, moduli and kD.

Each run goes to the allowable wear H_max of its design point and records, per accepted
cycle jump, tau and the deepest wear of each flank with its position (one run yields the
curve for every allowable up to H_max). ``run_sweep`` sends the cases through the surrogate
package's cached sweep runner (``surrogate.dataset.run_cached``: joblib processes or Dask,
one parquet per finished case, resumable).
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from lifepredict import __version__
from lifepredict.errors import InputError

PRESSURE_ANGLE_DEG = 20.0
#: the modulus the design points are realised with (any other gives the same groups)
REFERENCE_E_MPA = 200_000.0
#: kD of the realised runs [mm^2/N]; tau does not depend on it (checked in the tests)
REFERENCE_KD = 1e-8
#: columns of a design table, in LHS dimension order
DESIGN_COLUMNS = ("load_group", "wear_group", "z1", "ratio", "x1", "x2", "freq_ratio", "nu", "internal")
#: undercut-free minimum shift of the generating rack (x >= 1 - z sin^2(alpha)/2), floored at 0
SHIFT_SPAN = 0.5


def min_shift(teeth) -> np.ndarray:
    """Lowest profile shift of the design for a gear of ``teeth`` (undercut limit of the basic rack, >= 0)."""
    a = math.radians(PRESSURE_ANGLE_DEG)
    return np.maximum(0.0, 1.0 - np.asarray(teeth, dtype=float) * math.sin(a) ** 2 / 2.0)


@dataclass(frozen=True)
class GearDesignSpace:
    """Ranges of the dimensionless gear groups (module doc). ``load_group`` and ``wear_group``
    (the allowable wear over the module a run goes to) and ``freq_ratio`` are sampled
    log-uniformly, the rest uniformly; a profile shift is sampled over ``SHIFT_SPAN`` above
    the gear's undercut limit (``min_shift``); ``ratio`` of an internal mesh over
    ``ratio_internal``. ``internal``: fraction of internal meshes (0..1)."""

    load_group: tuple = (1e-5, 2e-3)
    wear_group: tuple = (0.02, 0.12)
    z1: tuple = (14, 40)
    ratio: tuple = (1.0, 4.0)
    ratio_internal: tuple = (2.0, 5.0)
    freq_ratio: tuple = (0.2, 5.0)
    nu: tuple = (0.22, 0.32)
    internal: float = 0.5
    #: lower bound of H_max / Pi_P (allowable wear over the load group, ~ wear over tooth deflection);
    #: 0 = none. With a bound, a point's load group is sampled up to min(hi, H_max / bound).
    min_wear_over_load: float = 0.0

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> "GearDesignSpace":
        return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()})

    def violations(self, groups: dict, rtol: float = 1e-9) -> list[str]:
        """Why a stage's groups (``stage_groups``) lie outside this design space (empty: inside).

        The box the Latin hypercube filled: each group's range, the profile shifts relative to
        their sampled ranges (external: ``SHIFT_SPAN`` above the undercut limit ``min_shift``;
        a ring: 0.1 .. 0.1 + SHIFT_SPAN), the ratio range of its mesh kind, and the fixed choices
        (pressure angle, same material on both gears)."""
        out = []
        if not math.isclose(float(groups["pressure_angle_deg"]), PRESSURE_ANGLE_DEG, rel_tol=1e-12):
            out.append(f"pressure angle {groups['pressure_angle_deg']:g} deg (trained at {PRESSURE_ANGLE_DEG:g} "
                       "deg only)")
        for k, what in (("e_ratio", "Young's moduli"), ("nu_ratio", "Poisson's ratios")):
            if not math.isclose(float(groups[k]), 1.0, rel_tol=1e-9):
                out.append(f"different {what} on the two gears (trained on one material for both)")
        internal = bool(groups["internal"])
        if internal and self.internal <= 0 or not internal and self.internal >= 1:
            out.append(f"{'internal' if internal else 'external'} meshes were not trained")
        ranges = {"load_group": self.load_group, "wear_group": self.wear_group, "z1": self.z1,
                  "ratio": self.ratio_internal if internal else self.ratio, "freq_ratio": self.freq_ratio,
                  "nu": self.nu}
        x2_lo = 0.1 if internal else float(min_shift(groups["z2"]))
        ranges["x1"] = (float(min_shift(groups["z1"])), float(min_shift(groups["z1"])) + SHIFT_SPAN)
        ranges["x2"] = (x2_lo, x2_lo + SHIFT_SPAN)
        for k, (lo, hi) in ranges.items():
            v = float(groups[k])
            tol = rtol * max(abs(lo), abs(hi), 1.0)
            if not lo - tol <= v <= hi + tol:
                out.append(f"{k} = {v:.4g} is outside the trained range [{lo:.4g}, {hi:.4g}]")
        ratio = float(groups["wear_group"]) / float(groups["load_group"])
        if self.min_wear_over_load > 0 and ratio < self.min_wear_over_load * (1 - rtol):
            out.append(f"allowable wear over load group (h/m)/(P'/(Ec m)) = {ratio:.4g} is below the trained "
                       f"{self.min_wear_over_load:g}: the allowable wear is comparable with the tooth deflection, "
                       "where the FE life departs from the fast model by up to tens of per cent (theory §8.11)")
        return out


def latin_design(space: GearDesignSpace, n_cases: int, seed: int = 0) -> pd.DataFrame:
    """``n_cases`` points of a seeded scrambled Latin hypercube over ``space`` (teeth rounded)."""
    n = int(n_cases)
    if n < 1:
        raise InputError(f"number of cases must be >= 1, got {n_cases}")
    from scipy.stats import qmc

    u = qmc.LatinHypercube(d=len(DESIGN_COLUMNS), seed=int(seed)).random(n)

    def logu(col, lo, hi):
        return np.exp(np.log(lo) + u[:, col] * (np.log(hi) - np.log(lo)))

    def lin(col, lo, hi):
        return lo + u[:, col] * (hi - lo)

    internal = u[:, 8] < space.internal
    z1 = np.rint(lin(2, space.z1[0] - 0.499, space.z1[1] + 0.499)).astype(int)
    ratio = np.where(internal, lin(3, *space.ratio_internal), lin(3, *space.ratio))
    z2 = np.maximum(np.rint(ratio * z1).astype(int), z1)
    x1 = min_shift(z1) + u[:, 4] * SHIFT_SPAN
    x2 = np.where(internal, u[:, 5] * SHIFT_SPAN + 0.1, min_shift(z2) + u[:, 5] * SHIFT_SPAN)
    wear = logu(1, *space.wear_group)
    lg_hi = np.full(n, float(space.load_group[1]))
    if space.min_wear_over_load > 0:
        lg_hi = np.minimum(lg_hi, wear / space.min_wear_over_load)
        if np.any(lg_hi <= space.load_group[0]):
            raise InputError("design space: wear_group / min_wear_over_load falls below the load group's lower bound")
    load = np.exp(np.log(space.load_group[0]) + u[:, 0] * (np.log(lg_hi) - np.log(space.load_group[0])))
    return pd.DataFrame({
        "load_group": load, "wear_group": wear,
        "z1": z1, "z2": z2, "ratio": z2 / z1, "x1": x1, "x2": x2,
        "freq_ratio": logu(6, *space.freq_ratio), "nu": lin(7, *space.nu), "internal": internal,
    })


@dataclass(frozen=True)
class GearCase:
    """One realised run: a 1 mm module pair (scene dict), the stage's meshes per input revolution
    and the allowable wear it runs to."""

    z1: int
    z2: int
    x1: float
    x2: float
    internal: bool
    load_group: float
    wear_group: float
    freq_ratio: float
    nu: float
    module_mm: float = 1.0
    e_mpa: float = REFERENCE_E_MPA
    kd: float = REFERENCE_KD

    def to_dict(self) -> dict:
        return asdict(self)

    @property
    def ec_mpa(self) -> float:
        """eq. 3.1 with E1 = E2, nu1 = nu2 (physics.materials.effective_modulus_mpa, the one copy)."""
        from lifepredict.physics.materials import Material, effective_modulus_mpa

        material = Material("doe", self.e_mpa, self.nu)
        return effective_modulus_mpa(material, material)

    @property
    def load_n_mm(self) -> float:
        return self.load_group * self.ec_mpa * self.module_mm

    @property
    def allowable_mm(self) -> float:
        return self.wear_group * self.module_mm

    def scene_dict(self) -> dict:
        material = {"e_mpa": self.e_mpa, "nu": self.nu}
        m = self.module_mm
        rb1 = m * self.z1 * math.cos(math.radians(PRESSURE_ANGLE_DEG)) / 2.0
        gear = {"teeth": int(self.z2), "profile_shift": float(self.x2), "material": material}
        if self.internal:
            gear["internal"] = True
        return {"scene": {"kind": "pair", "module_mm": m, "pressure_angle_deg": PRESSURE_ANGLE_DEG,
                          "face_width_mm": 1.0, "allowable_wear_mm": self.allowable_mm},
                "operation": {"input_torque_n_mm": self.load_n_mm * rb1, "input_speed_rpm": 1000.0},
                "gears": {"pinion": {"teeth": int(self.z1), "profile_shift": float(self.x1), "material": material},
                          "gear": gear}}

    def scene_and_stage(self):
        """(GearScene, MeshStage) with the stage's gear-2 meshes set by the frequency ratio q."""
        from lifepredict.gears.geometry import scene_from_dict

        scene = scene_from_dict(self.scene_dict(), "gear surrogate design")
        st = scene.stages[0]
        st = replace(st, meshes_per_input_rev2=self.freq_ratio * st.meshes_per_input_rev1 * self.z1 / self.z2)
        return scene, st


def case_of(row) -> GearCase:
    return GearCase(int(row["z1"]), int(row["z2"]), float(row["x1"]), float(row["x2"]), bool(row["internal"]),
                    float(row["load_group"]), float(row["wear_group"]), float(row["freq_ratio"]), float(row["nu"]))


def stage_groups(scene, stage) -> dict:
    """The dimensionless groups of a real stage (the surrogate's inputs, module doc)."""
    g1, g2 = stage.gear1, stage.gear2
    m = scene.module_mm
    return {"load_group": stage.load_n_mm / (stage.ec_mpa * m), "z1": g1.teeth, "z2": g2.teeth,
            "ratio": g2.teeth / g1.teeth, "x1": g1.profile_shift, "x2": g2.profile_shift,
            "freq_ratio": stage.meshes_per_input_rev2 * g2.teeth / (stage.meshes_per_input_rev1 * g1.teeth),
            "nu": g1.material.nu, "internal": bool(g2.internal), "e_ratio": g1.material.e_mpa / g2.material.e_mpa,
            "nu_ratio": g1.material.nu / g2.material.nu,
            "pressure_angle_deg": scene.pressure_angle_deg, "wear_group": scene.allowable_wear_mm / m}


def case_from_stage(scene, stage) -> GearCase:
    """The design point of a real stage (its groups, realised on the 1 mm reference pair)."""
    g = stage_groups(scene, stage)
    return GearCase(int(g["z1"]), int(g["z2"]), float(g["x1"]), float(g["x2"]), bool(g["internal"]),
                    float(g["load_group"]), float(g["wear_group"]), float(g["freq_ratio"]), float(g["nu"]))


def design_row(case: GearCase) -> dict:
    """A design-table row of ``case`` (DESIGN_COLUMNS plus z2)."""
    return {"load_group": case.load_group, "wear_group": case.wear_group, "z1": case.z1, "z2": case.z2,
            "ratio": case.z2 / case.z1, "x1": case.x1, "x2": case.x2, "freq_ratio": case.freq_ratio, "nu": case.nu,
            "internal": case.internal}


def validity(case: GearCase) -> str | None:
    """None if the case is a valid mesh (the report's own geometry checks), else the reason."""
    try:
        case.scene_and_stage()
    except InputError as exc:
        return str(exc)
    return None


def valid_design(space: GearDesignSpace, n_cases: int, seed: int = 0, max_tries: int = 20):
    """(design, rejected): the first ``n_cases`` valid points of a seeded LHS (resampled with seed
    offsets until enough are valid); ``rejected`` lists the invalid points with their reasons."""
    keep, rejected = [], []
    for t in range(max_tries):
        d = latin_design(space, max(2 * n_cases, 8), seed + 1000 * t)
        for _, row in d.iterrows():
            why = validity(case_of(row))
            if why is None:
                keep.append(row)
            else:
                rejected.append({**row.to_dict(), "reason": why})
            if len(keep) == n_cases:
                return pd.DataFrame(keep).reset_index(drop=True), rejected
    raise InputError(f"only {len(keep)} of {n_cases} valid gear designs after {max_tries} resamplings")


# ----------------------------------------------------------------------------- simulators
def history_rows(case: GearCase, stage, hist) -> pd.DataFrame:
    """Tidy rows of one run: per stored state, tau (eq. 8.29) and each flank's deepest wear H and its
    position along the flank (0 = start of the active profile in roll distance, 1 = end)."""
    m = case.module_mm
    n1 = stage.meshes_per_input_rev1
    tau = case.kd * stage.load_n_mm * n1 * np.asarray(hist.revolutions, float) / m
    rows = []
    for flank, (h, grid) in enumerate(((hist.h1, hist.grids[0]), (hist.h2, hist.grids[1])), start=1):
        rho = grid.rho_mm
        k = np.argmax(h, axis=1)
        frac = (rho[k] - rho[0]) / (rho[-1] - rho[0])
        rows.append(pd.DataFrame({"state": np.arange(len(tau)), "flank": flank, "tau": tau,
                                  "wear": h.max(axis=1) / m, "position": frac}))
    out = pd.concat(rows, ignore_index=True)
    out["life_tau"] = case.kd * stage.load_n_mm * n1 * hist.life_revolutions / m
    # FE resolution in mesh positions (fe_wear.load_roughness; NaN on the Winkler path)
    out["load_roughness"] = float(getattr(hist, "load_roughness", np.nan))
    return out


def simulate(case: GearCase, key: str, case_id: int, *, method: str, tol: float = 0.05) -> pd.DataFrame:
    """One design point through the Winkler (``method="winkler"``) or the FE flank wear (``"fe"``).

    A run the simulator refuses or cannot finish (e.g. a contact band too narrow for the FE's
    flank mesh) returns one row with its ``failed`` reason instead of stopping the sweep; the
    build leaves such points out and records them.
    """
    from lifepredict.errors import ConvergenceError

    if method not in ("fe", "winkler"):
        raise InputError(f"gear wear method must be 'winkler' or 'fe', got {method!r}")
    scene, st = case.scene_and_stage()
    try:
        hist = _run(method, scene, st, case, tol)
    except (InputError, ConvergenceError) as exc:
        rows = pd.DataFrame({"state": [-1], "flank": [0], "tau": [np.nan], "wear": [np.nan], "position": [np.nan],
                             "life_tau": [np.nan], "failed": [f"{type(exc).__name__}: {exc}"]})
    else:
        rows = history_rows(case, st, hist)
        rows["failed"] = ""
    from surrogate.dataset import tag_rows

    return tag_rows(rows, case.to_dict(), case_id, key, method=method)


def _run(method, scene, st, case, tol):
    if method == "fe":
        from lifepredict.gears.fe_wear import simulate_fe_wear

        return simulate_fe_wear(scene, st, case.kd, case.allowable_mm, tol=tol)
    else:
        from lifepredict.gears.wear import simulate_wear

        return simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2,
                             case.kd, (st.meshes_per_input_rev1, st.meshes_per_input_rev2), case.allowable_mm,
                             tol=tol)


def case_key(case: GearCase, method: str, tol: float) -> str:
    payload = {"case": case.to_dict(), "method": method, "tol": tol, "lifepredict": __version__,
               "kind": "gear-wear"}
    if method == "fe":
        payload["fe_rows"] = 2    # rows carry load_roughness (the FE resolution check)
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=repr).encode()).hexdigest()[:20]


def run_sweep(out_dir, design: pd.DataFrame, method: str, *, tol: float = 0.05, n_jobs: int = 1,
              backend: str = "loky", dask_address: str | None = None, on_case=None) -> pd.DataFrame:
    """Run (or reuse from ``out_dir/cases``) every design point; the tidy table of all runs."""
    import functools

    from surrogate.dataset import cached_frames

    cases = [case_of(r) for _, r in design.iterrows()]
    keys = [case_key(c, method, tol) for c in cases]
    frames, _ = cached_frames(functools.partial(simulate, method=method, tol=tol), cases, keys,
                              Path(out_dir) / "cases", n_jobs=n_jobs, backend=backend, dask_address=dask_address,
                              on_case=on_case)
    return pd.concat(frames, ignore_index=True)
