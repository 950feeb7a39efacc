"""The sparse Cholesky condensation (CHOLMOD) gives the SuperLU one's results (issue 10).

Same ordering (nested dissection, candidates last), same Schur-complement algebra, another
factorisation: K = L L^T instead of L U. Only round-off separates them, so the stated tolerance
is 1e-9 relative on every condensed quantity and on the contact solution (measured 1e-15..1e-14
on these meshes and 5e-15 at mesh 0.1, benchmarks/bench_fe_scaling.py). The reference is the
SuperLU path, which the Hertz tests validate (tests/test_fem_hertz.py).
"""
import numpy as np
import pytest
import scipy.sparse as sp

from lifepredict.physics.materials import get_material

import fem.ordering as ordering
from fem.ordering import SchurFactor, cholmod_available
from fem.scenes import build_pin_on_disc_3d, build_sphere_axi

pytestmark = pytest.mark.skipif(not cholmod_available(), reason="scikit-sparse (CHOLMOD) not installed")
SI = get_material("si3n4")


def _relmax(x, y):
    return float(np.max(np.abs(np.asarray(x) - np.asarray(y))) / np.max(np.abs(y)))


def _build(backend, builder, **kw):
    old = ordering.DEFAULT_BACKEND
    ordering.DEFAULT_BACKEND = backend
    try:
        return builder(cache=None, **kw).model
    finally:
        ordering.DEFAULT_BACKEND = old


@pytest.mark.parametrize("builder,kw", [
    (build_pin_on_disc_3d, dict(load_n=0.2, radius_mm=0.794, pin=get_material("ptfe"), disc=SI, mesh_size=0.4)),
    (build_sphere_axi, dict(load_n=0.2, radius_mm=0.794, pin=SI, disc=SI, mesh_size=0.2)),
])
def test_cholmod_condensation_equals_superlu(builder, kw):
    chol, lu = _build("cholmod", builder, **kw), _build("superlu", builder, **kw)
    assert chol.pin.lu.backend_ == "cholmod" and lu.pin.lu.backend_ == "superlu"
    for which in ("pin", "disc"):
        a, b = getattr(chol, which), getattr(lu, which)
        fields = ("c_nn", "far_n") + (("c_nt", "far_t") if b.c_nt is not None else ())
        for f in fields:
            assert _relmax(getattr(a, f), getattr(b, f)) < 1e-9, (which, f)
    mu = 0.5 if lu.friction_supported else 0.0   # PTFE on Si3N4: friction couples (Dundurs beta != 0)
    rc, rl = chol.solve(kw["load_n"], friction=mu), lu.solve(kw["load_n"], friction=mu)
    assert rc.max_pressure_mpa == pytest.approx(rl.max_pressure_mpa, rel=1e-9)
    assert rc.approach_mm == pytest.approx(rl.approach_mm, rel=1e-9)
    assert np.array_equal(rc.active, rl.active)
    assert _relmax(chol.displacement_field(rc, "disc"), lu.displacement_field(rl, "disc")) < 1e-9


def test_schur_block_is_the_condensed_stiffness():
    # Independent reference: the Schur complement K_cc - K_ci K_ii^-1 K_ic by dense algebra on a
    # small SPD matrix (a 2D Laplacian plus a shift), for both backends; solve() is K^-1 b.
    n1 = 12
    lap = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n1, n1))
    k = (sp.kron(lap, sp.eye(n1)) + sp.kron(sp.eye(n1), lap) + 0.1 * sp.eye(n1 * n1)).tocsr()
    last = np.array([5, 17, 40, 77, 100])
    interior = np.setdiff1d(np.arange(n1 * n1), last)
    dense = k.toarray()
    kii, kic, kcc = dense[np.ix_(interior, interior)], dense[np.ix_(interior, last)], dense[np.ix_(last, last)]
    ref = kcc - kic.T @ np.linalg.solve(kii, kic)
    b = np.random.default_rng(1).normal(size=n1 * n1)
    for backend in ("cholmod", "superlu"):
        f = SchurFactor(k, last, interior[::-1], backend=backend)
        assert f.backend_ == backend
        assert _relmax(f.schur, ref) < 1e-12          # dense reference: round-off of a 144-dof system
        assert _relmax(f.solve(b), np.linalg.solve(dense, b)) < 1e-12
