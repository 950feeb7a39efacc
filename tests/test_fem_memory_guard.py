"""An FE contact build is refused before it takes the machine: the 3D node count is known
exactly before the build (fem.scenes.pin_on_disc_3d_grid), so the memory estimate sees what the
'clamped' far field grades down to the contact size (a tiny load on a real pin: 10^5 nodes)."""
import contextlib
import io

import pytest

from fem import scenes
from lifepredict.cli import main
from lifepredict.physics.materials import get_material

SI = get_material("si3n4")
BASE = ["fe", "contact", "--scene", "pin-on-disc-3d", "--radius", "0.794", "--pin-material", "si3n4",
        "--disc-material", "si3n4"]


def test_grid_node_count_is_the_built_models():
    """The estimate's node count against the mesh the build makes (not a model of it: equal)."""
    sc = scenes.build_pin_on_disc_3d(0.2, 0.794, SI, SI, cache=None)
    assert scenes.pin_on_disc_3d_grid(0.2, 0.794, SI, SI).nodes == sc.model.n_nodes


@pytest.mark.parametrize("load", ["1e-3", "1e-9"])
def test_clamped_tiny_load_is_refused_before_the_build(load):
    # measured: 1 mN clamped built 55 125 nodes at 6.1 GB resident, above the default 4 GB limit
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main([*BASE, "--load", load, "--far-field", "clamped", "--json"])
    lines = err.getvalue().strip().splitlines()
    assert code == 2 and len(lines) == 1
    assert "--far-field clamped" in lines[0] and "GB of memory" in lines[0] and "--max-memory" in lines[0]


def test_clamped_node_count_grows_with_log_r_over_a():
    """Graded blocks ~R wide: each axis gains ~ln(10)/ln(1.5) = 5.7 layers per decade of a/R (a ~ F^(1/3),
    so a decade of a is three of load): the count grows, the half-space one does not."""
    n = [scenes.pin_on_disc_3d_grid(f, 0.794, SI, SI, far_field="clamped").nodes for f in (0.2, 2e-4, 2e-7)]
    assert n[0] < n[1] < n[2]
    assert {scenes.pin_on_disc_3d_grid(f, 0.794, SI, SI).nodes for f in (0.2, 2e-4, 2e-7)} == {10_440}
