"""Sliding-distance stepping for local Archard wear (theory §1 eq. 4.9, theory §5 sec. 4.5).

Everything here works against an abstract contact solve

    solve(gap_offset_mm, extra_compliance_mm_per_mpa) -> pressure_mpa   (per contact node)

so it does not care whether the compliance comes from the scikit-fem contact core
(``fem.contact``) or from any other model. ``gap_offset_mm`` is the accumulated wear of both
bodies projected on the contact nodes (it opens the gap); ``extra_compliance`` is a per-node
diagonal compliance [mm/MPa] added to the elastic one.

Why backward Euler is the default. With h the gap offset and p(h) the pressure of the contact
problem, local Archard wear is dh/ds = W p(h) (W >= 0, per node kD times a local sliding
factor). The linearised pressure response is dp = -K dh, K the contact stiffness restricted to
the contact zone, whose largest eigenvalue grows like E*/h_mesh. Explicit Euler
h_{n+1} = h_n + ds W p_n therefore multiplies a grid-scale ripple by (1 - ds W lambda_max) and
blows up once ds > 2/(W lambda_max): the checkerboard/dent of the seed (dissertation sec. 4.5).
Backward Euler h_{n+1} = h_n + ds W p_{n+1} is unconditionally stable, and it is cheap here
because the unknown increment ds W p_{n+1} is linear in the new pressure: it is exactly an
extra compliance ds*W in the contact problem, so one implicit step costs ONE contact solve
(with the factorisation/compliance reused; only the diagonal changes).

Step size control (implicit default). The local truncation error of backward Euler is
~ ds/2 * |dh/ds(n+1) - dh/ds(n)|; we compare it with the increment itself:
    err = max|W (p_{n+1} - p_n)| / (2 max|W p_{n+1}|)
and accept when err <= tol. Because the local errors of a monotone running-in process have one
sign and add up relative to the accumulated wear, ``tol`` bounds the relative error of the
wear depth (checked against converged runs in benchmarks/bench_fe_wear.py).

The two seed strategies (dissertation sec. 4.5) are kept for comparison, both explicit Euler:
``explicit-delta``: ds such that the largest nodal wear of the increment is a fraction delta of
the surface element height; ``explicit-eps``: eq. 4.14 ds = eps*dh_max/(kD*p_centre), dh_max the
unloaded height difference between the contact-edge node and the centre node, eps = 0.15.
Neither rule knows the stability limit: on the pin-on-disc preset (mesh 0.1 a) the delta rule
asks for 28.7 mm, 76 x the limit 2/lambda_max = 0.377 mm, so the pressure rang up to 3.2 x the
Hertz peak and the pin wear became a grid-scale spike that re-meshing cut back (the reported pin
wear fell twice, by up to 9.9e-6 mm). So when the model offers its compliance
(``compliance_mm_per_mpa``) both explicit rules are capped by ``explicit_monotone_step_mm``;
``fixed_step_mm`` is not capped (the stability stress tests step beyond the limit on purpose).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from lifepredict.errors import InputError, require_positive

STRATEGIES = ("implicit", "explicit-delta", "explicit-eps")

SolveFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass
class WearOperator:
    """dh_b/ds = W_b p for each wearing body b, on the contact nodes.

    ``diag`` [mm^2/N per node] is the part that is local (pin surface points, ring surfaces:
    wear where the pressure acts); it can be treated implicitly. ``nonlocal_rate`` (optional)
    maps a pressure field to a wear-rate field that is not local, e.g. the disc of a
    pin-on-disc test, which integrates the pressure along its circular streamline (theory §5,
    eq. 4.10); it is integrated explicitly (its rate is smaller than the pin's by ~2a/(2 pi R_wt),
    so its explicit limit is far above the steps the pin needs).
    """

    name: str
    diag: np.ndarray | None = None
    nonlocal_rate: Callable[[np.ndarray], np.ndarray] | None = None

    def rate(self, p: np.ndarray) -> np.ndarray:
        out = np.zeros_like(p)
        if self.diag is not None:
            out += self.diag * p
        if self.nonlocal_rate is not None:
            out += self.nonlocal_rate(p)
        return out

    @property
    def max_local_kd(self) -> float:
        return float(np.max(self.diag)) if self.diag is not None and self.diag.size else 0.0


@dataclass
class StepControl:
    """How the next sliding increment is chosen (see module docstring)."""

    strategy: str = "implicit"
    tolerance: float = 0.01        # implicit: relative local error of a wear increment
    delta: float = 0.5             # explicit-delta: fraction of the surface element height
    eps: float = 0.15              # explicit-eps: eq. 4.14, the seed's value
    fixed_step_mm: float | None = None   # force a constant step (stability stress tests)
    max_growth: float = 2.0
    min_shrink: float = 0.2
    min_step_mm: float = 0.0       # floor for explicit-eps (eq. 4.14 -> 0 on a flat contact)

    def __post_init__(self):
        if self.strategy not in STRATEGIES:
            raise InputError(f"stepping must be one of {', '.join(STRATEGIES)}, got {self.strategy!r}")
        require_positive("tolerance", self.tolerance)
        require_positive("delta", self.delta)
        require_positive("eps", self.eps)
        if self.fixed_step_mm is not None:
            require_positive("fixed step", self.fixed_step_mm, "mm")


@dataclass
class StepResult:
    ds_mm: float
    pressure_mpa: np.ndarray
    increments_mm: dict[str, np.ndarray]
    solves: int
    rejected: int
    next_ds_mm: float | None = None
    error_estimate: float = field(default=float("nan"))


def implicit_step(solve: SolveFn, ops: list[WearOperator], offset_mm: np.ndarray, p_old: np.ndarray,
                  ds_mm: float, tolerance: float, *, accumulated_mm: np.ndarray | float = 0.0,
                  adapt: bool = True, max_growth: float = 2.0,
                  min_shrink: float = 0.2, max_rejects: int = 30) -> StepResult:
    """Backward Euler on the local wear, forward Euler on non-local (streamline) wear.

    One contact solve per attempt: the local increment ds*diag*p_new enters as extra compliance.
    With ``adapt`` the step is retried smaller until the error estimate meets ``tolerance``.
    """
    diag = sum((op.diag for op in ops if op.diag is not None), np.zeros_like(offset_mm))
    nonlocal_old = [op.nonlocal_rate(p_old) if op.nonlocal_rate is not None else None for op in ops]
    nonlocal_sum = sum((r for r in nonlocal_old if r is not None), np.zeros_like(offset_mm))
    solves = rejected = 0
    while True:
        p_new = np.maximum(solve(offset_mm + ds_mm * nonlocal_sum, ds_mm * diag), 0.0)
        solves += 1
        rate_new = diag * p_new
        rate_old = diag * p_old
        # Local error of the step against the accumulated wear depth (the quantity of
        # interest); at the first step this is the increment itself.
        scale = float(np.max(np.abs(accumulated_mm + ds_mm * rate_new)))
        err = 0.5 * ds_mm * float(np.max(np.abs(rate_new - rate_old))) / scale if scale > 0 else 0.0
        if not adapt or err <= tolerance or rejected >= max_rejects:
            break
        rejected += 1
        ds_mm *= max(min_shrink, 0.9 * (tolerance / err) ** 0.5)
    incs = {}
    for op, nl in zip(ops, nonlocal_old):
        inc = np.zeros_like(offset_mm)
        if op.diag is not None:
            inc += ds_mm * op.diag * p_new
        if nl is not None:
            inc += ds_mm * nl
        incs[op.name] = inc
    nxt = None
    if adapt:
        # err ~ ds^2 (local error of a first-order method): optimal step ~ sqrt(tol/err).
        factor = max_growth if err <= 0 else min(max_growth, max(min_shrink, 0.9 * (tolerance / err) ** 0.5))
        nxt = ds_mm * factor
    return StepResult(ds_mm, p_new, incs, solves, rejected, nxt, err)


def explicit_step(solve: SolveFn, ops: list[WearOperator], offset_mm: np.ndarray, p_old: np.ndarray,
                  ds_mm: float) -> StepResult:
    """Forward Euler (eq. 3.5 / 4.10): wear from the OLD pressure, then one contact solve."""
    incs = {op.name: ds_mm * op.rate(p_old) for op in ops}
    total = sum(incs.values(), np.zeros_like(offset_mm))
    p_new = np.maximum(solve(offset_mm + total, np.zeros_like(offset_mm)), 0.0)
    return StepResult(ds_mm, p_new, incs, 1, 0)


def explicit_delta_step_mm(ops: list[WearOperator], p: np.ndarray, element_height_mm: np.ndarray,
                           delta: float) -> float:
    """Seed strategy 1: the increment after which the largest nodal wear reaches delta*element height."""
    rates = [op.rate(p) for op in ops]
    # The node that first reaches its allowance limits the step, per body.
    ratios = [r / (delta * element_height_mm) for r in rates]
    worst = max(float(np.max(x)) for x in ratios)
    return np.inf if worst <= 0 else 1.0 / worst


def explicit_eps_step_mm(ops: list[WearOperator], p: np.ndarray, profile_mm: np.ndarray,
                         radial_mm: np.ndarray, eps: float) -> float:
    """Seed strategy 2, eq. 4.14: ds = eps * dh_max / (kD * p_centre).

    dh_max: unloaded profile height (initial gap + wear) at the contact-edge node minus that at
    the centre node; p_centre: pressure at the node nearest the contact centre; kD: the largest
    local wear coefficient of the wearing bodies.
    """
    in_contact = p > 0
    if not np.any(in_contact):
        return np.inf
    centre = int(np.argmin(np.where(in_contact, radial_mm, np.inf)))
    edge = int(np.argmax(np.where(in_contact, radial_mm, -np.inf)))
    dh_max = float(profile_mm[edge] - profile_mm[centre])
    kd = max(op.max_local_kd for op in ops)
    if kd <= 0 or p[centre] <= 0:
        return np.inf
    return eps * max(dh_max, 0.0) / (kd * float(p[centre]))


def explicit_monotone_step_mm(compliance_mm_per_mpa: np.ndarray, rate_mm2_per_n: np.ndarray) -> float:
    """The largest forward-Euler step whose every mode decays without changing sign: 1/lambda_max.

    Linearised on a fixed active set a, a wear offset dh changes the pressure by
    dp = -P C_aa^-1 dh (C: pressure compliance, dg = C dp; P: the projection that keeps the load),
    so the local wear rate W p has the Jacobian -J, J = W P C_aa^-1, and forward Euler multiplies
    each of its modes by 1 - ds lambda_i. ds = 1/lambda_max keeps every factor in [0, 1): the
    pressure relaxes monotonically, as backward Euler's 1/(1 + ds lambda) does, instead of the
    sign-flipping grid-scale ripple that 1/lambda_max < ds < 2/lambda_max still allows.

    lambda_max is taken over ALL candidates, which bounds every active set's: C = M A (M the
    symmetric nodal-force compliance, A the nodal areas) makes W C^-1 similar to the symmetric
    S^-1, S = (W/A)^-1/2 M (W/A)^-1/2, and by Cauchy interlacing a principal submatrix of S has
    a smaller lambda_min; P only lowers the spectrum further (P C^-1 <= C^-1). So one eigenvalue
    problem per mesh serves every step. For a non-symmetric C (friction, 3D) the step is the
    half-limit Re(lambda)/|lambda|^2 of the least stable eigenvalue, over the candidates (not a
    proven bound there: interlacing needs symmetry). Nodes of zero rate do not wear and are left out.
    """
    c = np.asarray(compliance_mm_per_mpa, dtype=float)
    w = np.asarray(rate_mm2_per_n, dtype=float)
    keep = np.flatnonzero(w > 0)
    if keep.size == 0:
        return np.inf
    jac = w[keep, None] * np.linalg.inv(c[np.ix_(keep, keep)])
    lam = np.linalg.eigvals(jac)
    lam = lam[lam.real > 0]
    if lam.size == 0:
        return np.inf
    return float(np.min(lam.real / np.abs(lam) ** 2))


def explicit_stability_limit_mm(stiffness_eig_max_mpa_per_mm: float, kd_max: float) -> float:
    """Largest stable explicit Euler step: ds < 2/(kD*lambda_max(K)) (module docstring)."""
    return 2.0 / (kd_max * stiffness_eig_max_mpa_per_mm)
