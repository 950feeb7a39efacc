"""One mesh position of the tooth-pair FE kept as its condensed contact only (``CondensedToothContact``),
and the contact solve both it and the full model run (``solve_contact``).

A ``fem.tooth_contact.ToothContactModel`` holds both gears' sector meshes, their P2 bases, the
assembled stiffness and its sparse factorisation. On the shipped planetary's sun-planet mesh that is
~0.3 GB a position, of which the SuperLU factors L and U are 255 MB (5.4e6 nonzeros each per body),
the stiffness matrices 26 MB and the bases and meshes a few MB; the condensed contact operator (mortar
compliance on the flank vertices, exact involute gap, signs, tangent coordinates) is ~0.2 MB
(benchmarks/bench_gear_fe.py --memory, docs/performance.md "FE flank wear: memory per position").
A contact solve needs only that operator: the gap is

    g = g0 + offset - delta + (M_ee + mu M_et S) lambda

(fem/tooth_contact.py), so ``ToothContactModel.condensed()`` copies it out and the model with its
factorisation can be dropped. What is lost is every field that needs a displacement solve: the root
stress (``root_stress_mpa`` is empty in a condensed result) and the VTU export; the FE flank wear
reads neither. Pressures, loads, gaps, contact edges and the transmission error are those of the full
model: the same arrays enter the same active-set LCP (tests/test_gear_fe_memory.py).
"""
from __future__ import annotations

import time

import numpy as np

from lifepredict.errors import InputError, require_nonnegative, require_positive

from fem.contact import contact_edges, solve_lcp
from fem.tooth_pair import PairContact, ToothContactResult

#: the attributes of a position model that a contact solve reads (copied by ``condensed``)
CONTACT_FIELDS = ("pair", "xi_mm", "points", "truncated", "e", "et", "t1", "c1", "c2", "tau0_1", "tau0_2",
                  "mesh_size", "zone", "m_ee", "m_et", "g0_v", "sign_v", "xi_v", "t_v", "d_mortar", "w_mortar",
                  "pair_slices_v", "n_dofs", "build_s")


def solve_contact(model, load_n_mm: float, friction: float = 0.0, gap_offset_mm=None,
                  pair_compliance_mm_per_n=None):
    """The contact of one position model (full or condensed) under the normal load ``load_n_mm``.

    Arguments as ``ToothContactModel.solve``. Returns (pairs, forces on all pinion flank nodes,
    vertex pressures, transmission error [um], LCP iterations, load, mu); warm-starts from and
    updates ``model._last_active``."""
    load = require_positive("load_n_mm", load_n_mm, "N/mm")
    mu = require_nonnegative("friction", friction)
    m = model.m_ee + (mu * model.m_et * model.sign_v[None, :] if mu else 0.0)
    if pair_compliance_mm_per_n is not None:
        m = np.array(m, dtype=float, copy=True)
        for i1, c in zip(model.pair_slices_v, pair_compliance_mm_per_n):
            m[np.ix_(i1, i1)] += float(c)
    b = model.g0_v.copy()
    if gap_offset_mm is not None:
        b = b + np.asarray(gap_offset_mm, dtype=float)
    w = 1.0 + mu * model.sign_v * model.xi_v / model.pair.rb1
    lam, delta, active, history = solve_lcp(m, b, load, initial_active=model._last_active, weights=w)
    model._last_active = active
    gap = b - delta + m @ lam
    p = lam / model.d_mortar
    f = model.w_mortar @ p                      # consistent nodal forces on all flank nodes
    pairs = []
    for ip, (k, x, pt, bh, rho1, rho2) in enumerate(model.points):
        i1 = model.pair_slices_v[ip]
        tt = model.t_v[i1]
        act = active[i1]
        edge_lo, edge_hi = model.truncated[ip]
        if np.any(act) and ((act[0] and not edge_lo) or (act[-1] and not edge_hi)):
            raise InputError(f"mesh position xi = {model.xi_mm:.6g} mm: the contact of pair {k} reaches the "
                             "edge of its candidate zone (tip contact or zone too small); raise zone")
        if np.count_nonzero(act) >= 2:
            left, right = contact_edges(tt, p[i1], gap[i1])
        else:
            left = right = 0.0
        # the pair's friction sign: the load-weighted mean of its nodes' own signs (which change sign inside
        # the band at the pitch point, fem/tooth_contact.py), so that sum_k P_k (1 + mu s_k xi_k / rb1) = P'
        s, lk = model.sign_v[i1], lam[i1]
        centre = float(np.sum(s * lk) / float(np.sum(lk))) if np.sum(lk) > 0 else float(s[0])
        pairs.append(PairContact(k, x, tt, p[i1], gap[i1], float(lam[i1].sum()), float(p[i1].max()),
                                 0.5 * (right - left), (left, right), centre, rho1, rho2))
    return pairs, f, p, 1e3 * delta, len(history), load, mu


def contact_result(model, pairs, f, p, te_um, iterations, load, mu, root_stress: dict, t0: float):
    """The ``ToothContactResult`` of a ``solve_contact`` (``root_stress``: {body: MPa}, {} if not computed)."""
    ref = max(pairs, key=lambda q: q.load_n_mm)
    return ToothContactResult(model.xi_mm, load, mu, pairs, te_um, load / te_um, root_stress,
                              max(q.max_pressure_mpa for q in pairs), ref.half_width_mm, model.n_dofs,
                              iterations, time.perf_counter() - t0, {"forces": f, "pressure": p})


class CondensedToothContact:
    """A position model reduced to its contact operator (``ToothContactModel.condensed()``).

    ``solve`` as ``ToothContactModel.solve``, without the root stress (``root_stress_mpa`` = {}):
    no mesh, basis, stiffness or factorisation is kept. ``nbytes``: what its arrays hold."""

    def __init__(self, model):
        for name in CONTACT_FIELDS:
            value = getattr(model, name)
            setattr(self, name, value.copy() if isinstance(value, np.ndarray) else value)
        self.pair_slices_v = [np.array(s, copy=True) for s in model.pair_slices_v]
        self._last_active = None

    @property
    def nbytes(self) -> int:
        arrays = [v for v in vars(self).values() if isinstance(v, np.ndarray)] + list(self.pair_slices_v)
        return int(sum(a.nbytes for a in arrays))

    def solve(self, load_n_mm: float, friction: float = 0.0, gap_offset_mm=None,
              pair_compliance_mm_per_n=None) -> ToothContactResult:
        t0 = time.perf_counter()
        out = solve_contact(self, load_n_mm, friction, gap_offset_mm, pair_compliance_mm_per_n)
        return contact_result(self, *out, root_stress={}, t0=t0)


#: root-fillet element size / module of the FE flank wear's position models: 1/20, ``ToothContactModel``'s
#: default (set for the root stress). The wear reads the pair loads and the contact, never the root
#: stress, and the tooth compliance that shares the load converges on a coarser fillet: at m/10 the load
#: shares moved <= 3e-4 and the FE wear life -0.08 % on the textbook steel pair (wear below the tooth
#: deflection, where the compliance matters most) and 0 to 6 digits on the planetary's sun-planet, with
#: 40-45 % fewer nodes and build time (tests/test_gear_fe_memory.py, docs/performance.md). Not the
#: default yet: it moves the load-curve roughness of the gear surrogate card's held-out FE runs
#: (0.036 -> 0.025 on the one tests/test_gear_surrogate.py re-runs), so it goes with the card's rebuild.
WEAR_FILLET_REL = 1 / 20
#: the coarser fillet measured above (``FEMeshWear(..., h_fillet_rel=WEAR_FILLET_COARSE_REL)``)
WEAR_FILLET_COARSE_REL = 1 / 10

#: position models built at once (threads) by ``build_positions``: two, the cores of the machine these
#: targets are set on; more would hold more full models (~0.3 GB each) at a time for little gain
BUILD_THREADS = 2


def build_positions(build, positions, threads: int | None = None, progress=None) -> list:
    """``[build(xi) for xi in positions]``, up to ``threads`` (default ``BUILD_THREADS``, capped at the
    cores this process may use) built at once in threads. ``build`` returns the condensed operator, so at
    most ``threads`` full models (meshes, factorisations) are alive at a time. Threads, not processes:
    SuperLU's factorisation (scipy) releases the GIL, so two builds overlap there without copying the
    process; CHOLMOD (scikit-sparse 0.4) holds it, so with it the builds mostly take turns (same results,
    less gain). ``progress(j)`` after each finished build, in order. The results are the serial ones:
    each build is independent and deterministic."""
    import os
    from concurrent.futures import ThreadPoolExecutor

    from lifepredict.progress import blas_threads

    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - macOS / Windows
        cores = os.cpu_count() or 1
    n = max(1, min(BUILD_THREADS if threads is None else int(threads), cores, len(positions)))
    if n == 1:
        out = []
        for j, xi in enumerate(positions):
            out.append(build(xi))
            if progress:
                progress(j)
        return out
    # one BLAS limit around all threads (the builds' own nested limits then restore this one, not the caller's)
    with blas_threads(), ThreadPoolExecutor(max_workers=n) as pool:
        futures = [pool.submit(build, xi) for xi in positions]
        out = []
        for j, fut in enumerate(futures):
            out.append(fut.result())
            if progress:
                progress(j)
        return out
