"""Fill-reducing ordering and Schur-complement condensation (CHOLMOD Cholesky, or SuperLU LU).

Condensing a body onto its contact candidates by one back-substitution per
candidate column costs ~40 ms per column for a 3D body (SuperLU's solve is not
BLAS-3 for many right-hand sides). Instead, the candidate dofs are ordered LAST
and SuperLU is run without pivoting (the stiffness is SPD), so the trailing
block of the factors is the Schur complement S = K_cc - K_ci K_ii^-1 K_ic: the
condensed stiffness comes out of the factorisation itself, and the compliance
is the dense inverse of the small S. The interior is ordered by geometric
nested dissection (separators from coordinate bisection of the element graph),
which gives ~30 % less fill than MMD on these 3D blocks and half the time.

Backend (issue 10): the stiffness is SPD, so a Cholesky K = L L^T on the same ordering gives the
same Schur block, S = L_cc L_cc^T, from half the factor storage (no U) and, with CHOLMOD's
supernodal BLAS-3 kernels, in a fifth of SuperLU's time on the 3D blocks (its LU grows as
n^1.93 and was 56-72 % of a 3D build; docs/performance.md, benchmarks/bench_fe_scaling.py).
CHOLMOD comes from scikit-sparse (SuiteSparse's C library and a BLAS from the system: .ci/run
installs them); without it SuperLU is used. Same algebra, other round-off: the condensed
compliances agree to ~1e-14 relative (tests/test_fem_speed_cholmod.py bounds it by 1e-9).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

BACKENDS = ("auto", "cholmod", "superlu")
# The backend used when none is given (benchmarks and tests switch it to compare the two).
DEFAULT_BACKEND = "auto"


def resolve_backend(backend: str | None = None) -> str:
    """The backend a ``SchurFactor(backend=...)`` would use: 'cholmod' or 'superlu'."""
    backend = DEFAULT_BACKEND if backend is None else backend
    if backend == "auto":
        return "cholmod" if cholmod_available() else "superlu"
    return backend


def cholmod_available() -> bool:
    """True if scikit-sparse's CHOLMOD can be imported."""
    try:
        import sksparse.cholmod  # noqa: F401
    except ImportError:
        return False
    return True


def node_adjacency(element_nodes: np.ndarray, n_nodes: int) -> sp.csr_matrix:
    """Boolean node graph: nodes sharing an element. element_nodes: (nloc, nelems)."""
    nloc, nel = element_nodes.shape
    rows = np.repeat(element_nodes, nloc, axis=0).ravel()
    cols = np.tile(element_nodes, (nloc, 1)).ravel()
    return sp.csr_matrix((np.ones(rows.size, dtype=bool), (rows, cols)), shape=(n_nodes, n_nodes))


def nested_dissection(coords: np.ndarray, adjacency: sp.csr_matrix, nodes: np.ndarray | None = None,
                      leaf: int = 48) -> np.ndarray:
    """Order ``nodes`` (default all) so that separators come after the parts they separate.

    Split at the median coordinate of the axis whose cut gives the smallest separator: the set of left-side
    nodes with a neighbour on the right side (one-sided vertex separator of the edge cut).
    """
    n = coords.shape[1]
    nodes = np.arange(n) if nodes is None else np.asarray(nodes)
    adj = adjacency.tocsr()
    indptr, indices = adj.indptr, adj.indices

    def touching(rows, mask):
        """Per row: does any neighbour have ``mask`` set (numpy gather; scipy row slicing was 0.5 ms/call)."""
        start, count = indptr[rows], indptr[rows + 1] - indptr[rows]
        offsets = np.concatenate([[0], np.cumsum(count)[:-1]])
        gather = np.repeat(start - offsets, count) + np.arange(count.sum())
        return np.add.reduceat(mask[indices[gather]], offsets) > 0

    out: list[np.ndarray] = []
    side = np.zeros(n, dtype=np.int8)
    stack = [(nodes, False)]
    # explicit stack (post-order: left, right, separator) to avoid deep recursion
    while stack:
        sel, emit = stack.pop()
        if emit:
            out.append(sel)
            continue
        if sel.size <= leaf:
            out.append(sel)
            continue
        c = coords[:, sel]
        # try a median cut on every axis and keep the smallest separator: on graded tensor grids the
        # longest extent in mm is often the axis with the MOST nodes per cut line (3x the fill in 2D)
        best = None
        for ax in range(c.shape[0]):
            med = np.median(c[ax])
            left_mask = c[ax] <= med
            if left_mask.all() or not left_mask.any():
                continue
            side[sel] = 2
            side[sel[~left_mask]] = 1  # right
            left = sel[left_mask]
            touches = touching(left, side == 1)
            side[sel] = 0
            n_sep = int(np.count_nonzero(touches))
            if best is None or n_sep < best[0]:
                best = (n_sep, left_mask, left, touches)
        if best is None:
            out.append(sel)
            continue
        _, left_mask, left, touches = best
        sep = left[touches]
        part_l = left[~touches]
        part_r = sel[~left_mask]
        stack.append((sep, True))
        stack.append((part_r, False))
        stack.append((part_l, False))
    return np.concatenate(out) if out else nodes


class SchurFactor:
    """Factorisation of an SPD matrix with a chosen set of dofs eliminated last.

    ``schur``: dense Schur complement on those dofs (the condensed stiffness); ``solve(b)``: K^-1 b.
    ``backend``: 'cholmod' (sparse Cholesky, scikit-sparse), 'superlu' (LU without pivoting) or
    'auto' (CHOLMOD if installed); None: ``DEFAULT_BACKEND``. ``backend_`` says which ran.
    """

    def __init__(self, matrix: sp.spmatrix, last: np.ndarray, interior_order: np.ndarray,
                 backend: str | None = None):
        backend = DEFAULT_BACKEND if backend is None else backend
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
        n = matrix.shape[0]
        last = np.asarray(last)
        perm = np.concatenate([interior_order, last])
        if perm.size != n or np.unique(perm).size != n:
            raise ValueError("ordering is not a permutation of the matrix dofs")
        self.perm = perm
        self.n = n
        kp = matrix.tocsr()[perm][:, perm].tocsc()
        lo = n - last.size
        if resolve_backend(backend) == "cholmod":
            self.backend_ = "cholmod"
            self.schur = self._cholmod(kp, lo)
        else:
            self.backend_ = "superlu"
            self.schur = self._superlu(kp, lo)

    def _cholmod(self, kp, lo) -> np.ndarray:
        from sksparse.cholmod import cholesky

        # Our ordering is the fill-reducing one ("natural" for CHOLMOD): the candidates stay last.
        self.chol = cholesky(kp, ordering_method="natural", mode="supernodal")
        if np.any(self.chol.P() != np.arange(self.n)):
            raise RuntimeError("CHOLMOD permuted the matrix; the Schur block would be wrong")
        l_factor = self.chol.L()          # sparse copy of the supernodal factor: read the corner, drop it
        l_cc = l_factor[lo:, lo:].toarray()
        del l_factor
        return l_cc @ l_cc.T

    def _superlu(self, kp, lo) -> np.ndarray:
        from scipy.sparse.linalg import splu

        n = self.n
        self.lu = splu(kp, permc_spec="NATURAL", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})
        if np.any(self.lu.perm_r != np.arange(n)) or np.any(self.lu.perm_c != np.arange(n)):
            raise RuntimeError("SuperLU pivoted on an SPD matrix; the Schur block would be wrong")
        l_cc = self.lu.L[lo:, lo:].toarray()
        u_cc = self.lu.U[lo:, lo:].toarray()
        return l_cc @ u_cc

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        rhs = np.asarray(rhs)
        x = np.empty_like(rhs, dtype=float)
        b = np.ascontiguousarray(rhs[self.perm], dtype=float)
        x[self.perm] = self.chol(b) if self.backend_ == "cholmod" else self.lu.solve(b)
        return x
