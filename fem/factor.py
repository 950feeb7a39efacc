"""What a condensed body's factorisation is (``Factor``), and the views of one factorisation as another's.

Every factor a ``fem.compliance.BodyCompliance`` holds satisfies the one protocol ``Factor``:

* ``fem.ordering.SchurFactor``: the sparse factorisation itself (CHOLMOD Cholesky or SuperLU LU,
  with the contact candidates ordered last, so its trailing block is the condensed stiffness);
* ``ScaledFactor``: that of K seen as that of lambda^k K (a scaled copy of the mesh);
* ``MappedFactor``: that of K_src seen as that of its mirror image (the two flat blocks of a
  half-space pair);
* ``LazyFactor``: a body read from the disk store, whose sparse factorisation is made on first use.

None of them holds more than a reference to the factor it maps: no view refactorises.
"""
from __future__ import annotations

from typing import Callable, Protocol, runtime_checkable

import numpy as np

from fem.ordering import resolve_backend

#: the members every factor has (tests/test_fem_speed_hertz_cache.py checks each class against it)
FACTOR_MEMBERS = ("n", "backend_", "schur", "solve")


@runtime_checkable
class Factor(Protocol):
    """A factorisation of a body's free-free stiffness K (n x n) with the candidate dofs last.

    ``schur``: dense Schur complement on the candidate dofs (the condensed stiffness);
    ``solve(rhs)``: K^-1 rhs (rhs (n,) or (n, m)); ``backend_``: 'cholmod' or 'superlu'."""

    n: int
    backend_: str

    @property
    def schur(self) -> np.ndarray: ...

    def solve(self, rhs: np.ndarray) -> np.ndarray: ...


class ScaledFactor:
    """The factorisation of K seen as that of lambda^k K (a scaled copy of the mesh)."""

    def __init__(self, base: Factor, factor: float):
        self.base = base
        self.factor = float(factor)
        self.n = base.n
        self.backend_ = base.backend_

    @property
    def schur(self) -> np.ndarray:
        return self.factor * self.base.schur

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return self.base.solve(rhs) / self.factor


class MappedFactor:
    """The factorisation of K_src seen as that of K = s D P^T K_src P D: the free dofs of a mirrored
    copy map to the source's (``free_map``) with signs ``free_sign`` (D), stiffness factor s."""

    def __init__(self, base: Factor, free_map: np.ndarray, free_sign: np.ndarray, factor: float,
                 last_sign: np.ndarray):
        self.base, self.free_map, self.free_sign, self.factor = base, free_map, free_sign, float(factor)
        self.last_sign = last_sign
        self.n = int(free_map.size)
        self.backend_ = base.backend_

    @property
    def schur(self) -> np.ndarray:
        d = self.last_sign
        return self.factor * (d[:, None] * self.base.schur * d[None, :])

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        rhs = np.asarray(rhs, dtype=float)
        sign = self.free_sign if rhs.ndim == 1 else self.free_sign[:, None]
        b = np.zeros((self.base.n,) + rhs.shape[1:])
        b[self.free_map] = sign * rhs
        return sign * self.base.solve(b)[self.free_map] / self.factor


class LazyFactor:
    """The factor of a body read from the disk store (which holds its condensed blocks, not the
    factor): the sparse factorisation is made on first use (a displacement field, a mirrored copy's
    far field, the Schur block)."""

    def __init__(self, make: Callable[[], Factor], n: int):
        self._make, self.n = make, int(n)
        self.factor_: Factor | None = None
        self.backend_ = resolve_backend()

    def _factor(self) -> Factor:
        if self.factor_ is None:
            self.factor_ = self._make()
        return self.factor_

    @property
    def schur(self) -> np.ndarray:
        return self._factor().schur

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return self._factor().solve(rhs)
