"""Disk store of the condensation cache (issue 10, FE Hertz speed): a process that builds a mesh an
earlier process condensed reads the stored compliance instead of assembling and factorising.

References: a model of the same mesh built with no cache at all (``cache=None``, both bodies
assembled and factorised) and the model whose condensation was written. The stored arrays are read
back bit for bit, so a read of the same mesh and modulus gives the same numbers (1e-12 relative is
far above the ulp level and far below any physics); a read for a scaled mesh (other load) or another
modulus is exact algebra (K = lambda^k E/E0 K0, far field ~ 1/(lambda E)), so only round-off separates
it from a fresh factorisation: the issue's 1e-9 relative (measured 1e-14..1e-15).
"""
import contextlib
import logging

import numpy as np
import pytest

from lifepredict.physics.materials import Material, get_material

from fem import condensation_cache as contact_cache
from fem.contact import CondensationCache, tributary_areas
from fem.elasticity import assemble_stiffness
from fem.scenes import build_cylinder_2d, build_sphere_axi

SI = get_material("si3n4")
KW = dict(mesh_size=0.2, domain=8.0, growth=2.0)   # coarse: the algebra, not the accuracy, is tested


def _relmax(x, y):
    x, y = np.asarray(x, float), np.asarray(y, float)
    return float(np.max(np.abs(x - y)) / max(np.max(np.abs(y)), 1e-300))


def _same_model(a, b, tol):
    for body in ("pin", "disc"):
        for f in ("c_nn", "far_n", "area_mm2"):
            assert _relmax(getattr(getattr(a, body), f), getattr(getattr(b, body), f)) < tol, (body, f)
    ra, rb = a.solve(a._load), b.solve(b._load)
    assert ra.max_pressure_mpa == pytest.approx(rb.max_pressure_mpa, rel=tol)
    assert ra.contact_radius_mm == pytest.approx(rb.contact_radius_mm, rel=tol)
    assert ra.approach_mm == pytest.approx(rb.approach_mm, rel=tol)
    assert _relmax(ra.nodal_force_n, rb.nodal_force_n) < tol
    return ra, rb


@contextlib.contextmanager
def _warnings(caplog):
    """Capture the package's warnings even after the CLI configured its logger (propagate off)."""
    log = logging.getLogger("lifepredict")
    level, propagate = log.level, log.propagate
    log.addHandler(caplog.handler)
    log.setLevel(logging.WARNING)
    log.propagate = False          # each record once, through the handler added here
    try:
        yield
    finally:
        log.removeHandler(caplog.handler)
        log.setLevel(level)
        log.propagate = propagate


def _build(load, cache, material=SI):
    m = build_sphere_axi(load, 0.794, material, material, cache=cache, **KW).model
    m._load = load
    return m


def test_disk_read_gives_the_same_numbers(tmp_path):
    writer = CondensationCache(directory=tmp_path)
    written = _build(0.2, writer)
    assert writer.misses == 1 and len(list(tmp_path.glob("*.npz"))) == 2   # pin factorised, disc mirrored
    reader = CondensationCache(directory=tmp_path)                       # a new process: empty memory
    read = _build(0.2, reader)
    assert reader.disk_hits == 2 and reader.misses == 0 and read.factorised == []
    _same_model(read, written, 1e-12)
    _same_model(read, _build(0.2, None), 1e-9)    # the no-cache model (disc factorised, not mirrored)


def test_disk_read_of_a_scaled_mesh_and_another_modulus_equals_a_fresh_build(tmp_path):
    # Load x 1.9: Hertz radius x 1.9^(1/3), every mesh length scaled by it; the modulus x 1.7 at the
    # same Poisson ratio: the stored E = 310 GPa bodies serve, scaled, for both.
    _build(0.2, CondensationCache(directory=tmp_path))
    stiff = Material("si3n4 x1.7", 1.7 * SI.e_mpa, SI.nu)
    for load, mat in ((0.38, SI), (0.2, stiff), (0.38, stiff)):
        reader = CondensationCache(directory=tmp_path)
        read = _build(load, reader, mat)
        assert reader.disk_hits == 2 and reader.misses == 0
        ra, rf = _same_model(read, _build(load, None, mat), 1e-9)
        # the stored factor is not kept: the displacement field factorises on demand (LazyFactor)
        fresh = _build(load, None, mat)
        rf = fresh.solve(load)
        for body in ("pin", "disc"):
            assert _relmax(read.displacement_field(ra, body), fresh.displacement_field(rf, body)) < 1e-9
            assert _relmax(read.reaction_force_n(ra, body), fresh.reaction_force_n(rf, body)) < 1e-9


def test_disk_store_is_not_used_for_another_poisson_ratio_or_mesh(tmp_path):
    _build(0.2, CondensationCache(directory=tmp_path))
    other_nu = CondensationCache(directory=tmp_path)
    _build(0.2, other_nu, Material("nu 0.3", SI.e_mpa, 0.3))
    assert other_nu.disk_hits == 0 and other_nu.misses == 1
    other_mesh = CondensationCache(directory=tmp_path)
    build_sphere_axi(0.2, 0.794, SI, SI, cache=other_mesh, mesh_size=0.2, domain=8.0, growth=1.8)
    assert other_mesh.disk_hits == 0 and other_mesh.misses == 1


@pytest.mark.parametrize("damage", ["garbage", "truncated", "version"])
def test_a_corrupt_or_stale_entry_is_recomputed_with_a_warning(tmp_path, caplog, monkeypatch, damage):
    reference = _build(0.2, CondensationCache(directory=tmp_path))
    entries = sorted(tmp_path.glob("*.npz"))
    if damage == "garbage":
        for p in entries:
            p.write_bytes(b"not a numpy archive")
    elif damage == "truncated":
        for p in entries:
            p.write_bytes(p.read_bytes()[:200])
    else:   # written by other sources: the stored version no longer matches this code's
        digest = contact_cache.code_version()
        monkeypatch.setattr(contact_cache, "_code_version", ["0" * len(digest)])
        for p in entries:   # rewrite each entry under the same name with the foreign version
            with np.load(p) as z:
                data = {k: z[k] for k in z.files}
            data["version"] = np.array("0" * len(digest))
            with open(p, "wb") as fh:
                np.savez(fh, **data)
        monkeypatch.setattr(contact_cache, "_code_version", [digest])
    cache = CondensationCache(directory=tmp_path)
    with _warnings(caplog):
        recovered = _build(0.2, cache)
    assert cache.disk_hits == 0 and cache.misses == 1
    assert sum("condensing again" in r.getMessage() for r in caplog.records) == 2
    _same_model(recovered, reference, 1e-12)
    again = CondensationCache(directory=tmp_path)      # the entries were rewritten: read back now
    _same_model(_build(0.2, again), reference, 1e-12)
    assert again.disk_hits == 2


def test_unwritable_store_only_warns(tmp_path, caplog):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the store directory should be")
    cache = CondensationCache(directory=blocker / "store")
    with _warnings(caplog):
        model = _build(0.2, cache)
    assert any("could not write" in r.getMessage() for r in caplog.records)
    _same_model(model, _build(0.2, None), 1e-9)


def test_code_version_changes_with_the_sources(tmp_path, monkeypatch):
    # the digest covers the condensation sources: an edited file gives another version
    assert {"compliance.py", "condensation_cache.py", "contact.py", "factor.py"} <= set(contact_cache._CODE_FILES)
    base = contact_cache.code_version()
    monkeypatch.setattr(contact_cache, "_code_version", [])
    monkeypatch.setattr(contact_cache, "_CODE_FILES", contact_cache._CODE_FILES[:-1])
    assert contact_cache.code_version() != base


@pytest.mark.parametrize("builder,kind,exact", [
    (lambda: build_sphere_axi(0.2, 0.794, SI, SI, cache=None, **KW), "axisymmetric", lambda w: np.pi * w**2),
    (lambda: build_cylinder_2d(1.0, 0.794, SI, SI, mesh_size=0.2, domain=20.0), "plane-strain", lambda w: 2 * w)])
def test_flat_face_areas(builder, kind, exact):
    # Tributary areas of a flat face (projection route, no facet basis): against scikit-fem's facet
    # integral of N_i (x 2 pi r) and, summed over the whole face, the face area (pi R^2 / width).
    from skfem import FacetBasis, LinearForm, asm

    model = builder().model
    for body in (model.pin, model.disc):
        mesh = body.body.mesh
        st = assemble_stiffness(mesh, SI, kind)
        face = body.body.surface_nodes
        fast = tributary_areas(body.body, st, face)
        on = np.zeros(body.body.n_nodes, dtype=bool)
        on[face] = True
        facets = mesh.boundary_facets()
        keep = facets[np.all(on[mesh.facets[:, facets]], axis=0)]
        fb = FacetBasis(mesh, st.scalar_basis.elem, facets=keep, intorder=6)
        axi = kind == "axisymmetric"
        ref = asm(LinearForm(lambda v, w: 2 * np.pi * w.x[0] * v if axi else v), fb)[face]
        assert _relmax(fast, ref) < 1e-12
        x = mesh.doflocs[0, face]
        width = x.max() if axi else 0.5 * (x.max() - x.min())
        assert fast.sum() == pytest.approx(exact(width), rel=1e-12)


@pytest.mark.parametrize("kind", ["axisymmetric", "plane-strain"])
def test_affine_quad2_assembly_equals_scikit_fem(kind):
    # Flat blocks (affine Q2 elements): the stiffness is assembled from J^-T x reference gradients
    # without a scikit-fem basis; it equals scikit-fem's own forms on its isoparametric basis (to
    # round-off), and the element dofs are scikit-fem's numbering.
    from fem.elasticity import affine_quad2
    from fem_reference_forms import skfem_axisymmetric_stiffness, skfem_stiffness
    from fem.meshes import block_2d, graded_coordinates, sphere_profile, symmetric_coordinates

    zs = graded_coordinates(0.1, 0.1, 1.0, 1.5)
    xs = graded_coordinates(0.1, 0.2, 1.0, 1.5) if kind == "axisymmetric" else symmetric_coordinates(0.1, 0.2, 1.0, 1.5)
    for pin in (True, False):
        body = block_2d(xs, zs, pin=pin, axis_at_zero=kind == "axisymmetric")
        st = assemble_stiffness(body.mesh, SI, kind)
        assert st.scalar_basis_or_none is None                       # the affine route was taken
        ref = skfem_axisymmetric_stiffness(st) if kind == "axisymmetric" else skfem_stiffness(st)
        assert abs(st.matrix - ref).max() < 1e-12 * abs(ref).max()
        assert np.array_equal(st.element_dofs, st.scalar_basis.element_dofs)
    curved = block_2d(xs, zs, pin=True, profile=sphere_profile(3.0), axis_at_zero=kind == "axisymmetric")
    assert affine_quad2(curved.mesh, 4) is None                     # curved face: scikit-fem's basis


def test_every_factor_satisfies_the_one_protocol(tmp_path):
    # fem.factor.Factor: the sparse factor and its three views (scaled, mirrored, read from disk)
    import inspect

    from fem.factor import FACTOR_MEMBERS, Factor, LazyFactor, MappedFactor, ScaledFactor
    from fem.ordering import SchurFactor

    protocol = {m for m in dir(Factor) if not m.startswith("_")} | set(Factor.__annotations__)
    assert protocol == set(FACTOR_MEMBERS)
    cache = CondensationCache(directory=tmp_path)
    first = _build(0.2, cache)                              # factorised (SchurFactor) and mirrored
    scaled = _build(0.4, cache)                             # a scaled copy (pin)
    stored = _build(0.2, CondensationCache(directory=tmp_path))   # read from the disk store
    factors = [first.pin.lu, first.disc.lu, scaled.pin.lu, stored.disc.lu]
    assert [type(f) for f in factors] == [SchurFactor, MappedFactor, ScaledFactor, LazyFactor]
    for f in factors:
        for m in FACTOR_MEMBERS:
            assert inspect.getattr_static(f, m, None) is not None, (type(f).__name__, m)
        assert isinstance(f.n, int) and f.backend_ in ("cholmod", "superlu")
    assert stored.disc.lu.factor_ is None                   # the check did not factorise
