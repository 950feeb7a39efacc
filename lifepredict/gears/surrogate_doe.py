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

The design space and its Latin hypercube (``GearDesignSpace``, ``latin_design``, ``min_shift``)
are numbers only and live in ``surrogate.gear_doe``, re-exported here; what stays here needs
gear scenes (``GearCase``, ``StageGroups``/``stage_groups``, ``valid_design``) or runs the gear wear simulation.
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from lifepredict.lazy import LazyModule
from lifepredict import __version__
from lifepredict.errors import InputError
# the design space and its Latin hypercube are numbers only: they live in the surrogate layer
# (surrogate.gear_doe) and are re-exported here, their old home
from surrogate.gear_doe import (DESIGN_COLUMNS, PRESSURE_ANGLE_DEG, SHIFT_SPAN, GearDesignSpace,  # noqa: F401
                                latin_design, min_shift)

pd = LazyModule("pandas")  # imported on first use: a prediction from a loaded model needs none

#: the modulus the design points are realised with (any other gives the same groups)
REFERENCE_E_MPA = 200_000.0
#: kD of the realised runs [mm^2/N]; tau does not depend on it (checked in the tests)
REFERENCE_KD = 1e-8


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
    #: the wide groups (surrogate.gear_doe_wide): pressure angle, E1/E2 and nu1/nu2 (gear 1 has ``e_mpa``
    #: and ``nu``); at their narrow values (WIDE_GROUPS) they are left out of ``to_dict``, so the content
    #: hash of a narrow case (``case_key``: its cached FE run) is the one of before
    pressure_angle_deg: float = PRESSURE_ANGLE_DEG
    e_ratio: float = 1.0
    nu_ratio: float = 1.0
    #: Coulomb friction coefficient of the tooth pair (the FE's and the fast model's torque balance,
    #: ``gears.contact.friction_torque_factor``); at 0 it is left out of ``to_dict`` like the wide groups
    friction: float = 0.0

    def to_dict(self) -> dict:
        at = _left_out_at()
        return {k: v for k, v in asdict(self).items() if k not in at or v != at[k]}

    def materials(self):
        """(gear 1, gear 2) materials of the realised pair: moduli e_mpa sqrt(E1/E2) and e_mpa / sqrt(E1/E2)
        (the geometric mean ``e_mpa`` keeps both inside the schema's modulus range for E1/E2 0.1..10; any
        other split gives the same groups)."""
        from lifepredict.physics.materials import Material

        s = math.sqrt(self.e_ratio)
        return Material("doe", self.e_mpa * s, self.nu), Material("doe2", self.e_mpa / s, self.nu / self.nu_ratio)

    @property
    def ec_mpa(self) -> float:
        """eq. 3.1 of the two materials (physics.materials.effective_modulus_mpa, the one copy)."""
        from lifepredict.physics.materials import effective_modulus_mpa

        return effective_modulus_mpa(*self.materials())

    @property
    def load_n_mm(self) -> float:
        return self.load_group * self.ec_mpa * self.module_mm

    @property
    def allowable_mm(self) -> float:
        return self.wear_group * self.module_mm

    def scene_dict(self) -> dict:
        m1, m2 = self.materials()
        material = {"e_mpa": m1.e_mpa, "nu": m1.nu}
        m = self.module_mm
        rb1 = m * self.z1 * math.cos(math.radians(self.pressure_angle_deg)) / 2.0
        gear = {"teeth": int(self.z2), "profile_shift": float(self.x2), "material": {"e_mpa": m2.e_mpa, "nu": m2.nu}}
        if self.internal:
            gear["internal"] = True
        operation = {"input_torque_n_mm": self.load_n_mm * rb1, "input_speed_rpm": 1000.0}
        if self.friction:
            operation["friction"] = float(self.friction)
        return {"scene": {"kind": "pair", "module_mm": m, "pressure_angle_deg": self.pressure_angle_deg,
                          "face_width_mm": 1.0, "allowable_wear_mm": self.allowable_mm},
                "operation": operation,
                "gears": {"pinion": {"teeth": int(self.z1), "profile_shift": float(self.x1), "material": material},
                          "gear": gear}}

    def scene_and_stage(self):
        """(GearScene, MeshStage) with the stage's gear-2 meshes set by the frequency ratio q."""
        from lifepredict.gears.geometry import scene_from_dict

        scene = scene_from_dict(self.scene_dict(), "gear surrogate design")
        st = scene.stages[0]
        st = replace(st, meshes_per_input_rev2=self.freq_ratio * st.meshes_per_input_rev1 * self.z1 / self.z2)
        return scene, st


def _left_out_at() -> dict:
    """The optional fields of a GearCase and the value at which ``to_dict`` leaves each out (a narrow,
    frictionless point): the wide groups (``surrogate.gear_model.WIDE_GROUPS``) and the friction."""
    from surrogate.gear_model import WIDE_GROUPS

    return {**WIDE_GROUPS, "friction": 0.0}


def case_of(row) -> GearCase:
    """The design point of a design-table row (or a run's row); the wide groups where the row has them."""
    wide = {k: float(row[k]) for k in _left_out_at() if k in row.keys() and not pd.isna(row[k])}
    return GearCase(int(row["z1"]), int(row["z2"]), float(row["x1"]), float(row["x2"]), bool(row["internal"]),
                    float(row["load_group"]), float(row["wear_group"]), float(row["freq_ratio"]), float(row["nu"]),
                    **wide)


@dataclass(frozen=True)
class StageGroups:
    """The dimensionless groups of a real stage (the surrogate's inputs, module doc): the design point
    (``case``) and what the envelope checks besides (the two gears' modulus and Poisson ratios, the
    pressure angle). ``to_dict``: the groups by name, what the surrogate layer's envelope and model
    read (``surrogate.gear_doe.group_values``)."""

    load_group: float
    z1: int
    z2: int
    ratio: float
    x1: float
    x2: float
    freq_ratio: float
    nu: float
    internal: bool
    e_ratio: float
    nu_ratio: float
    pressure_angle_deg: float
    wear_group: float
    #: transverse contact ratio of the stage's mesh (its geometry; the envelope's ``contact_ratio_gap``)
    contact_ratio: float | None = None
    #: the scene's Coulomb friction coefficient (``operation.friction``; 0 if it gives none)
    friction: float = 0.0

    def to_dict(self) -> dict:
        return asdict(self)

    def case(self) -> GearCase:
        """The design point (realised on the 1 mm reference pair)."""
        return GearCase(int(self.z1), int(self.z2), float(self.x1), float(self.x2), bool(self.internal),
                        float(self.load_group), float(self.wear_group), float(self.freq_ratio), float(self.nu),
                        pressure_angle_deg=float(self.pressure_angle_deg), e_ratio=float(self.e_ratio),
                        nu_ratio=float(self.nu_ratio), friction=float(self.friction))


def stage_groups(scene, stage) -> StageGroups:
    """The dimensionless groups of a real stage (the surrogate's inputs, module doc)."""
    g1, g2 = stage.gear1, stage.gear2
    m = scene.module_mm
    return StageGroups(
        load_group=stage.load_n_mm / (stage.ec_mpa * m), z1=g1.teeth, z2=g2.teeth, ratio=g2.teeth / g1.teeth,
        x1=g1.profile_shift, x2=g2.profile_shift,
        freq_ratio=stage.meshes_per_input_rev2 * g2.teeth / (stage.meshes_per_input_rev1 * g1.teeth),
        nu=g1.material.nu, internal=bool(g2.internal), e_ratio=g1.material.e_mpa / g2.material.e_mpa,
        nu_ratio=g1.material.nu / g2.material.nu, pressure_angle_deg=scene.pressure_angle_deg,
        wear_group=scene.allowable_wear_mm / m, contact_ratio=float(stage.geometry.contact_ratio),
        friction=float(scene.friction or 0.0))


def case_from_stage(scene, stage) -> GearCase:
    """The design point of a real stage (its groups, realised on the 1 mm reference pair)."""
    return stage_groups(scene, stage).case()


def design_row(case: GearCase) -> dict:
    """A design-table row of ``case`` (DESIGN_COLUMNS plus z2)."""
    return {"load_group": case.load_group, "wear_group": case.wear_group, "z1": case.z1, "z2": case.z2,
            "ratio": case.z2 / case.z1, "x1": case.x1, "x2": case.x2, "freq_ratio": case.freq_ratio, "nu": case.nu,
            "internal": case.internal, "pressure_angle_deg": case.pressure_angle_deg, "e_ratio": case.e_ratio,
            "nu_ratio": case.nu_ratio, **({"friction": case.friction} if case.friction else {})}


def validity(case: GearCase) -> str | None:
    """None if the case is a valid mesh (the report's own geometry checks), else the reason."""
    try:
        case.scene_and_stage()
    except InputError as exc:
        return str(exc)
    return None


def fe_validity(case: GearCase) -> str | None:
    """None if the FE flank wear can mesh both teeth of a valid ``case`` (``fem.gear_mesh.tooth_outline``: the
    basic rack's root fillet must fit beside the neighbouring tooth, which a high pressure angle on a small
    gear can break although the report's checks pass), else the reason. A wide design keeps only such points:
    an FE run would refuse the others."""
    from lifepredict.gears.fe import tooth_mesh_refusal

    why = tooth_mesh_refusal(*case.scene_and_stage())
    return None if why is None else f"FE tooth mesh: {why}"


def valid_design(space: GearDesignSpace, n_cases: int, seed: int = 0, max_tries: int = 20):
    """(design, rejected): the first ``n_cases`` valid points of a seeded LHS (resampled with seed
    offsets until enough are valid); ``rejected`` lists the invalid points with their reasons."""
    keep, rejected = [], []
    for t in range(max_tries):
        d = latin_design(space, max(2 * n_cases, 8), seed + 1000 * t)
        for _, row in d.iterrows():
            why = validity(case_of(row))
            if why is None and space.wide:   # a wide point's shifts and ratio are checked on the realised mesh
                why = ("; ".join(space.violations(stage_groups(*case_of(row).scene_and_stage())))
                       or fe_validity(case_of(row)))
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
    # the doubling check (fe_wear.doubling_reason: a path end, a contact ratio above 2): 1 converged, 0 not
    # converged at the most positions, NaN not needed
    end = getattr(hist, "end_converged", None)
    out["end_converged"] = np.nan if end is None else float(end)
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

        return simulate_fe_wear(scene, st, case.kd, case.allowable_mm, tol=tol, friction=case.friction)
    else:
        from lifepredict.gears.wear import simulate_wear

        return simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2,
                             case.kd, (st.meshes_per_input_rev1, st.meshes_per_input_rev2), case.allowable_mm,
                             tol=tol, friction=st.friction)


def case_key(case: GearCase, method: str, tol: float) -> str:
    payload = {"case": case.to_dict(), "method": method, "tol": tol, "lifepredict": __version__,
               "kind": "gear-wear"}
    if method == "fe":
        payload["fe_rows"] = 3    # rows carry load_roughness and end_converged (the FE resolution checks)
        payload["code"] = fe_code_digest()
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=repr).encode()).hexdigest()[:20]


#: the FE flank wear code (deposit, jump controller, position models, the FE package, the tooth geometry): a
#: cached FE run made by other code is not reused (the package version "0.1.0" is never bumped)
FE_CODE = ("lifepredict/gears/fe_wear.py", "lifepredict/gears/fe_deposit.py", "lifepredict/gears/fe_jump.py",
           "lifepredict/gears/fe_band.py", "fem", "lifepredict/gears/fe.py", "lifepredict/physics/gear_geometry.py")


def fe_code_digest() -> str:
    """The digest an FE run's key holds (``case_key``): the ``FE_CODE`` sources and the library versions."""
    from lifepredict.versions import source_digest

    return source_digest(*FE_CODE)


def run_manifest() -> dict:
    """What a run archive (``surrogate.run_archive``) records of the code that made its runs: the FE code digest
    of their keys, the library versions in it and the build's provenance (lifepredict version, git commit)."""
    from lifepredict.versions import library_versions
    from surrogate.dataset import build_provenance

    return {"fe_code_digest": fe_code_digest(), "versions": library_versions(), "provenance": build_provenance()}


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
