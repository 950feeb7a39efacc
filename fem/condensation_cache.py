"""The condensation cache: one factorisation per distinct mesh (``fem.contact`` docstring).

Three layers, asked in this order by ``condense_body`` for each body of a contact model:

1. memory, least recently used first out: a body whose mesh is lambda x a stored one (same
   connectivity and ``shape_key``) is a scaled copy (``fem.compliance.scaled_body``);
2. the disk store (opt-in): an entry of lambda x the same mesh of any modulus
   (``fem.compliance.stored_body``);
3. the mirror: a body whose mesh is the mirror image of a stored one (the two flat blocks of a
   half-space pair, ``mirror_key``; ``fem.compliance.mirrored_body``);

else the body is factorised (``fem.compliance.condense``) and stored in memory and on disk.

Keys are exact: the inputs' values and a digest of their bytes (connectivity, candidates,
supports), never a rounded value. A disk entry's name is a digest of ``condensation_code_digest()`` (the
condensation sources and library versions), the key without the modulus and the node positions
relative to the mesh extent on a 1e-7 grid -- only the file name: the stored positions are compared
with the mesh's to ``rtol`` on reading, so a rounding that falls the other way costs a miss, never
a wrong body.

The setting: the process-wide ``CONDENSATION_CACHE`` keeps its disk store in the directory named
by the environment variable LIFEPREDICT_FE_CACHE (unset or empty: memory only), read once, here
(``disk_store_setting``); any other cache is given its directory explicitly.
"""
from __future__ import annotations

import hashlib
import os
import zipfile
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lifepredict.files import atomic_write
from lifepredict.progress import get_logger

from fem.compliance import BodyCompliance, BodyRequest, condense, mirrored_body, scaled_body, stored_body
from fem.ordering import resolve_backend

CACHE_ENV = "LIFEPREDICT_FE_CACHE"   # directory of the process-wide cache's disk store (unset: memory only)
_LOG = get_logger(__name__)


def _mirror_map(points: np.ndarray, src_points: np.ndarray, vert: int, rtol: float):
    """(lambda, perm) with points[:, i] = lambda * R src_points[:, perm[i]], R the reflection of the
    vertical axis, or None. Nodes are matched by their sorted rounded coordinates."""
    q = np.array(points, dtype=float, copy=True)
    q[vert] *= -1.0
    lam = float(np.linalg.norm(q) / np.linalg.norm(src_points))
    if not lam > 0:
        return None
    q /= lam
    scale = float(np.max(np.abs(src_points)))
    grid = 1e-6 * scale   # far below any node spacing, far above round-off

    def order(p):
        return np.lexsort(np.round(p / grid).astype(np.int64)[::-1])

    o_new, o_src = order(q), order(src_points)
    perm = np.empty(q.shape[1], dtype=np.int64)
    perm[o_new] = o_src
    if np.max(np.abs(q - src_points[:, perm])) > rtol * scale:
        return None
    return lam, perm


def _same_elements(t_new: np.ndarray, t_src: np.ndarray, perm: np.ndarray) -> bool:
    """Do the new elements, with their nodes mapped by ``perm``, make the source's element set?"""
    a = np.sort(perm[t_new], axis=0)
    b = np.sort(t_src, axis=0)
    return np.array_equal(a[:, np.lexsort(a[::-1])], b[:, np.lexsort(b[::-1])])


def _scale_of(points: np.ndarray, pts: np.ndarray, rtol: float) -> float | None:
    """lambda with points = lambda x pts to ``rtol`` of the mesh extent, else None."""
    lam = float(np.vdot(points, pts) / np.vdot(pts, pts))
    if lam > 0 and np.max(np.abs(points - lam * pts)) <= rtol * np.max(np.abs(points)):
        return lam
    return None


@dataclass
class CondensationCache:
    """Condensed bodies by mesh shape (least recently used first out): one factorisation per distinct
    mesh. ``find`` returns (condensed body, lambda) for a mesh that is lambda x a stored one: same
    connectivity and key (kind, material, supports, candidates, ...), nodes lambda x the stored
    ones to ``rtol`` of the mesh extent (generated meshes: a few ulps); ``find_mirror`` one whose
    mesh is the mirror image of a stored one (the two flat blocks of a half-space pair)."""

    max_bodies: int = 4
    rtol: float = 1e-11
    directory: str | Path | None = None   # on-disk store (module docstring); None: memory only
    _items: OrderedDict = field(default_factory=OrderedDict, repr=False)
    hits: int = 0      # bodies condensed from a stored one (scaled or mirrored)
    misses: int = 0    # bodies factorised (and stored)
    disk_hits: int = 0  # bodies read from the disk store

    def find(self, key, points: np.ndarray):
        for k, (pts, entry) in self._items.items():
            if k[0] != key or pts.shape != points.shape:
                continue
            lam = _scale_of(points, pts, self.rtol)
            if lam is not None:
                self._items.move_to_end(k)
                return entry, lam
        return None

    def find_mirror(self, mirror_key, body, vert: int):
        """(condensed body, lambda, perm) of a stored mesh whose mirror image (vertical axis
        reflected), scaled by lambda and renumbered by perm, is ``body``'s mesh; else None."""
        for k, (pts, entry) in self._items.items():
            if k[2] != mirror_key or pts.shape != body.mesh.doflocs.shape:
                continue
            found = _mirror_map(body.mesh.doflocs, pts, vert, self.rtol)
            if found is not None and _same_elements(body.mesh.t, entry.body.mesh.t, found[1]):
                self._items.move_to_end(k)
                return entry, found[0], found[1]
        return None

    def store(self, key, points: np.ndarray, entry: BodyCompliance, mirror_key=None) -> None:
        self._items[(key, id(entry), mirror_key)] = (np.array(points, copy=True), entry)
        while len(self._items) > self.max_bodies:
            self._items.popitem(last=False)

    def clear(self) -> None:
        self._items.clear()

    # -------------------------------------------------------------- disk store
    def _path(self, key, points: np.ndarray) -> Path:
        """Entry file of a body: its key without E and its node positions relative to the mesh extent,
        on a grid (a grid point that falls the other way for a scaled copy only costs a miss; the
        nodes are matched to ``rtol`` on reading)."""
        grid = np.round(points * (1e7 / max(float(np.max(np.abs(points))), 1e-300))).astype(np.int64)
        h = hashlib.sha1(f"{condensation_code_digest()} {key[:-1]!r} {points.shape}".encode())
        h.update(np.ascontiguousarray(grid).tobytes())
        return Path(self.directory) / f"{h.hexdigest()}.npz"

    def load(self, key, points: np.ndarray):
        """(stored arrays, lambda) of a body whose mesh is lambda x a stored one (any modulus), else
        None. An unreadable, foreign or mismatched entry is logged and treated as missing: the body
        is condensed again and the entry overwritten."""
        if self.directory is None:
            return None
        path = self._path(key, points)
        try:
            with np.load(path, allow_pickle=False) as z:
                data = {k: z[k] for k in z.files}
            if str(data["version"]) != condensation_code_digest():
                raise ValueError("written by another code version")
            pts = data["points"]
            if pts.shape != points.shape:
                raise ValueError(f"mesh shape {pts.shape}, expected {points.shape}")
            lam = _scale_of(points, pts, self.rtol)
            if lam is None:
                raise ValueError("node positions do not match")
            if not float(data["e_mpa"]) > 0:
                raise ValueError("no modulus")
        except FileNotFoundError:
            return None
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            _LOG.warning("FE condensation cache: ignoring entry %s (%s); condensing again", path.name, exc)
            return None
        return data, lam

    def save(self, key, points: np.ndarray, entry: BodyCompliance) -> None:
        """Write a condensed body (arrays only, no factor) to the disk store, atomically; a store
        that cannot be written is logged, never an error of the solve."""
        if self.directory is None:
            return
        arrays = {"version": np.array(condensation_code_digest()), "points": np.asarray(points, dtype=float),
                  "e_mpa": np.array(float(entry.material.e_mpa)), "candidate_nodes": entry.candidate_nodes,
                  "c_nn": entry.c_nn, "c_nt": np.zeros((0, 0)) if entry.c_nt is None else entry.c_nt,
                  "far_n": entry.far_n, "far_t": entry.far_t, "area": entry.area_mm2}
        path = self._path(key, points)

        def write(tmp: Path) -> None:
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)

        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write(path, write)
        except OSError as exc:
            _LOG.warning("FE condensation cache: could not write %s (%s)", path, exc)


# the sources a condensation depends on (fem/); the contact model's candidates and supports too
_CODE_FILES = ("compliance.py", "condensation_cache.py", "contact.py", "elasticity.py", "factor.py",
               "halfspace.py", "meshes.py", "ordering.py")
_code_version: list = []


def condensation_code_digest() -> str:
    """Digest of what a stored condensation depends on: the sources of the condensation path
    (``_CODE_FILES``) and the versions of lifepredict, numpy, scipy, scikit-fem and scikit-sparse.
    Editing any of those files invalidates every disk entry."""
    if not _code_version:
        import scipy
        import skfem

        import lifepredict

        h = hashlib.sha1()
        for lib in (lifepredict, np, scipy, skfem):
            h.update(f"{lib.__name__} {getattr(lib, '__version__', '?')};".encode())
        try:
            import sksparse
            h.update(f"sksparse {getattr(sksparse, '__version__', '?')};".encode())
        except ImportError:
            pass
        here = Path(__file__).resolve().parent
        for name in _CODE_FILES:
            h.update((here / name).read_bytes())
        _code_version.append(h.hexdigest()[:24])
    return _code_version[0]


#: the older name (tests and fem.contact's exports)
code_version = condensation_code_digest


def disk_store_setting(environ=None) -> str | None:
    """The process-wide cache's disk-store directory: LIFEPREDICT_FE_CACHE (unset or empty: None,
    memory only). The one place the variable is read."""
    return (os.environ if environ is None else environ).get(CACHE_ENV) or None


# Process-wide: a wear run's re-meshes and a family of runs (other loads: scaled meshes) share it;
# with LIFEPREDICT_FE_CACHE=DIR also across processes (the disk store).
CONDENSATION_CACHE = CondensationCache(directory=disk_store_setting())


def _digest(*arrays) -> str:
    h = hashlib.sha1()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def mirror_key(req: BodyRequest) -> tuple:
    """What must be equal for a body to be condensed as the mirror image of a stored one (the
    node-by-node match is checked on lookup)."""
    mesh, mat = req.body.mesh, req.material
    return (req.kind, req.far_field, type(mesh).__name__, mat.e_mpa, mat.nu, req.intorder, req.vert,
            bool(req.with_tangential), resolve_backend(), mesh.doflocs.shape, mesh.t.shape)


def shape_key(req: BodyRequest) -> tuple:
    """What must be equal (besides the scaled node positions) for a condensed body to be reused."""
    mesh, mat = req.body.mesh, req.material
    # E last: the disk store keys on the rest (a body's compliance is exactly 1/E times its E = 1 one)
    return (req.name, req.kind, req.far_field, type(mesh).__name__, mat.nu, req.intorder, req.vert,
            bool(req.with_tangential), req.body.is_pin, resolve_backend(),
            _digest(mesh.t, np.sort(req.candidates), req.fixed, req.rigid), mat.e_mpa)


def condense_body(req: BodyRequest, cache: CondensationCache | None) -> tuple[BodyCompliance, str]:
    """(condensed body, how): 'scaled', 'disk' or 'mirrored' from the cache, else 'factorised'
    (and stored). ``cache`` None: always factorise."""
    if cache is None:
        return condense(req), "factorised"
    key, points = shape_key(req), req.points
    hit = cache.find(key, points)
    scaled = scaled_body(hit[0], hit[1], req) if hit else None
    if scaled is not None:
        cache.hits += 1
        return scaled, "scaled"
    mkey = mirror_key(req)
    stored = cache.load(key, points)
    restored = stored_body(stored[0], stored[1], req) if stored is not None else None
    if restored is not None:
        cache.disk_hits += 1
        cache.store(key, points, restored, mkey)
        return restored, "disk"
    mirror = cache.find_mirror(mkey, req.body, req.vert)
    mirrored = mirrored_body(mirror[0], mirror[1], mirror[2], req) if mirror is not None else None
    if mirrored is not None:
        cache.hits += 1
        cache.save(key, points, mirrored)
        return mirrored, "mirrored"
    condensed = condense(req)
    cache.misses += 1
    cache.store(key, points, condensed, mkey)
    cache.save(key, points, condensed)
    return condensed, "factorised"
