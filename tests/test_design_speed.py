"""The speed work of issue 23 (``design`` of 1 000 designs <= 15 s with its page) changes no result.

Each shortcut is checked against the computation it replaces, run here as the reference:
* ``simulate_wear`` jumps on the unworn rates (the worn sharing's rates read no profile) against the
  cycle-jump controller with a fresh mesh pass per trial jump (the code before): the same history;
* ``mesh_pass`` on the worn sharing searches the gap minimum of the reference pair only, and an
  unworn flank adds 0.0 instead of interpolating zeros: against ``_worn_gap_minimum`` over every
  pair column with the interpolation (``FlankGrid.at_rho``) done;
* the scaled fallback reuses its reference run's final pass at the run's own operating point:
  against that pass computed afresh (``mesh_pass`` on the final profile);
* the seeded Latin hypercube without scipy.stats: against ``scipy.stats.qmc.LatinHypercube``;
* the nearest-sample life maps without scipy.interpolate: against ``griddata(method="nearest")``;
* a sweep of a few seconds' work in this process instead of on worker processes: against the same
  sweep forced onto two workers.
Tolerances: the shortcuts compute the same floating-point operations on the same inputs (or skip an
addition of 0.0), so equality is expected and asserted where that holds; where an input may differ by
an ulp (u Ec against the load it came from) 1e-12 relative, 1e3 x the round-off such an ulp can
cause in a band pressure and far below any modelling change (per cent).
"""
from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
import pytest

import lifepredict.design.runner as runner
import lifepredict.gears.wear as wear
from lifepredict.design.model import Design, evaluate_direct
from lifepredict.design.page import nearest_sample
from lifepredict.design.scaled_model import ScaledLifeModel
from lifepredict.design.spec import apply_design, content_hash, latin_hypercube
from lifepredict.design.surrogate_model import SurrogateLifeModel
from lifepredict.design.sweep import calibration_from_options, read_base
from lifepredict.gears.geometry import scene_from_dict
from lifepredict.report.page import shipped_scene_path

KD = 1.35e-8
GEAR = shipped_scene_path()


@pytest.fixture(scope="module")
def cal():
    return calibration_from_options(None, KD, "1:2000,100:1000", "1.2e-8:1.5e-8")


@pytest.fixture(scope="module")
def stages():
    return scene_from_dict(read_base(GEAR), "test").stages


def _designs(points):
    base = read_base(GEAR)
    out = []
    for p in points:
        s = apply_design(base, p)
        out.append(Design(p, s, content_hash(s)))
    return out


def _reference_history(st, allowable_mm):
    """The history as simulate_wear made it before: a mesh pass for every trial jump."""
    grids = wear.flank_grids(st.geometry, 481)
    n = (st.meshes_per_input_rev1, st.meshes_per_input_rev2)

    def rates(a, b, dn, pressure=False):
        mp = wear.mesh_pass(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, a, b,
                            grids, 241, sharing="worn", meshes_per_rev=n, pressure=pressure)
        return KD * n[0] * mp.rate1, KD * n[1] * mp.rate2, mp

    revs, hh1, hh2, life, _, _, rejected, warns = wear.jump_to_allowable(rates, 481, allowable_mm, 0.05, 400)
    return revs, hh1, hh2, life, rates(hh1[-1], hh2[-1], 0.0, pressure=True)[2], rejected, warns


def _same_pass(a, b):
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert np.array_equal(x, y, equal_nan=True), f.name
        else:
            assert x == y, f.name


def test_simulate_wear_on_the_unworn_rates_is_the_pass_per_jump_history(stages):
    for st in stages:
        h = wear.simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, KD,
                               (st.meshes_per_input_rev1, st.meshes_per_input_rev2), 0.002)
        revs, hh1, hh2, life, last, rejected, warns = _reference_history(st, 0.002)
        assert np.array_equal(h.revolutions, revs) and np.array_equal(h.h1, hh1) and np.array_equal(h.h2, hh2)
        assert h.life_revolutions == life and h.n_rejected == rejected and h.warnings == warns
        _same_pass(h.last, last)
        assert len(revs) > 10      # many jumps: the shortcut skipped that many passes


def test_simulate_wear_redoes_the_history_when_the_rates_read_the_profile(stages, monkeypatch):
    """The claim is checked, not assumed: rates made to depend on the wear (a planted change of the model)
    make the final pass differ from the unworn one, and the history is redone pass by pass, as the
    reference does it with the same planted model."""
    import dataclasses

    st = stages[0]
    real = wear.mesh_pass
    calls = []

    def profile_dependent(geom, omega, load, ec, c, h1, h2, *a, **k):
        calls.append(1)
        mp = real(geom, omega, load, ec, c, h1, h2, *a, **k)
        return dataclasses.replace(mp, rate1=mp.rate1 * (1.0 + 50.0 * float(np.max(h1))))

    monkeypatch.setattr(wear, "mesh_pass", profile_dependent)
    h = wear.simulate_wear(st.geometry, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, KD,
                           (st.meshes_per_input_rev1, st.meshes_per_input_rev2), 0.002)
    assert len(calls) > len(h.revolutions)         # a pass per trial jump again
    revs, hh1, hh2, life, last, rejected, warns = _reference_history(st, 0.002)
    assert np.array_equal(h.revolutions, revs) and np.array_equal(h.h1, hh1) and h.life_revolutions == life
    r1 = np.diff(h.h1, axis=0) / np.diff(h.revolutions)[:, None]
    assert not np.allclose(r1[0], r1[-1], rtol=1e-3, atol=0.0)  # the wear rate grew with the wear, as planted


def test_the_reference_pairs_gap_minimum_and_the_unworn_flank_shortcut(stages):
    """x* of the reference pair from its column alone equals its column of every pair's search, with and
    without wear; an unworn flank's 0.0 equals the interpolated zeros."""
    from lifepredict.gears.contact import pairs_at

    st = stages[0]
    g = st.geometry
    grids = wear.flank_grids(g, 481)
    h = wear.simulate_wear(g, st.omega1_rad_s, st.load_n_mm, st.ec_mpa, st.mesh_stiffness_n_mm2, KD,
                           (st.meshes_per_input_rev1, st.meshes_per_input_rev2), 0.002)
    xi = np.linspace(g.xi_start_mm, g.xi_end_mm, 241)
    pos, k = pairs_at(g, xi)
    p = np.where(np.isnan(pos), g.xi_pitch_mm, pos)
    pairs = (p, g.rho2_mm(p), g.equivalent_radius_mm(p), *g.flank_rate_mm_per_tangent(p))
    col = list(k).index(0)
    for h1, h2 in ((np.zeros(481), np.zeros(481)), (h.h1[-1], h.h2[-1])):
        e_all, x_all = wear._worn_gap_minimum(g, st.load_n_mm, st.ec_mpa, h1, h2, grids, pairs, 321)
        e_col, x_col = wear._worn_gap_minimum(g, st.load_n_mm, st.ec_mpa, h1, h2, grids,
                                              tuple(a[:, col:col + 1] for a in pairs), 321)
        assert np.array_equal(x_col[:, 0], x_all[:, col]) and np.array_equal(e_col[:, 0], e_all[:, col])
    q = np.linspace(-1.0, 2.0 * g.xi_end_mm, 97).reshape(1, -1)
    for grid in grids:
        assert np.array_equal(grid.wear_at_rho(np.zeros(481), q) + q, grid.at_rho(np.zeros(481), q) + q)
        assert np.array_equal(grid.wear_at_rho(h.h1[-1], q), grid.at_rho(h.h1[-1], q))


def test_the_scaled_fallback_reuses_its_reference_runs_final_pass(cal, tmp_path):
    """A design outside the surrogate's envelope alone in its geometry group: its worn-profile pressure is
    the reference run's final pass (not computed twice); that pass computed afresh agrees."""
    designs = _designs([{"material": "brass"}])
    row = ScaledLifeModel(cal, cache_dir=tmp_path).predict(designs)[0]
    _, base, _ = evaluate_direct(designs[0], cal.to_dict(), True)
    scene = scene_from_dict(designs[0].scene, "test")
    st, b = scene.stages[base.i_lim], base.stages[base.i_lim]
    mp = wear.mesh_pass(st.geometry, st.omega1_rad_s, (st.load_n_mm / st.ec_mpa) * st.ec_mpa, st.ec_mpa,
                        st.mesh_stiffness_n_mm2, b.h1_final_mm, b.h2_final_mm,
                        wear.flank_grids(st.geometry, len(b.h1_final_mm)), b.n_positions, sharing="worn",
                        meshes_per_rev=(st.meshes_per_input_rev1, st.meshes_per_input_rev2), friction=st.friction)
    assert row.limiting_p_final_mpa == pytest.approx(mp.p_max_mpa[base.limiting.traverse_index], rel=1e-12)
    assert row.window_verdict == "exact" and row.pressure_interp_error == 0.0


def test_latin_hypercube_is_scipys():
    qmc = pytest.importorskip("scipy.stats").qmc
    for d, n, seed in ((5, 1000, 0), (1, 7, 3), (3, 50, 4), (8, 2000, 123)):
        assert np.array_equal(latin_hypercube(d, n, seed), qmc.LatinHypercube(d=d, seed=seed).random(n))


def test_nearest_sample_is_griddatas_nearest():
    from scipy.interpolate import griddata

    rng = np.random.default_rng(1)
    pts, q = rng.uniform(size=(500, 2)), rng.uniform(size=(1600, 2))
    v = rng.normal(size=500)
    assert np.array_equal(v[nearest_sample(pts, q)], griddata(pts, v, q, method="nearest"))


def test_local_or_workers_rule_and_the_rows_on_workers(cal, tmp_path, monkeypatch):
    """A few seconds of work stays in this process (the workers would cost more to start); forced onto
    two worker processes (WORKER_START_S = 0) the same sweep gives the same rows, inside the envelope
    and on the scaled fallback outside it."""
    assert runner.local_or_workers(1.0, 2) == (1, "local", None)
    assert runner.local_or_workers(2.5 * runner.WORKER_START_S, 2) == (2, "local", None)
    assert runner.local_or_workers(0.1, 2, "dask") == (2, "dask", None)           # asked for by name
    assert runner.local_or_workers(0.1, 2, "local", "tcp://h:1") == (2, "local", "tcp://h:1")
    designs = _designs([{}, {"scene.face_width_mm": 0.6}, {"gears.planet.teeth": 17}, {"scene.pressure_angle_deg": 28.0},
                        {"scene.allowable_wear_mm": 0.022}])
    local = SurrogateLifeModel(cal, n_jobs=2, cache_dir=tmp_path / "a").predict(designs)
    monkeypatch.setattr(runner, "WORKER_START_S", 0.0)
    spawned = []
    real = runner.parallel_map

    def spy(fn, tasks, n_jobs=1, *a, **k):
        spawned.append(n_jobs)
        return real(fn, tasks, n_jobs, *a, **k)

    import lifepredict.design.scaled_model as sm
    import lifepredict.design.surrogate_model as srm
    monkeypatch.setattr(srm, "parallel_map", spy)
    monkeypatch.setattr(sm, "parallel_map", spy)
    workers = SurrogateLifeModel(cal, n_jobs=2, cache_dir=tmp_path / "b").predict(designs)
    assert 2 in spawned
    assert [r.method for r in local][-2:] == ["scaled", "scaled"]
    for a, b in zip(local, workers):
        for f in fields(a):
            x, y = getattr(a, f.name), getattr(b, f.name)
            assert x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y)), f.name


def _bisection_approach(gap, dx, target, n_iter=60):
    """The Winkler approach as ``wear._winkler_approach`` found it before: 60 bisection steps."""
    lo, hi = np.zeros_like(target), target / dx
    for _ in range(n_iter):
        mid = 0.5 * (lo + hi)
        big = np.sum(np.clip(mid[:, None] - gap, 0.0, None), axis=1) * dx > target
        hi, lo = np.where(big, mid, hi), np.where(big, lo, mid)
    return 0.5 * (lo + hi)


def test_winkler_approach_exact_root_is_the_bisections():
    """The exact root of the piecewise-linear foundation load against the bisection it replaced, on gaps
    as the callers give them (minimum 0, inf beyond the flank): 1e-14 (bisection to 2^-60 of a bracket
    ~20 d wide is ~2e-17 d; the exact formula's round-off ~1e-16); and the load it carries is the target."""
    rng = np.random.default_rng(7)
    for beyond in (False, True):
        gap = rng.uniform(0.0, 1e-3, (40, 513)) ** 2
        if beyond:
            gap[:, :25] = np.inf
        gap -= np.min(gap, axis=1, keepdims=True)
        dx, target = rng.uniform(1e-4, 1e-3, 40), rng.uniform(1e-13, 1e-7, 40)
        d = wear._winkler_approach(gap, dx, target)
        np.testing.assert_allclose(d, _bisection_approach(gap, dx, target), rtol=1e-14, atol=0.0)
        np.testing.assert_allclose(np.sum(np.clip(d[:, None] - gap, 0.0, None), axis=1) * dx, target, rtol=1e-12)


def test_torque_capacity_steps_alternating_across_the_envelope_stop_unconverged():
    """A fixed point T <- T life(T) / target that crosses the surrogate's envelope and back (two models, two
    lives: here 1.1 x and 0.9 x the target either side of T0) never converges; it was iterated 12 times,
    it now stops at the second crossing, marked, and a design that crosses once and converges is kept."""
    from types import SimpleNamespace

    from lifepredict.design.sweep import Target, solve_torque_capacity

    target = Target(hours=2.0)
    col = target.column("p10")
    calls = []

    class Model:
        method = "surrogate"

        def predict(self, trial):
            calls.append(len(trial))
            out = []
            for d in trial:
                t, k = d.point["operation.input_torque_n_mm"], d.point["scene.face_width_mm"]
                if k == 0.5:          # alternates: 1.1 x target below T0 = 0.5 (surrogate), 0.9 x above (scaled)
                    life, m = (1.1, "surrogate") if t < 0.5 else (0.9, "scaled")
                else:                 # crosses once, then life ~ 1/T on the fallback: converges there
                    life, m = (1.2 * 0.45 / t, "surrogate") if t < 0.5 else (0.52 / t, "scaled")
                out.append(SimpleNamespace(method=m, valid=True, reason="", **{col: life * target.value}))
            return out

    designs = [Design({"scene.face_width_mm": w, "operation.input_torque_n_mm": 0.45}, {}, f"d{w}")
               for w in (0.5, 0.6)]
    tc = {"max_torque_n_mm": [0.46, 0.45], "from_index": [0, 1], "grid": False}
    out = solve_torque_capacity(tc, Model(), read_base(GEAR), designs, target, "p10")
    assert out["converged"] == [False, True]
    assert "alternate across the envelope" in out["note"] and len(calls) < 12
    assert out["max_torque_n_mm"][1] == pytest.approx(0.52, rel=1e-9)


def test_torque_capacity_solve_takes_secant_steps_to_the_closed_form_root():
    """On a life ~ T^-a (a = 1.3: the load group in the surrogate's correction bends the 1/T law), the solve
    reaches the closed-form T_max = (c / target)^(1/a) to 1e-9 in fewer model calls than the fixed point
    T <- T life / target alone, which shrinks the error by |1 - a| = 0.3 a step (~17 steps to 1e-9)."""
    from types import SimpleNamespace

    from lifepredict.design.sweep import Target, solve_torque_capacity
    from lifepredict.design.torque import torque_step

    target = Target(hours=2.0)
    col, a, c = target.column("p10"), 1.3, 0.8
    calls = []

    class Model:
        method = "surrogate"

        def predict(self, trial):
            calls.append(len(trial))
            return [SimpleNamespace(method="surrogate", valid=True, reason="",
                                    **{col: target.value * c * d.point["operation.input_torque_n_mm"] ** -a})
                    for d in trial]

    designs = [Design({"scene.face_width_mm": 0.5, "operation.input_torque_n_mm": 0.45}, {}, "d")]
    out = solve_torque_capacity({"max_torque_n_mm": [0.45], "from_index": [0], "grid": False}, Model(),
                                read_base(GEAR), designs, target, "p10")
    assert out["converged"] == [True]
    # converged means life / target within 1e-9; life ~ T^-1.3 turns that into <= 1e-9 / 1.3 in T; rel 1e-8 leaves
    # room for the float rounding of T^-a (pure Python floats, ~1e-16: no library in the loop)
    assert out["max_torque_n_mm"][0] == pytest.approx(c ** (1.0 / a), rel=1e-8)
    assert len(calls) <= 8
    # the step itself: the secant root where the slope is near -1, the fixed point where it is not or unknown;
    # IEEE double arithmetic of a few operations on Python floats (no library), so a few ulps at most
    assert torque_step((0.0, 0.3), None) == pytest.approx(0.3, rel=1e-15)
    assert torque_step((0.1, 0.3), (0.0, 0.43)) == pytest.approx(0.1 - 0.3 / -1.3, rel=1e-12)
    assert torque_step((0.1, 0.3), (0.0, 0.8)) == pytest.approx(0.4, rel=1e-15)        # slope -5: fixed point
