"""``ScaledLifeModel`` (the fast path). What the wear model makes exact (``gears.wear``):
the local Archard rates of a mesh pass do not depend on the worn profile (the worn load
sharing and the deposit position use only the unworn kinematics), and they are
proportional to the mesh load per face width q = F_n / b and independent of the speed
(|vs| dt = |v1 - v2| dxi / (rb1 omega1) does not contain omega1) and of the elastic
constants (the deposit is at the nominal contact point). So the flank wear grows
linearly, h(N) = N kD q r(xi) with a shape r fixed by the tooth geometry, and
  life = N_ref (q_ref / q) (h_allow / h_allow,ref) (kD_ref / kD)  exactly,
with the same limiting flank point. The wear history's final profile is the
reference's scaled by h_allow / h_allow,ref (the cycle-jump sequence is the same in
units of h_allow / rate). Unworn Hertz pressures scale as sqrt(q Ec) and sliding
speeds as the input speed, exactly. One direct simulation per distinct geometry
(module, pressure angle, teeth, profile shifts, planets, friction coefficient: it sets the pairs'
loads through the torque balance) therefore serves every variant of torque, face width, allowable
wear, speed, friction scatter and material.

Not exact: the worn-profile (final) pressure, which decides part of the window
check. The band pressure on the worn gap (``wear.band_pressure``, theory §8.8.1) makes
p_final = Ec sqrt(u) F(u) with u = q / Ec and F depending on the worn shape relative to
the band width, not exactly a power law (0.5 -> 2 N mm on the shipped example, limiting
point: 362.87 -> 725.74 MPa, the Hertz scaling to round-off there; the raw Winkler p_max it replaced
gave 838 -> 1120 MPa against 1675). It is computed
by ``mesh_pass`` on the reference's final profile at every distinct u of a group when
there are at most ``n_nodes`` of them, else at ``n_nodes`` log-spaced u and
interpolated (log-log, per flank point), with the interpolation error measured at the
midpoints by further exact passes and stored per design (``pressure_interp_error``).

A calibration's kD(p, v) = k0 (p/p0)^a (v/v0)^b law (``calibration.campaign``): the reference run
integrates it (``gears.wear``, local kD at the band mean pressure q/(2b) and the sliding speed), and a
power law is scale-free: a variant's band mean pressure is the reference's times
f_p = sqrt(q Ec / (q_ref Ec_ref)) and its sliding speed times f_v = omega1 / omega1_ref at EVERY traverse
sample, so its local kD is the reference's times f_p^a f_v^b all along the flank. The rate shape, the
limiting point and the final profile stay the reference's, and a stage's life is divided by
f_p^a f_v^b, exactly (``law_scale``). Only the limiting STAGE can move (f_p differs between stages when
the gears' materials change differently); such a design is given the direct simulation instead
(``method`` "direct", tests/test_design_kd_law.py).
"""
from __future__ import annotations

import copy
import math
import time
from dataclasses import replace

import numpy as np

from lifepredict.physics.kd_band import kd_quantiles, life_quantiles
from lifepredict.design.model import (REFERENCE_FORMAT, SCALING_KEYS, Design, DesignRow, ReferenceRun, _cached_direct,
                                      _direct_path, _validate, evaluate_direct, law_key, stage_volume_mm3)
from lifepredict.design.runner import cache_load, cache_path, cache_save, local_or_workers, parallel_map

#: one process's seconds for a direct run of a stage (the fast model, ``gears.wear.simulate_wear``) and for a
#: pass on a worn profile (the band pressure), measured on this box: the estimates that decide between
#: this process and local workers (``runner.local_or_workers``)
DIRECT_STAGE_S, WORN_PASS_S = 0.15, 0.15


def geometry_key(scene_dict: dict) -> str:
    """Content hash of what the scaled model cannot scale: everything but ``SCALING_KEYS`` and materials."""
    from lifepredict.design.spec import design_id

    d = copy.deepcopy(scene_dict)
    for key in SCALING_KEYS:
        sec, name = key.split(".")
        if isinstance(d.get(sec), dict):
            d[sec].pop(name, None)
    for g in d.get("gears", {}).values():
        if isinstance(g, dict):
            g.pop("material", None)
    return design_id("geometry", d)


def final_pressures(scene_dict: dict, base: ReferenceRun, allow_mm: float, u_by_stage: list[np.ndarray],
                    n_nodes: int, window=None, stages=None) -> list[dict | None]:
    """Worn-profile p_max / Ec along each stage's traverse at nodes in u = q / Ec.

    Returns per stage {"u": nodes, "g": (n_nodes, J) p_final/Ec, "error": measured max
    relative interpolation error of the limiting point's pressure at the node midpoints and
    at the interior nodes left out (a sample of the error, not a bound),
    "share_error": the largest change of the window share (this stage's final points,
    as a share of all points) the interpolation caused there; both 0 when every u is a node}.
    ``stages``: indices of the stages to compute (default all; the others give None).
    """
    from lifepredict.gears.geometry import scene_from_dict
    from lifepredict.gears.wear import flank_grids, mesh_pass

    scene = scene_from_dict(scene_dict, "design")
    scale_h = allow_mm / base.allowable_wear_mm
    n_points = 2 * sum(int(np.sum(b.loaded)) for b in base.stages)
    out = []
    for s, (st, b, us) in enumerate(zip(scene.stages, base.stages, u_by_stage)):
        if stages is not None and s not in stages:
            out.append(None)
            continue
        us = np.unique(np.asarray(us, dtype=float))
        grids = flank_grids(st.geometry, len(b.h1_final_mm))
        h1, h2 = b.h1_final_mm * scale_h, b.h2_final_mm * scale_h

        # the reference run's own operating point: its final pass (the same profile, geometry, modulus,
        # speed and load; u Ec may differ from its load by an ulp, the pressure so by ~1e-16) is not made twice
        own = (scale_h == 1.0 and b.ec_mpa == st.ec_mpa and b.omega1_rad_s == st.omega1_rad_s
               and len(b.p_final_mpa) == b.n_positions)

        def p_over_ec(u):
            if own and u == b.load_n_mm / b.ec_mpa:
                return b.p_final_mpa / st.ec_mpa
            mp = mesh_pass(st.geometry, st.omega1_rad_s, u * st.ec_mpa, st.ec_mpa, st.mesh_stiffness_n_mm2, h1, h2,
                           grids, b.n_positions, sharing="worn",
                           meshes_per_rev=(st.meshes_per_input_rev1, st.meshes_per_input_rev2), friction=st.friction)
            return mp.p_max_mpa / st.ec_mpa

        if len(us) <= n_nodes:
            nodes, checks = us, np.array([])
        else:
            nodes = np.geomspace(us[0], us[-1], n_nodes)
            checks = np.sqrt(nodes[:-1] * nodes[1:])  # worst place of a piecewise-linear interpolant
        g = np.array([p_over_ec(u) for u in nodes])
        err = share_err = 0.0
        loaded = b.loaded
        j = base.limiting.traverse_index
        # error samples: the midpoints (extra exact passes) and, free, every interior node left
        # out of the interpolation (over two intervals, so it if anything overstates the error)
        samples = [(p_over_ec(u), interp_g(nodes, g, np.array([u]))[0]) for u in checks]
        if len(checks):
            samples += [(g[k], interp_g(np.delete(nodes, k), np.delete(g, k, axis=0), nodes[k:k + 1])[0])
                        for k in range(1, len(nodes) - 1)]
        for exact, approx in samples:
            if s == base.i_lim and loaded[j]:
                err = max(err, abs(approx[j] / exact[j] - 1.0))
            if window is not None:
                # velocities do not change the verdict difference: take them inside
                v = np.full(int(np.sum(loaded)), math.sqrt(window.velocity_mm_s[0] * window.velocity_mm_s[1]))
                a = window.contains(approx[loaded] * st.ec_mpa, v)
                e = window.contains(exact[loaded] * st.ec_mpa, v)
                share_err = max(share_err, float(np.sum(a != e)) / n_points)
        out.append({"u": nodes, "g": g, "error": float(err), "share_error": share_err})
    return out


def interp_g(nodes: np.ndarray, g: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation of log g in log u, per flank point; (len(u), J)."""
    if len(nodes) == 1:
        return np.repeat(g[:1], len(u), axis=0)
    lg = np.log(np.where(g > 0, g, 1.0))
    x = np.log(nodes)
    t = np.clip(np.log(u), x[0], x[-1])
    k = np.clip(np.searchsorted(x, t, side="right") - 1, 0, len(x) - 2)
    w = ((t - x[k]) / (x[k + 1] - x[k]))[:, None]
    out = np.exp((1 - w) * lg[k] + w * lg[k + 1])
    return np.where(g[0] > 0, out, 0.0)


def _cached_base(design: Design, cal_dict: dict, cache_dir, gkey: str):
    """The reference run of a geometry group, cached by the group (any member serves: that is
    the scaling claim), so a later sweep over other torques / widths / materials reuses it."""
    from lifepredict.design.spec import cache_key

    # what the base holds (lives, worn profiles, pressures) depends on kD, not on the window or the CI
    key = cache_key("base", REFERENCE_FORMAT, gkey, float(cal_dict["kd"]), law_key(cal_dict))
    path = cache_path(cache_dir, f"base-{key}.pkl")
    hit = cache_load(path)
    if hit is not None:
        return hit
    row, base, _ = evaluate_direct(design, cal_dict, True, False)
    cache_save(path, (row, base))
    # the same run is this design's direct result: a later verification of it reads it back
    cache_save(_direct_path(design, cal_dict, False, cache_dir), (row, base, None))
    return row, base


def _cached_nodes(scene_dict, base, allow, us, n_nodes, cache_dir, window=None, gkey: str = ""):
    from lifepredict.design.spec import cache_key

    # keyed by the geometry group (p_final / Ec is a function of u = q / Ec there, whichever
    # member's scene carries the mesh passes)
    key = cache_key("nodes", gkey or scene_dict, base.allowable_wear_mm, base.kd, base.kd_law, allow,
                       [list(map(float, np.unique(u))) for u in us], n_nodes,
                       None if window is None else window.to_dict())
    path = cache_path(cache_dir, f"nodes-{key}.pkl")
    hit = cache_load(path)
    if hit is not None:
        return hit
    out = final_pressures(scene_dict, base, allow, us, n_nodes, window)
    cache_save(path, out)
    return out


def _cached_final_pressures(scene_dict, base, allow, us, n_nodes, window, stages, cache_dir, gkey):
    """``final_pressures`` of borderline designs, cached so an interrupted sweep resumes."""
    from lifepredict.design.spec import cache_key

    key = cache_key("exact", gkey, base.allowable_wear_mm, base.kd, base.kd_law, allow,
                    [list(map(float, u)) for u in us], stages)
    path = cache_path(cache_dir, f"exact-{key}.pkl")
    hit = cache_load(path)
    if hit is not None:
        return hit
    out = final_pressures(scene_dict, base, allow, us, n_nodes, window, stages)
    cache_save(path, out)
    return out


def law_scale(stage, ref_stage, law) -> float:
    """f_p^a f_v^b: a power law's local kD of ``stage`` over its reference's at every flank point (module doc);
    1 without a law (``law`` None)."""
    if law is None:
        return 1.0
    f_p = math.sqrt(stage.load_n_mm * stage.ec_mpa / (ref_stage.load_n_mm * ref_stage.ec_mpa))
    return f_p ** law.a * (stage.omega1_rad_s / ref_stage.omega1_rad_s) ** law.b


def stage_lives(sc, base: ReferenceRun, law) -> list[float]:
    """Every stage's life of a design [input rev] at the calibrated kD by exact scaling of the reference run."""
    h = sc.allowable_wear_mm / base.allowable_wear_mm
    return [b.life_revolutions * (b.load_n_mm / st.load_n_mm) * h / law_scale(st, b, law)
            for st, b in zip(sc.stages, base.stages)]


class ScaledLifeModel:
    """One direct simulation per distinct geometry, exact scaling for the rest (module docstring)."""

    method = "scaled"

    def __init__(self, calibration, n_jobs: int = 1, backend: str = "local", cache_dir=None,
                 progress: bool = False, n_nodes: int = 9, exact_window_if=None, dask_address: str | None = None):
        self.calibration = calibration
        self.dask_address = dask_address   # a running Dask scheduler (runner.parallel_map)
        # exact_window_if(life_cycles, life_hours) -> bool: which borderline designs get the exact
        # worn-profile pass (e.g. only those meeting the target: the others cannot become
        # feasible, their verdict stays interpolated and is flagged); None: all of them
        self.exact_window_if = exact_window_if
        self.n_jobs = n_jobs
        self.backend = backend
        self.cache_dir = cache_dir
        self.progress = progress
        self.n_nodes = n_nodes
        self.stats_: dict = {}   # what the last predict measured (design.json stats)
        from lifepredict.calibration.campaign import kd_law_of

        self.law = kd_law_of(calibration)

    def _lives(self, sc, base: ReferenceRun, kq_cache: dict) -> tuple[dict, dict]:
        """Life quantiles (input revolutions, hours) of a design by exact scaling of its group's run."""
        cal = self.calibration
        n_sim = stage_lives(sc, base, self.law)[base.i_lim]
        qkey = (sc.friction, sc.friction_std)
        if qkey not in kq_cache:
            kq_cache[qkey] = kd_quantiles(cal.kd, cal.kd_ci95, sc.friction, sc.friction_std)
        kq = kq_cache[qkey]
        # kD of the reference run is the calibration's (the base cache is keyed by it), as in predict_life
        lives = life_quantiles(n_sim, cal.kd, kq)
        return lives, {q: sc.hours_for_revolutions(v) for q, v in lives.items()}

    def predict(self, designs: list[Design]) -> list[DesignRow]:
        t0 = time.perf_counter()
        cal = self.calibration
        cal_dict = cal.to_dict()
        self.n_borderline_ = self.n_direct_ = 0
        rows, scenes, groups = self._validated_groups(designs)
        keys = list(groups)
        n_stages = len(scenes[groups[keys[0]][0]].stages) if keys else 0
        bases = self._map(_cached_base, [(designs[groups[k][0]], cal_dict, self.cache_dir, k) for k in keys],
                          len(keys) * n_stages * DIRECT_STAGE_S, "direct runs (one per geometry)")
        # final-profile pressure nodes per (geometry, allowable wear)
        node_tasks, node_index = [], []
        for k, (brow, base) in zip(keys, bases):
            if base is None:
                for i in groups[k]:
                    rows[i] = replace(brow, design_id=designs[i].design_id, method=self.method)
                continue
            by_allow: dict[float, list[int]] = {}
            for i in groups[k]:
                by_allow.setdefault(scenes[i].allowable_wear_mm, []).append(i)
            for allow, idx in by_allow.items():
                us = [np.array([scenes[i].stages[s].load_n_mm / scenes[i].stages[s].ec_mpa for i in idx])
                      for s in range(len(base.stages))]
                node_tasks.append((designs[groups[k][0]].scene, base, allow, us, self.n_nodes, self.cache_dir,
                                   cal.window, k))
                node_index.append((base, idx, k))
        n_passes = sum(min(len(np.unique(u)), 2 * self.n_nodes) for t in node_tasks for u in t[3])
        node_results = self._map(_cached_nodes, node_tasks, n_passes * WORN_PASS_S, "worn-profile pressures")
        kq_cache: dict = {}
        # 1) interpolate the worn-profile pressures; find the borderline designs
        subgroups, exact_tasks, exact_index = [], [], []
        n_unresolved = 0
        for (base, idx, gkey), nodes in zip(node_index, node_results):
            sub, tasks = self._interpolated_group(designs, scenes, base, idx, gkey, nodes, kq_cache)
            n_unresolved += int(sub[-1].sum())
            subgroups.append(sub)
            exact_tasks += tasks
            exact_index += [len(subgroups) - 1] * len(tasks)
        exact = self._map(_cached_final_pressures, exact_tasks, sum(t[4] for t in exact_tasks) * WORN_PASS_S,
                          "borderline designs (exact worn-profile pressure)")
        exact_by_group: dict[int, list] = {}
        for k, res in zip(exact_index, exact):
            exact_by_group.setdefault(k, []).append(res[subgroups[k][0].i_lim])
        # 2) rows
        for k, sub in enumerate(subgroups):
            self._group_rows(rows, designs, scenes, sub, exact_by_group.get(k), kq_cache)
        self.stats_ = {"seconds": time.perf_counter() - t0, "geometries": len(keys),
                       "borderline_exact": self.n_borderline_, "borderline_unresolved": n_unresolved,
                       **({"kd_law": {"method": "scaled exactly (a power law is scale-free)",
                                      "direct_limiting_stage_moved": self.n_direct_}} if self.law else {})}
        return rows

    def _map(self, fn, tasks: list, serial_s: float, desc: str) -> list:
        """``parallel_map`` of ``tasks`` on the model's workers, or in this process when they would cost
        more than the ~``serial_s`` seconds of work save (``runner.local_or_workers``)."""
        n_jobs, backend, address = local_or_workers(serial_s, self.n_jobs, self.backend, self.dask_address)
        return parallel_map(fn, tasks, n_jobs, backend, desc, self.progress, address)

    def _validated_groups(self, designs: list[Design]) -> tuple[list, list, dict[str, list[int]]]:
        """(rows with the invalid designs' filled in, scenes of the valid ones, design indices per geometry)."""
        rows: list[DesignRow | None] = [None] * len(designs)
        scenes = [None] * len(designs)
        groups: dict[str, list[int]] = {}
        for i, d in enumerate(designs):
            scene, bad = _validate(d, self.method)
            if bad is not None:
                rows[i] = bad
                continue
            scenes[i] = scene
            groups.setdefault(geometry_key(d.scene), []).append(i)
        return rows, scenes, groups

    def _interpolated_group(self, designs, scenes, base: ReferenceRun, idx: list[int], gkey: str, nodes: list,
                            kq_cache: dict) -> tuple[tuple, list]:
        """The interpolated worn-profile pressures of one (geometry, allowable wear) group and its borderline
        designs: ((base, idx, nodes, err, g_all, border, unresolved), exact-pass tasks of the borderline)."""
        p_lo, p_hi = self.calibration.window.pressure_mpa
        i_lim, j_lim = base.i_lim, base.limiting.traverse_index
        err = max(n["error"] for n in nodes)
        u_all = [np.array([scenes[i].stages[s].load_n_mm / scenes[i].stages[s].ec_mpa for i in idx])
                 for s in range(len(nodes))]
        g_all = [interp_g(n["u"], n["g"], u) for n, u in zip(nodes, u_all)]
        border = np.zeros(len(idx), dtype=bool)
        unresolved = np.zeros(len(idx), dtype=bool)
        if err > 0.0 and base.limiting_loaded:
            # Within the sampled interpolation error of a bound the verdict could flip, so the
            # limiting stage is computed exactly there. With the band pressure (wear.band_pressure,
            # theory §8.8.1) p_final / Ec is a power law in u wherever the worn gap is locally
            # quadratic on the band scale (the shipped example: error ~1e-16, the band a few
            # ulps wide); features of the worn gap on the band scale (or a path end within the
            # solve window) make F depend on u, and the error and the band grow.
            p_lim = g_all[i_lim][:, j_lim] * np.array([scenes[i].stages[i_lim].ec_mpa for i in idx])
            for bound in (p_lo, p_hi):
                border |= (p_lim >= bound / (1 + err)) & (p_lim <= bound * (1 + err))
            if self.exact_window_if is not None:
                for r in np.nonzero(border)[0]:
                    lc, lh = self._lives(scenes[idx[r]], base, kq_cache)
                    if not self.exact_window_if(lc, lh):
                        border[r], unresolved[r] = False, True
        ub = np.unique(u_all[i_lim][border])
        allow = scenes[idx[0]].allowable_wear_mm
        tasks = []
        for chunk in np.array_split(ub, max(1, min(len(ub), 4 * self.n_jobs))) if len(ub) else []:
            us = [chunk if s == i_lim else [] for s in range(len(nodes))]
            tasks.append((designs[idx[0]].scene, base, allow, us, len(chunk), None, [i_lim], self.cache_dir, gkey))
        return (base, idx, nodes, err, g_all, border, unresolved), tasks

    def _group_rows(self, rows: list, designs, scenes, sub: tuple, exact: list | None, kq_cache: dict) -> None:
        """The rows of one group's designs (``sub`` from ``_interpolated_group``; ``exact``: the exact
        worn-profile passes of its borderline designs)."""
        base, idx, nodes, err, g_all, border, unresolved = sub
        i_lim = base.i_lim
        method = self.method if err == 0.0 else "scaled+interp"
        share_err = max(n["share_error"] for n in nodes)
        if border.any():
            u_ex = np.concatenate([e["u"] for e in exact])
            g_ex = np.concatenate([e["g"] for e in exact])
            order = np.argsort(u_ex)
            u_ex, g_ex = u_ex[order], g_ex[order]
        for r, i in enumerate(idx):
            sc = scenes[i]
            if self.law is not None and int(np.argmin(stage_lives(sc, base, self.law))) != i_lim:
                # the law moved the limiting stage off the reference's: its limiting point is not scaled
                rows[i] = _cached_direct(designs[i], self.calibration.to_dict(), self.cache_dir, False)[0]
                self.n_direct_ += 1
                continue
            row_method, row_err, row_share_err = method, err, share_err
            verdict = "exact" if err == 0.0 else (
                "unresolved (borderline, misses the target)" if unresolved[r] else "interpolated")
            if border[r]:
                verdict = "exact"
                u = sc.stages[i_lim].load_n_mm / sc.stages[i_lim].ec_mpa
                g_all[i_lim][r] = g_ex[np.searchsorted(u_ex, u)]
                row_method, row_err = "scaled+interp (limiting point exact)", 0.0
                self.n_borderline_ += 1
            rows[i] = DesignRow(design_id=designs[i].design_id, valid=True, reason="",
                                **self._scaled_life_and_window(sc, base, [g[r] for g in g_all], kq_cache),
                                volume_mm3=stage_volume_mm3(sc), method=row_method,
                                pressure_interp_error=row_err, share_interp_error=row_share_err,
                                window_verdict=verdict)

    def _scaled_life_and_window(self, sc, base: ReferenceRun, g_final: list, kq_cache: dict) -> dict:
        """A design's row columns of the life, the limiting point and the window check, by exact scaling of
        the reference run (``g_final``: per stage the worn-profile p / Ec along its traverse)."""
        win = self.calibration.window
        lim = base.limiting
        i_lim, j_lim = base.i_lim, lim.traverse_index
        lives, hours = self._lives(sc, base, kq_cache)
        vr = sc.input_speed_rpm / base.input_speed_rpm
        ps, vs, lim_p, lim_v = [], [], [], []
        for s, (st, b) in enumerate(zip(sc.stages, base.stages)):
            f = math.sqrt(st.load_n_mm * st.ec_mpa / (b.load_n_mm * b.ec_mpa))
            loaded = b.loaded
            p0 = b.p_initial_mpa[loaded] * f
            p1 = (g_final[s] * st.ec_mpa)[loaded]
            v = b.velocity_mm_s[loaded] * vr
            ps += [p0, p1]
            vs += [v, v]
            if s == i_lim and loaded[j_lim]:
                lim_p = [b.p_initial_mpa[j_lim] * f, g_final[s][j_lim] * st.ec_mpa]
                lim_v = [b.velocity_mm_s[j_lim] * vr] * 2
        inside = win.contains(np.concatenate(ps), np.concatenate(vs))
        return {**{f"life_cycles_{q}": float(v) for q, v in lives.items()},
                **{f"life_hours_{q}": float(v) for q, v in hours.items()},
                "limiting_stage": lim.stage, "limiting_gear": lim.gear,
                "limiting_flank": lim.flank, "limiting_position": lim.position,
                "limiting_radius_mm": float(lim.flank_position_mm),
                "window_share": float(np.mean(inside)),
                "in_window": bool(np.all(win.contains(lim_p, lim_v))),
                "limiting_p_initial_mpa": float(lim_p[0]) if lim_p else None,
                "limiting_p_final_mpa": float(lim_p[1]) if lim_p else None,
                "limiting_velocity_mm_s": float(lim_v[0]) if lim_v else None}
