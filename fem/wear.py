"""The FE Wear-Processor (theory §5, dissertation ch. 4): local Archard wear on both surfaces.

Loop (Fig. 4.1): contact solve -> pressure on the contact nodes -> local Archard wear
dh/ds = kD*p per body (eq. 4.9; disc of a pin-on-disc test by streamline integration, eq. 4.10)
-> re-mesh when needed -> next sliding increment, until s >= s_max.

Small-strain contact: the worn profile enters the contact problem only through the gap, so the
accumulated wear of both bodies is carried as a gap offset on a fixed mesh (the contact model's
factorisation/compliance is reused step after step) until it approaches the surface element
height or the contact outgrows the refined zone; then the model is rebuilt (``fem.remesh``).
The total surface displacement is u_total = u_elastic + u_wear along the inward normal.

The contact model is anything with the attributes/methods of the ``WearContact`` protocol below (not
``fem.contact.ContactModel``, whose ``solve`` takes a load and returns a ``ContactResult``); the
scikit-fem contact core is wrapped into one in ``fem.wear_scenes.FEWearModel``. Output files:
``fem.wear_outputs.write_outputs`` (importable from here).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Protocol

import numpy as np

from lifepredict.errors import InputError, require_nonnegative, require_positive
from lifepredict.progress import get_logger, progress_bar

from fem.checkpoint import load_checkpoint, save_checkpoint
from fem.remesh import RemeshPolicy, ZoneExceeded, map_nodal_field, wear_knots
from fem.stepping import (StepControl, WearOperator, explicit_delta_step_mm, explicit_eps_step_mm,
                       explicit_monotone_step_mm, explicit_step, implicit_step)
from fem.streamlines import AxisymmetricStreamlineTrack, StreamlineTrack
from fem.wear_outputs import write_outputs

__all__ = ["FEWearHistory", "WearBody", "WearContact", "WearProcessor", "argatov_contact_radius_mm",
           "contact_radius_from_pressure", "ring_rigid_flattening", "write_outputs"]


class WearContact(Protocol):
    """What the wear processor needs from a contact model (one mesh).

    Arrays are per contact-candidate node of the wearing surface pair (same order everywhere).
    ``coords_mm`` (n, d): node positions in the contact plane (d = 1 axisymmetric: radius;
    d = 2 for 3D: x along sliding, y radial); ``radial_mm``: distance from the contact centre;
    ``area_mm2``: nodal area weights over the WHOLE body (axisymmetric: 2 pi r dr; half models
    doubled), so sum(h*area) is a worn volume; ``element_height_mm``: height of the surface
    element under each node; ``initial_gap_mm``: unloaded gap between the bodies at s = 0;
    ``refined_radius_mm``: radius of the finely meshed zone; ``load_n``: normal force.
    """

    coords_mm: np.ndarray
    radial_mm: np.ndarray
    area_mm2: np.ndarray
    element_height_mm: np.ndarray
    initial_gap_mm: np.ndarray
    refined_radius_mm: float
    load_n: float

    def solve(self, gap_offset_mm: np.ndarray, extra_compliance: np.ndarray) -> np.ndarray: ...

    def contact_radius_mm(self, pressure_mpa: np.ndarray) -> float: ...


ModelFactory = Callable[[float], WearContact]   # refined radius [mm] -> model

_LOG = get_logger(__name__)


@dataclass(frozen=True)
class WearBody:
    """One wearing body. ``kd_mm2_per_n`` = kD [mm^3/(N mm)]; ``kind``: 'local' (wear where the
    pressure acts: pins, rings) or 'track' (pin-on-disc disc, eq. 4.10). ``sliding_factor``:
    callable(model) -> local sliding distance per unit s at each node (r/R for rotating
    contacts; 1 for a translating pin)."""

    name: str
    kd_mm2_per_n: float
    kind: str = "local"
    sliding_factor: Callable[[WearContact], np.ndarray] | None = None
    track_radius_mm: float | None = None
    half_model: bool = False

    def __post_init__(self):
        require_nonnegative(f"kD of {self.name}", self.kd_mm2_per_n, "mm^3/(N mm)")
        if self.kind not in ("local", "track"):
            raise InputError(f"wear body kind must be 'local' or 'track', got {self.kind!r}")
        if self.kind == "track":
            require_positive("wear-track radius", self.track_radius_mm, "mm")


@dataclass
class FEWearHistory:
    """Time series of an FE wear run at the output distances (plus profiles for VTU/CSV).

    (Not ``lifepredict.gears.wear.WearHistory``, the gear flank wear's series.)"""

    distance_mm: list = field(default_factory=list)
    max_wear_mm: dict = field(default_factory=dict)       # body -> list
    volume_mm3: dict = field(default_factory=dict)        # body -> list
    contact_radius_mm: list = field(default_factory=list)
    max_pressure_mpa: list = field(default_factory=list)
    profiles: list = field(default_factory=list)          # dicts: s, coords, p, wear per body, gap
    contact_solves: int = 0
    remeshes: int = 0
    steps: int = 0
    rejected_steps: int = 0
    wall_s: float = 0.0
    log: list = field(default_factory=list)

    def to_frame(self):
        import pandas as pd

        cols = {"distance_mm": self.distance_mm}
        for name, vals in self.max_wear_mm.items():
            cols[f"{name}_wear_mm"] = vals
        for name, vals in self.volume_mm3.items():
            cols[f"{name}_volume_mm3"] = vals
        cols["contact_radius_mm"] = self.contact_radius_mm
        cols["max_pressure_mpa"] = self.max_pressure_mpa
        return pd.DataFrame(cols)


# --------------------------------------------------------------------------- closed forms
def argatov_contact_radius_mm(a0_mm: float, kd: float, load_n: float, distance_mm, radius_mm: float):
    """Argatov (Wear 271 (2011) 1147), elastic sphere wearing on a flat:
    a^4 = a0^4 + 4 kD F s R / pi. (Rigid limit: the worn cap volume pi a^4/(4R) = kD F s.)"""
    s = np.asarray(distance_mm, dtype=float)
    return (a0_mm**4 + 4.0 * kd * load_n * s * radius_mm / math.pi) ** 0.25


def ring_rigid_flattening(kd_upper: float, kd_lower: float, load_per_length_n_per_mm: float,
                          section_radius_mm: float, distance_mm):
    """Rigid ring-on-ring (cylinder-like section on a flat, both wearing): closed form.

    Rigid bodies stay conformal inside the contact |x| < a, a^2 = 2 R delta, so the total wear
    rate (kU + kL) p is the same everywhere in it: p uniform = P'/(2a). Then
    d(delta)/ds = (a/R) da/ds = (kU + kL) P'/(2a)  =>  a^3 = 3 (kU + kL) P' R s / 2,
    total central wear delta = a^2/(2R), split in the ratio kU : kL (same p, same ds).
    Axisymmetric version: with sliding 2 pi r per rotation the uniform-wear condition gives
    p r = const and the same result with s and P' taken at the mean radius (exact).
    Elasticity makes it deviate while a is not >> the Hertz half width b (a/b < ~3).
    Returns (a_mm, total_wear_mm, upper_wear_mm, lower_wear_mm).
    """
    s = np.asarray(distance_mm, dtype=float)
    k = kd_upper + kd_lower
    a = (1.5 * k * load_per_length_n_per_mm * section_radius_mm * s) ** (1.0 / 3.0)
    total = a * a / (2.0 * section_radius_mm)
    return a, total, total * kd_upper / k, total * kd_lower / k


EDGE_GAP_EXPONENTS = np.linspace(1.0, 1.5, 101)


def contact_radius_from_pressure(radial_mm: np.ndarray, pressure_mpa: np.ndarray,
                                 gap_mm: np.ndarray | None = None) -> float:
    """Sub-grid contact radius on a radial line of nodes (the contact spans the centre outward).

    With the loaded gap ``gap_mm`` of the solve that gave the pressure (2D/axisymmetric models):
    just outside a contact edge the gap grows like g = c d^m in the distance d from the edge,
    m = 3/2 at a smooth (Hertz-like) edge and m -> 1 on a worn profile, whose slope jumps where
    the wear stops (the elastic edge layer is then thinner than a node spacing, the pressure stays
    flat up to the last contact node and carries no edge information). So the edge and m in
    [1, 3/2] are fitted through the first three open nodes (g^(1/m) linear in r through the
    first two, m chosen so that the third is matched). Measured on the Argatov sphere at node
    spacing 0.02 a: within 0.2 % of a converged elastic solution, where the pressure-only rule
    below scatters by +-1.5 % (docs/fe_wear.md).

    Without the gap: near a smooth edge p ~ sqrt(a - r), so p^2 is linear in r: extrapolated
    through the two outermost contact nodes. That law places the edge inside the next node
    interval only if p_i/p_(i-1) <= 1/sqrt(2); above that (a flat worn-regime pressure) it does
    not apply and the midpoint of the interval is returned.
    """
    r = np.asarray(radial_mm, dtype=float)
    p = np.asarray(pressure_mpa, dtype=float)
    keep = np.isfinite(r)
    order = np.flatnonzero(keep)[np.argsort(r[keep])]
    r, p = r[order], p[order]
    inside = np.flatnonzero(p > 0)
    if inside.size == 0:
        return 0.0
    i = int(inside[-1])
    if i == len(r) - 1:
        return float(r[i])
    if gap_mm is not None and i + 3 < len(r):
        g = np.asarray(gap_mm, dtype=float)[order][i + 1:i + 4]
        x = r[i + 1:i + 4]
        if np.all(g > 0) and np.all(np.diff(g) > 0):
            m = EDGE_GAP_EXPONENTS
            t = g[:, None] ** (1.0 / m)                     # (3, n_m): linear in r if g ~ d^m
            edge = x[0] - t[0] * (x[1] - x[0]) / (t[1] - t[0])
            third = t[0] * (x[2] - edge) / (x[0] - edge)
            k = int(np.argmin(np.abs(m * np.log(third / t[2]))))
            return float(min(max(edge[k], r[i]), r[i + 1]))
    if i == 0:
        return float(0.5 * (r[0] + r[1]))
    p1, p0 = p[i] ** 2, p[i - 1] ** 2
    if p1 > 0.5 * p0:
        return float(0.5 * (r[i] + r[i + 1]))
    a = r[i] + p1 * (r[i] - r[i - 1]) / (p0 - p1)
    return float(min(max(a, r[i]), r[i + 1]))


# --------------------------------------------------------------------------- processor
class WearProcessor:
    """Integrates local Archard wear over the sliding distance on a contact model.

    ``factory(refined_radius_mm)`` builds the contact model (called again on re-mesh);
    ``bodies``: the wearing bodies (kD = 0 bodies are skipped and logged);
    ``control``: the stepping strategy; ``remesh``: when to rebuild the model.
    """

    def __init__(self, factory: ModelFactory, bodies: list[WearBody], control: StepControl | None = None,
                 remesh: RemeshPolicy | None = None, refined_radius_mm: float = 0.0,
                 track_points: int = 121, log: Callable[[str], None] | None = None,
                 worn_geometry: bool = False):
        self.factory = factory
        # Worn-profile re-mesh (2D/axisymmetric): a re-mesh regenerates the mesh with the faces moved
        # by the accumulated local wear (factory(radius, worn={body: (x, h)})); the model then
        # subtracts what its geometry carries from the total-wear gap offset it is given.
        self.worn_geometry = bool(worn_geometry)
        self.geometry_knots: dict = {}
        self.control = control or StepControl()
        self.remesh_policy = remesh or RemeshPolicy()
        self.log_lines: list[str] = []
        self._log_fn = log
        self.bodies = []
        for b in bodies:
            if b.kd_mm2_per_n == 0.0:
                self._log(f"kD of {b.name} is 0: its wear is not tracked")
            else:
                self.bodies.append(b)
        self.all_body_names = [b.name for b in bodies]
        self.track_points = track_points
        self.solves = 0
        self._set_model(factory(refined_radius_mm) if refined_radius_mm > 0 else None)

    # -- helpers
    def _log(self, msg: str) -> None:
        """Record a log line in the run's history and log it (``logging``, INFO: the CLI shows it on
        stderr); ``log`` of the constructor is called with it too."""
        self.log_lines.append(msg)
        _LOG.info(msg)
        if self._log_fn is not None:
            self._log_fn(msg)

    def _set_model(self, model: WearContact | None) -> None:
        self.model = model
        self._monotone_step = None     # explicit stepping's cap on this mesh (``_explicit_cap``)
        if model is None:
            return
        self.tracks = {}
        self.ops = []
        for b in self.bodies:
            if b.kind == "local":
                fac = b.sliding_factor(model) if b.sliding_factor is not None else np.ones(len(model.area_mm2))
                self.ops.append(WearOperator(b.name, diag=b.kd_mm2_per_n * np.asarray(fac, dtype=float)))
            else:
                track = self._make_track(b, model)
                self.tracks[b.name] = track
                kd = b.kd_mm2_per_n
                self.ops.append(WearOperator(b.name, nonlocal_rate=lambda p, t=track, k=kd: t.to_nodes(t.wear_rate(p, k))))

    def _make_track(self, body: WearBody, model: WearContact) -> StreamlineTrack:
        ext = 1.05 * model.refined_radius_mm
        coords = np.asarray(model.coords_mm, dtype=float)
        if coords.ndim == 1 or coords.shape[1] == 1:
            y = np.linspace(0.0, ext, self.track_points)
            track = AxisymmetricStreamlineTrack(y, body.track_radius_mm, coords.reshape(-1), ext)
            track.set_areas(model.area_mm2)
            return track
        y = np.linspace(0.0 if body.half_model else -ext, ext, self.track_points)
        track = StreamlineTrack(y, body.track_radius_mm, coords, ext, half_model=body.half_model)
        # The streamline grid integrates an interpolant of the nodal pressures (eqs. 4.11-4.13),
        # ~1 % off sum(p_i A_i) on a coarse mesh: with the nodal areas the track is scaled to
        # carry the nodal force, so the disc's worn volume is kD F s (eq. 2.34).
        track.set_areas(model.area_mm2)
        return track

    def _solve(self, offset, extra):
        self.solves += 1
        return self.model.solve(offset, extra)

    # -- main loop
    def run(self, distance_mm: float, n_out: int = 21, *, checkpoint: str | Path | None = None,
            resume: bool = False, progress: bool = False, checkpoint_every_s: float = 10.0,
            stop_after_steps: int | None = None, first_step_mm: float | None = None) -> FEWearHistory:
        """Slide ``distance_mm``; record ``n_out`` equally spaced outputs (including s = 0).

        ``checkpoint``: file written every ``checkpoint_every_s`` seconds and at the end;
        ``resume``: continue from it. ``stop_after_steps`` ends early (tests of resume: a
        killed run). ``progress``: a bar on stderr (``lifepredict.progress.progress_bar``, which
        the process-wide switch still turns off, e.g. for ``--json``); False: none.
        Returns the ``FEWearHistory``.
        """
        distance_mm = require_positive("sliding distance", distance_mm, "mm")
        if int(n_out) < 2:
            raise InputError(f"n_out must be >= 2, got {n_out}")
        t_start = time.perf_counter()
        outputs = np.linspace(0.0, distance_mm, int(n_out))
        hist = FEWearHistory(max_wear_mm={n: [] for n in self.all_body_names},
                           volume_mm3={n: [] for n in self.all_body_names}, log=self.log_lines)
        if resume:
            state = self._restore(checkpoint, hist, distance_mm, int(n_out))
        else:
            state = self._initial_state(first_step_mm)
            self._record(hist, state)
        out_idx = int(np.searchsorted(outputs, state["s"], side="right"))
        last_ckpt = time.perf_counter()
        steps_here = 0
        bar = progress_bar(float(distance_mm), "fe wear", enabled=None if progress else False, unit="mm",
                           initial=float(state["s"]))
        while state["s"] < distance_mm * (1 - 1e-12):
            if not self._step(state, hist, outputs[min(out_idx, len(outputs) - 1)], distance_mm):
                continue       # the trial step left the refined zone: re-meshed, tried again
            steps_here += 1
            while out_idx < len(outputs) and state["s"] >= outputs[out_idx] * (1 - 1e-12):
                self._record(hist, state)
                out_idx += 1
            bar.update(min(state["s"], distance_mm) - bar.n)
            bar.set_postfix_str(f"solves {self.solves}", refresh=False)
            if checkpoint is not None and (time.perf_counter() - last_ckpt > checkpoint_every_s):
                self._save(checkpoint, state, hist, distance_mm, int(n_out))
                last_ckpt = time.perf_counter()
            if stop_after_steps is not None and steps_here >= stop_after_steps:
                if checkpoint is not None:
                    self._save(checkpoint, state, hist, distance_mm, int(n_out))
                break
        bar.close()
        hist.contact_solves = self.solves
        hist.wall_s += time.perf_counter() - t_start
        if checkpoint is not None and stop_after_steps is None:
            self._save(checkpoint, state, hist, distance_mm, int(n_out))
        return hist

    def _trial_step(self, s: float, ds: float, p, offset, target: float, distance_mm: float) -> float:
        """The increment to try from ``s``: the strategy's (``ds``: the controller's proposal), cut to
        land on the next output ``target``."""
        ctl, model = self.control, self.model
        if ctl.fixed_step_mm is not None:
            ds = ctl.fixed_step_mm
        elif ctl.strategy == "explicit-delta":
            ds = self._explicit_cap(explicit_delta_step_mm(self.ops, p, model.element_height_mm, ctl.delta), s)
        elif ctl.strategy == "explicit-eps":
            ds = self._explicit_cap(max(explicit_eps_step_mm(self.ops, p, model.initial_gap_mm + offset,
                                                             model.radial_mm, ctl.eps),
                                        ctl.min_step_mm or 1e-6 * distance_mm), s)
        return min(ds, target - s) if target > s else min(ds, distance_mm - s)

    def _integrate(self, offset, p, ds: float, wear, hist: FEWearHistory):
        """One step of the strategy from the wear state (``fem.stepping``); raises ``ZoneExceeded``."""
        ctl = self.control
        if ctl.strategy == "implicit":
            res = implicit_step(self._solve_counted, self.ops, offset, p, ds, ctl.tolerance,
                                accumulated_mm=self._local_total(wear), adapt=ctl.fixed_step_mm is None,
                                max_growth=ctl.max_growth, min_shrink=ctl.min_shrink)
            hist.rejected_steps += res.rejected
            return res
        return explicit_step(self._solve_counted, self.ops, offset, p, ds)

    def _step(self, state: dict, hist: FEWearHistory, target: float, distance_mm: float) -> bool:
        """Advance ``state`` (in place) by one sliding increment towards output ``target``, re-meshing
        after it if needed. False: the trial step pushed the contact to the rim of the refined zone;
        the zone was enlarged (re-mesh) and nothing else changed."""
        ctl = self.control
        s, wear, tracks, p = state["s"], state["wear"], state["tracks"], state["p"]
        offset = self._offset(wear, tracks)
        ds = self._trial_step(s, state["ds"], p, offset, target, distance_mm)
        hit_output = abs(s + ds - target) <= 1e-12 * distance_mm
        ds_requested = ds
        try:
            res = self._integrate(offset, p, ds, wear, hist)
        except ZoneExceeded:
            wear, tracks, p = self._remesh(wear, tracks, p, "contact reached the rim of the refined zone",
                                           s, force_growth=True)
            state["wear_at_remesh"] = {k: v.copy() for k, v in wear.items()}
            hist.remeshes += 1
            state.update(wear=wear, tracks=tracks, p=p, ds=ds)
            return False
        if res.ds_mm < ds_requested:
            hit_output = False
        for op in self.ops:
            if op.name in tracks:
                tracks[op.name] = tracks[op.name] + res.ds_mm * self.tracks[op.name].wear_rate(p, self._kd(op.name))
            else:
                wear[op.name] = wear[op.name] + res.increments_mm[op.name]
        s = target if hit_output else s + res.ds_mm
        p = res.pressure_mpa
        if ctl.strategy == "implicit" and ctl.fixed_step_mm is None:
            # Keep the controller's proposal, not the step shortened to hit an output.
            ds = res.next_ds_mm if not hit_output or res.ds_mm >= ds else max(res.next_ds_mm, ds)
        hist.steps += 1
        # Re-mesh only when needed (wear ~ element height, or contact outgrowing the zone).
        reason = self.remesh_policy.reason(self.model, self._local_wear_since_remesh(wear, state),
                                           self.model.contact_radius_mm(p))
        if reason:
            wear, tracks, p = self._remesh(wear, tracks, p, reason, s)
            state["wear_at_remesh"] = {k: v.copy() for k, v in wear.items()}
            hist.remeshes += 1
        state.update(s=s, wear=wear, tracks=tracks, p=p, ds=ds)
        return True

    def _explicit_cap(self, ds_rule: float, s: float) -> float:
        """An explicit rule's step, capped at the model's monotone forward-Euler step (fem.stepping:
        the seed's rules ignore stability). Computed once per mesh; said once per mesh in the log."""
        if self._monotone_step is None:
            comp = getattr(self.model, "compliance_mm_per_mpa", None)
            rate = sum((op.diag for op in self.ops if op.diag is not None), np.zeros(len(self.model.area_mm2)))
            self._monotone_step = np.inf if comp is None else explicit_monotone_step_mm(comp, rate)
            self._cap_said = False
        if ds_rule > self._monotone_step and not self._cap_said:
            self._cap_said = True
            self._log(f"{self.control.strategy} at s = {s:.6g} mm: step capped at {self._monotone_step:.4g} mm, the "
                      f"largest forward-Euler step that keeps the pressure from oscillating (1/lambda_max of the "
                      f"linearised wear-pressure response); the rule asked {ds_rule:.4g} mm")
        return min(ds_rule, self._monotone_step)

    def _solve_counted(self, offset, extra):
        return self._solve(offset, extra)

    def _local_total(self, wear) -> np.ndarray:
        n = len(self.model.area_mm2)
        return sum(wear.values(), np.zeros(n))

    def _kd(self, name: str) -> float:
        return next(b.kd_mm2_per_n for b in self.bodies if b.name == name)

    def _initial_state(self, first_step_mm):
        if self.model is None:
            raise InputError("the wear processor needs a refined radius to build its first model")
        n = len(self.model.area_mm2)
        wear = {b.name: np.zeros(n) for b in self.bodies if b.kind == "local"}
        tracks = {b.name: np.zeros(len(self.tracks[b.name].y_mm)) for b in self.bodies if b.kind == "track"}
        p = self._solve(np.zeros(n), np.zeros(n))
        ds = first_step_mm if first_step_mm is not None else self._first_step(p)
        return {"s": 0.0, "wear": wear, "tracks": tracks, "p": p, "ds": ds,
                "wear_at_remesh": {k: v.copy() for k, v in wear.items()}}

    def _first_step(self, p) -> float:
        """First trial increment: eq. 4.14 with eps = tolerance (the controller adapts from it)."""
        ds = explicit_eps_step_mm(self.ops, p, self.model.initial_gap_mm, self.model.radial_mm,
                                  self.control.tolerance)
        if not np.isfinite(ds) or ds <= 0:
            kd = max(op.max_local_kd for op in self.ops) if self.ops else 0.0
            ds = 1.0 if kd <= 0 else self.control.tolerance * float(np.min(self.model.element_height_mm)) / (
                kd * float(np.max(p)))
        return ds

    def _offset(self, wear, tracks) -> np.ndarray:
        off = np.zeros(len(self.model.area_mm2))
        for v in wear.values():
            off += v
        for name, v in tracks.items():
            off += self.tracks[name].to_nodes(v)
        return off

    def _local_wear_since_remesh(self, wear, state) -> np.ndarray:
        ref = state.get("wear_at_remesh", {})
        out = np.zeros(len(self.model.area_mm2))
        for k, v in wear.items():
            out = np.maximum(out, v - ref.get(k, 0.0))
        return out

    def _remesh(self, wear, tracks, p, reason, s, force_growth=False):
        old = self.model
        radius = old.contact_radius_mm(p)
        new_radius = self.remesh_policy.new_refined_radius(old, radius)
        if force_growth:
            new_radius = max(new_radius, self.remesh_policy.growth * old.refined_radius_mm)
        self._log(f"re-mesh at s = {s:.6g} mm: {reason}; refined radius {old.refined_radius_mm:.4g} -> "
                  f"{new_radius:.4g} mm")
        old_tracks = dict(self.tracks)
        # 2D/axisymmetric: the growing contact's edge is the wear front (sub-node, fem.remesh).
        coords = np.asarray(old.coords_mm, dtype=float).reshape(len(old.area_mm2), -1)
        fronts = (-radius, radius) if coords.shape[1] == 1 else ()
        if self.worn_geometry:
            self.geometry_knots = {k: wear_knots(old.coords_mm, v, fronts) for k, v in wear.items()}
            self._log(f"re-mesh at s = {s:.6g} mm on the worn profile: the new mesh's faces carry the "
                      f"accumulated wear of {', '.join(self.geometry_knots)}")
            self._set_model(self.factory(new_radius, worn=self.geometry_knots))
        else:
            self._set_model(self.factory(new_radius))
        new = self.model
        wear = {k: map_nodal_field(old.coords_mm, old.area_mm2, v, new.coords_mm, new.area_mm2, fronts)
                for k, v in wear.items()}
        tracks = {k: np.interp(self.tracks[k].y_mm, old_tracks[k].y_mm, v, left=v[0] if old_tracks[k].half_model
                               else 0.0, right=0.0)
                  for k, v in tracks.items()}
        p = self._solve(self._offset(wear, tracks), np.zeros(len(new.area_mm2)))
        return wear, tracks, p

    def _record(self, hist: FEWearHistory, state) -> None:
        m = self.model
        hist.distance_mm.append(float(state["s"]))
        wear, tracks, p = state["wear"], state["tracks"], state["p"]
        nodal = {}
        for name in self.all_body_names:
            if name in wear:
                hist.max_wear_mm[name].append(float(np.max(wear[name])))
                hist.volume_mm3[name].append(float(np.sum(wear[name] * m.area_mm2)))
                nodal[name] = wear[name].copy()
            elif name in tracks:
                hist.max_wear_mm[name].append(float(np.max(tracks[name])))
                hist.volume_mm3[name].append(self.tracks[name].volume_mm3(tracks[name]))
                nodal[name] = self.tracks[name].to_nodes(tracks[name])
            else:
                hist.max_wear_mm[name].append(0.0)
                hist.volume_mm3[name].append(0.0)
                nodal[name] = np.zeros(len(m.area_mm2))
        hist.contact_radius_mm.append(float(m.contact_radius_mm(p)))
        hist.max_pressure_mpa.append(float(np.max(p)))
        hist.profiles.append({"distance_mm": float(state["s"]), "coords_mm": np.array(m.coords_mm, copy=True),
                              "pressure_mpa": np.array(p, copy=True), "wear_mm": nodal,
                              "initial_gap_mm": np.array(m.initial_gap_mm, copy=True)})

    # -- checkpoint
    def _save(self, path, state, hist: FEWearHistory, distance_mm, n_out) -> None:
        arrays = {"p": state["p"]}
        for k, v in state["wear"].items():
            arrays[f"wear_{k}"] = v
            arrays[f"ref_{k}"] = state["wear_at_remesh"].get(k, np.zeros_like(v))
        for k, v in state["tracks"].items():
            arrays[f"track_{k}"] = v
        for k, (x, v) in self.geometry_knots.items():
            arrays[f"geomx_{k}"], arrays[f"geomh_{k}"] = x, v
        for i, prof in enumerate(hist.profiles):
            arrays[f"prof{i}_coords"] = prof["coords_mm"]
            arrays[f"prof{i}_p"] = prof["pressure_mpa"]
            arrays[f"prof{i}_gap"] = prof["initial_gap_mm"]
            for k, v in prof["wear_mm"].items():
                arrays[f"prof{i}_w_{k}"] = v
        meta = {"s": state["s"], "ds": state["ds"], "refined_radius_mm": self.model.refined_radius_mm,
                "distance_mm": distance_mm, "n_out": n_out, "solves": self.solves,
                "strategy": self.control.strategy, "tolerance": self.control.tolerance,
                "worn_geometry": self.worn_geometry,
                "bodies": self.all_body_names,
                "hist": {"distance_mm": hist.distance_mm, "max_wear_mm": hist.max_wear_mm,
                         "volume_mm3": hist.volume_mm3, "contact_radius_mm": hist.contact_radius_mm,
                         "max_pressure_mpa": hist.max_pressure_mpa, "remeshes": hist.remeshes,
                         "steps": hist.steps, "rejected_steps": hist.rejected_steps, "wall_s": hist.wall_s
                         + 0.0, "log": hist.log, "n_profiles": len(hist.profiles)}}
        save_checkpoint(path, arrays, meta)

    def _restore(self, path, hist: FEWearHistory, distance_mm, n_out):
        if path is None:
            raise InputError("resume needs a checkpoint: give {param} of the interrupted run", param="out_dir",
                             suggest=True)
        arrays, meta = load_checkpoint(path)
        for key, mine in (("distance_mm", distance_mm), ("n_out", n_out), ("strategy", self.control.strategy),
                          ("tolerance", self.control.tolerance), ("bodies", self.all_body_names)):
            if meta[key] != mine:
                raise InputError(f"checkpoint {path} was written for {key} = {meta[key]!r}, not {mine!r}")
        if bool(meta.get("worn_geometry", False)) != self.worn_geometry:
            raise InputError(f"checkpoint {path} was written for worn_geometry = {meta.get('worn_geometry', False)}, "
                             f"not {self.worn_geometry}")
        self.geometry_knots = {k[6:]: (v, arrays[f"geomh_{k[6:]}"]) for k, v in arrays.items()
                               if k.startswith("geomx_")}
        if self.geometry_knots:
            self._set_model(self.factory(float(meta["refined_radius_mm"]), worn=self.geometry_knots))
        else:
            self._set_model(self.factory(float(meta["refined_radius_mm"])))
        self.solves = int(meta["solves"])
        h = meta["hist"]
        hist.distance_mm[:] = h["distance_mm"]
        for k in hist.max_wear_mm:
            hist.max_wear_mm[k][:] = h["max_wear_mm"][k]
            hist.volume_mm3[k][:] = h["volume_mm3"][k]
        hist.contact_radius_mm[:] = h["contact_radius_mm"]
        hist.max_pressure_mpa[:] = h["max_pressure_mpa"]
        hist.remeshes, hist.steps, hist.rejected_steps = h["remeshes"], h["steps"], h["rejected_steps"]
        hist.wall_s = h["wall_s"]
        self.log_lines[:] = h["log"]
        for i in range(h["n_profiles"]):
            hist.profiles.append({"distance_mm": h["distance_mm"][i], "coords_mm": arrays[f"prof{i}_coords"],
                                  "pressure_mpa": arrays[f"prof{i}_p"], "initial_gap_mm": arrays[f"prof{i}_gap"],
                                  "wear_mm": {k: arrays[f"prof{i}_w_{k}"] for k in self.all_body_names}})
        wear = {k[5:]: v for k, v in arrays.items() if k.startswith("wear_")}
        ref = {k[4:]: v for k, v in arrays.items() if k.startswith("ref_")}
        tracks = {k[6:]: v for k, v in arrays.items() if k.startswith("track_")}
        self._log(f"resumed from {path} at s = {meta['s']:.6g} mm")
        return {"s": float(meta["s"]), "wear": wear, "tracks": tracks, "p": arrays["p"], "ds": float(meta["ds"]),
                "wear_at_remesh": ref}
