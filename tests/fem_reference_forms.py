"""scikit-fem's own forms for the stiffness matrices of fem.elasticity: the references its vectorised
assembly is tested against (tests/test_fem_core.py, tests/test_fem_speed_hertz_cache.py). Moved
here from fem/elasticity.py, which used them for nothing else."""
import numpy as np

from fem.elasticity import Stiffness, lame_mpa


def axisymmetric_form(lam: float, mu: float):
    from skfem import BilinearForm

    @BilinearForm
    def form(u, v, w):
        r = w.x[0]
        # strain components (rr, zz, tt, rz engineering) of trial and test fields
        eu = (u.grad[0][0], u.grad[1][1], u[0] / r, u.grad[0][1] + u.grad[1][0])
        ev = (v.grad[0][0], v.grad[1][1], v[0] / r, v.grad[0][1] + v.grad[1][0])
        tr_u = eu[0] + eu[1] + eu[2]
        tr_v = ev[0] + ev[1] + ev[2]
        energy = lam * tr_u * tr_v + 2.0 * mu * (eu[0] * ev[0] + eu[1] * ev[1] + eu[2] * ev[2]) \
            + mu * eu[3] * ev[3]
        return 2.0 * np.pi * r * energy

    return form


def skfem_stiffness(stiff: Stiffness):
    """The same matrix through scikit-fem's own ``linear_elasticity`` form."""
    from skfem import asm
    from skfem.models.elasticity import linear_elasticity

    return asm(linear_elasticity(*lame_mpa(stiff.material)), stiff.basis).tocsr()


def skfem_axisymmetric_stiffness(stiff: Stiffness):
    """The axisymmetric matrix through a scikit-fem BilinearForm (the one the patch test of tests/test_fem_core.py backs)."""
    from skfem import asm

    return asm(axisymmetric_form(*lame_mpa(stiff.material)), stiff.basis).tocsr()
