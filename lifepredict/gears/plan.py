"""Which pin-on-disc test to run next (``lifepredict plan``, docs/calibration.md "Planning tests").

The gear's flank operating points come from the direct wear simulation (``life.predict_life``,
forced: a plan is made exactly when the window misses something). The targets are the (p, v)
states of every stage's limiting flank point (the deepest-worn node of the stage, unworn and worn
profile) that lie outside the calibration window; the other outside points are listed, not
targeted (sliding goes through zero at the pitch point: no finite set of tests covers every point,
and the life is set by the limiting ones).

A proposed test is a spherical pin of the calibration's radius (the gears' material pair) whose
window, by the one window policy (``calibration.window.swept_window``), covers a group of targets:

* speed: the fewest velocity bands x/ f (f the calibration's velocity tolerance) covering the
  targets' speeds, greedily from the slowest (optimal for covering points on a line by intervals
  of fixed log-width): v_test = v_min f / (1 + MARGIN), band up to v_test f;
* load: the unworn Hertz peak is the highest pressure a test sweeps (eq. 3.2 inverted:
  FN = pi^3 R^2 p_max^3 / (6 Ec^2)), set to the group's highest target pressure x (1 + MARGIN);
* distance: the GIWM (theory §3.1) at the calibration's kD until the worn mean pressure falls
  below the group's lowest target / (1 + MARGIN) and the pin has worn at least MIN_WEAR_MM (a
  measurable kD); a group whose pressures one test cannot sweep within MAX_DISTANCE_MM gets a
  second test at the lower pressures.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lifepredict.calibration.window import DEFAULT_VELOCITY_TOLERANCE, SweptStates, WearCalibration, swept_window
from lifepredict.errors import InputError
from lifepredict.gears.geometry import GearScene
from lifepredict.gears.life import _limiting, operating_points, predict_life

#: Relative margin of a proposed test's window beyond the targets it covers (the window's own
#: WINDOW_RTOL is 1e-5; 5 % leaves room for a test's load and radius errors, ~1e-3, and for a kD
#: that differs from the planning estimate: the worn pressure ~ kD^-1/2).
MARGIN = 0.05
#: Wear a proposed test must reach: ten times the 1 um resolution of the Si3N4 rig (theory §3.4).
MIN_WEAR_MM = 0.01
#: Longest test proposed: 10 km (7 h at 400 mm/s).
MAX_DISTANCE_MM = 1e7
DEFAULT_PIN_RADIUS_MM = 0.794


@dataclass(frozen=True)
class ProposedTest:
    """One pin-on-disc test of a plan and the (p, v) window it will sweep (the window policy)."""

    load_n: float
    pin_radius_mm: float
    velocity_mm_s: float
    distance_mm: float
    pressure_mpa: tuple
    velocity_band_mm_s: tuple
    covers: int

    def to_dict(self) -> dict:
        return {"load_n": self.load_n, "pin_radius_mm": self.pin_radius_mm, "velocity_mm_s": self.velocity_mm_s,
                "distance_mm": self.distance_mm, "swept_pressure_mpa": list(self.pressure_mpa),
                "velocity_band_mm_s": list(self.velocity_band_mm_s), "covers_targets": self.covers}


@dataclass(frozen=True)
class TestPlan:
    """``outside``: every flank operating point outside the window; ``targets``: the limiting points'
    states among them; ``tests``: the proposal; ``covered``: the proposal's window with the current
    one covers every target."""

    outside: list
    targets: list
    tests: list
    covered: bool
    pin_material: object
    disc_material: object
    kd: float
    velocity_tolerance: float
    n_points: int
    notes: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"outside": self.outside, "n_points": self.n_points, "n_outside": len(self.outside),
                "targets": self.targets, "tests": [t.to_dict() for t in self.tests], "covered": self.covered,
                "pin_material": self.pin_material, "disc_material": self.disc_material, "kd_planning": self.kd,
                "velocity_tolerance": self.velocity_tolerance, "notes": list(self.notes)}


def _ec_and_materials(scene: GearScene, stage_name: str):
    from lifepredict.calibration.materials import material_record
    from lifepredict.physics.materials import effective_modulus_mpa

    st = next(s for s in scene.stages if s.name == stage_name)
    return (effective_modulus_mpa(st.gear1.material, st.gear2.material), material_record(st.gear1.material),
            material_record(st.gear2.material))


def _load_for_peak(p_max_mpa: float, radius_mm: float, ec_mpa: float) -> float:
    """FN whose unworn Hertz peak is p_max (eq. 3.2: p_max = (6 FN Ec^2 / (pi^3 R^2))^(1/3))."""
    return math.pi**3 * radius_mm**2 * p_max_mpa**3 / (6.0 * ec_mpa**2)


def _distance_for(load_n, radius_mm, ec_mpa, kd, p_low_mpa):
    """(distance, worn mean pressure at its end): the GIWM test sweeps down to p_low and wears
    MIN_WEAR_MM, within MAX_DISTANCE_MM (then the lowest pressure it does reach)."""
    from lifepredict.physics.giwm import pin_wear

    c = pin_wear(load_n, radius_mm, ec_mpa, kd, MAX_DISTANCE_MM, step_mm=MAX_DISTANCE_MM / 20000)
    s = np.asarray(c.distance_mm, float)
    p = np.asarray(c.mean_pressure_mpa, float)
    h = np.asarray(c.wear_depth_mm, float)
    ok = (p <= p_low_mpa) & (h >= MIN_WEAR_MM) & (s > 0)
    j = int(np.argmax(ok)) if ok.any() else s.size - 1
    return float(s[j]), float(p[j])


def _velocity_groups(targets, f: float) -> list[list]:
    """Greedy cover of the targets' speeds by bands [v/f, v f] (optimal on a line)."""
    todo = sorted(targets, key=lambda t: t["velocity_mm_s"])
    groups = []
    while todo:
        v_test = todo[0]["velocity_mm_s"] * f / (1.0 + MARGIN)
        top = v_test * f
        groups.append((v_test, [t for t in todo if t["velocity_mm_s"] <= top]))
        todo = [t for t in todo if t["velocity_mm_s"] > top]
    return groups


def _tests_for_group(v_test, group, f, radius, ec, kd) -> list[ProposedTest]:
    """Tests at v_test whose pressure sweeps together cover the group's pressures (chained from the top)."""
    p_hi = max(t["pressure_mpa"] for t in group) * (1.0 + MARGIN)
    p_lo = min(t["pressure_mpa"] for t in group) / (1.0 + MARGIN)
    tests = []
    while True:
        load = _load_for_peak(p_hi, radius, ec)
        dist, p_end = _distance_for(load, radius, ec, kd, p_lo)
        covers = sum(p_end <= t["pressure_mpa"] <= p_hi for t in group)
        tests.append(ProposedTest(load, radius, v_test, dist, (p_end, p_hi), (v_test / f, v_test * f), covers))
        if p_end <= p_lo or len(tests) >= 8 or p_end >= p_hi:
            return tests
        p_hi = p_end * (1.0 + MARGIN)    # the next test starts where this one's sweep ended


def plan_tests(scene: GearScene, calibration: WearCalibration, *, pin_radius_mm: float | None = None,
               progress=None) -> TestPlan:
    """The flank operating points outside ``calibration``'s window and the fewest pin-on-disc tests
    whose window covers the limiting ones (see the module text)."""
    life = predict_life(scene, calibration, force=True, progress=progress)
    pts = operating_points(life.stages)
    win = calibration.window
    inside = win.contains([p["pressure_mpa"] for p in pts], [p["velocity_mm_s"] for p in pts])
    outside = [dict(p) for p, ok in zip(pts, inside) if not ok]
    targets = []
    for sr in life.stages:
        _, lim = _limiting([sr])
        for p, ok in zip(pts, inside):
            if p["stage"] == sr.stage.name and p["j"] == lim.traverse_index and not ok:
                targets.append(dict(p, gear=lim.gear, flank_position_mm=lim.flank_position_mm))
    f = float(calibration.extra.get("velocity_tolerance", DEFAULT_VELOCITY_TOLERANCE))
    geom = calibration.extra.get("geometry") or {}
    radius = pin_radius_mm or (geom.get("radius_mm") if geom.get("kind") == "sphere" else None) \
        or DEFAULT_PIN_RADIUS_MM
    stage_for_ec = targets[0]["stage"] if targets else scene.stages[0].name
    ec, m1, m2 = _ec_and_materials(scene, stage_for_ec)
    if any(t["velocity_mm_s"] <= 0 for t in targets):
        raise InputError("a limiting flank point does not slide (v = 0): no pin-on-disc test reproduces it")
    tests = []
    for v_test, group in _velocity_groups(targets, f):
        tests += _tests_for_group(v_test, group, f, radius, ec, calibration.kd)
    covered = _check_cover(win, tests, targets, f)
    notes = [] if targets else ["every limiting flank point is inside the window: no test needed"]
    if not covered:
        notes.append(f"the proposed tests do not reach every target within {MAX_DISTANCE_MM / 1e6:g} km")
    return TestPlan(outside, targets, tests, covered, m1, m2, calibration.kd, f, len(pts), notes)


def _check_cover(win, tests, targets, f) -> bool:
    """The window policy applied to the proposal (its boxes with the current window's) holds every target."""
    if not targets:
        return True
    new = swept_window([SweptStates("proposed", t.pressure_mpa, (t.velocity_mm_s, t.velocity_mm_s)) for t in tests], f)
    return bool(np.all(new.contains([t["pressure_mpa"] for t in targets], [t["velocity_mm_s"] for t in targets])
                       | win.contains([t["pressure_mpa"] for t in targets], [t["velocity_mm_s"] for t in targets])))
