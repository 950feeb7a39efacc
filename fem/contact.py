"""Frictional deformable-deformable contact on condensed compliance (theory §2, 5).

Model (small strain, infinitesimal sliding, node-to-node on coincident surface
grids): candidate node i of the pin faces node i of the disc. With nodal contact
force f_i >= 0 (pin pushed up, disc pushed down) and, in gross sliding, Coulomb
friction mu*f_i opposing the sliding of the pin (pin slides in +x: -mu*f_i on
the pin, +mu*f_i on the disc; eq. 2.4 with |q| = mu*p), the gap is

    g = b - delta + M f,   M = sum_bodies (C_nn + s_t mu C_nt) + diag(extra)

where C_nn / C_nt are each body's normal displacement (into the body) at the
candidates from unit normal / unit +x tangential nodal forces, s_t = -1 (pin) /
+1 (disc), b the initial gap plus any offset (wear) and the far-field response,
and delta the rigid approach of the pin, a Lagrange multiplier for the load
sum(f) = F. Signorini (eqs. 2.1-2.3): f >= 0, g >= 0, f.g = 0. This small
dense (non-symmetric when mu != 0) LCP is solved exactly by a primal-dual
active-set (semi-smooth Newton) method, no penalty.

C is built once per mesh: one sparse LU per body with the candidate dofs
ordered last, whose trailing block is the condensed (Schur) stiffness; its
dense inverse is C (fem/ordering.py: this replaced one back-substitution per
candidate column, which dominated the 3D cost). Re-solving with another load, gap offset, extra compliance or
friction coefficient costs only the dense LCP (milliseconds), which is what the
wear processor needs.

The parts (one job each): ``fem.compliance`` (a body condensed: ``BodyCompliance`` and the ways to
make one), ``fem.factor`` (the ``Factor`` protocol of their factorisations), ``fem.condensation_cache``
(which way: memory, disk store, mirror, else factorise); this module pairs the candidates, sets the
supports and solves the contact.

One factorisation per distinct mesh (``CondensationCache``): a body whose mesh is a copy of an
already condensed one scaled by lambda (same connectivity, nodes lambda x the old ones, same
material, supports and candidates) is condensed by scaling, not refactorised. Linear elasticity
has no length scale: K(lambda) = lambda^k K (k = 1 for 3D and axisymmetric, 0 for plane strain),
so C(lambda) = C / lambda^k; the half-space (Boussinesq/Cerruti) boundary values are homogeneous of
degree -1 in the distance, so the far-field response scales as 1 / lambda whatever k; the
tributary areas scale as lambda^(k+1). The wear processor's re-meshes of a growing contact are such
copies (fem.wear_scenes sizes the blocks with the refined zone).

Disk store (opt-in: ``CondensationCache(directory=...)``, for the process-wide cache the environment
variable LIFEPREDICT_FE_CACHE=DIR): every body condensed here (factorised or mirrored) is also
written as one .npz (candidate compliance, far field, areas, node positions; no factor), named by
what the in-memory key holds except the modulus and by the node positions relative to the mesh
extent. A later process that builds lambda x the same mesh, of any modulus E, reads it instead of
assembling and factorising: K = lambda^k (E / E_stored) K_stored, so C, the far field and the areas
scale as above, and C and the far field also as E_stored / E. The sparse factor is made again only
if a displacement field is asked for (``LazyFactor``). Entry names and contents carry
``condensation_code_digest()`` (a digest of the condensation sources and library versions): an edited source
never reads an old entry (old files are not deleted). Writes are atomic
(``lifepredict.files.atomic_write``); an unreadable or mismatched entry is logged as a warning,
condensed again and overwritten.
"""
from __future__ import annotations

import time

import numpy as np

from lifepredict.errors import PARAM_SLOT, ConvergenceError, InputError, require_array, require_nonnegative, require_positive
from lifepredict.physics.materials import Material

from fem.compliance import BodyCompliance, BodyRequest, stiffness_exponent, tributary_areas
from fem.condensation_cache import (CACHE_ENV, CONDENSATION_CACHE, CondensationCache, code_version,
                                   condensation_code_digest, condense_body)
from fem.halfspace import boussinesq, cerruti
from fem.meshes import BodyMesh
from fem.results import ContactResult

# the condensation's parts, importable from here as before the split (fem.compliance, fem.factor,
# fem.condensation_cache)
__all__ = ["BodyCompliance", "CACHE_ENV", "CONDENSATION_CACHE", "CondensationCache", "ContactModel", "FAR_FIELDS",
           "code_version", "condensation_code_digest", "contact_edges", "solve_lcp", "stiffness_exponent", "tributary_areas"]

FAR_FIELDS = ("half-space", "clamped")


def _boundary_conditions(body: BodyMesh, material: Material, kind: str, far_field: str, vert: int,
                         friction_supported: bool):
    """(fixed dofs, values per N normal load, values per N tangential load, rigid-approach dofs)."""
    dim = body.mesh.doflocs.shape[0]
    pts = body.mesh.doflocs
    dofs, val_n, val_t = [], [], []

    def fix(nodes, comp, vn=None, vt=None):
        nodes = np.asarray(nodes, dtype=int)
        dofs.append(dim * nodes + comp)
        val_n.append(np.zeros(nodes.size) if vn is None else vn)
        val_t.append(np.zeros(nodes.size) if vt is None else vt)

    if body.axis_nodes.size:
        fix(body.axis_nodes, 0 if kind == "axisymmetric" else 1)  # u_r = 0 on the axis / u_y = 0 on y = 0
    if far_field == "half-space":
        nodes = np.setdiff1d(body.outer_nodes, body.axis_nodes if kind == "axisymmetric" else [])
        p = pts[:, nodes]
        depth = p[vert] if body.is_pin else -p[vert]
        depth = np.maximum(depth, 0.0)
        if kind == "axisymmetric":
            x, y = p[0], np.zeros(nodes.size)
        else:
            x, y = p[0], p[1]
        un = boussinesq(x, y, depth, 1.0, material)
        ut = cerruti(x, y, depth, 1.0, material) if friction_supported else np.zeros_like(un)
        vsign = 1.0 if body.is_pin else -1.0  # depth axis -> global vertical
        comps = [0, vert] if kind == "axisymmetric" else [0, 1, vert]
        for c in comps:
            src = 2 if c == vert else c
            fix(nodes, c, un[src] * (vsign if c == vert else 1.0), ut[src] * (vsign if c == vert else 1.0))
        rigid_nodes = nodes if body.is_pin else np.zeros(0, dtype=int)
    else:  # clamped test rig (theory §6.2): disc bottom fixed; pin top kept parallel, held laterally
        if body.is_pin:
            lateral = [] if kind == "axisymmetric" else list(range(dim - 1))
        else:
            lateral = list(range(dim - 1))
        for c in lateral + [vert]:
            fix(body.top_nodes, c)
        rigid_nodes = body.top_nodes if body.is_pin else np.zeros(0, dtype=int)
    fixed = np.concatenate(dofs)
    vn = np.concatenate(val_n)
    vt = np.concatenate(val_t)
    fixed, idx = np.unique(fixed, return_index=True)
    return fixed, vn[idx], vt[idx], dim * rigid_nodes + vert


def _match_nodes(disc_pts, pin_pts, scale):
    """Indices into pin_pts with the same lateral coordinates as each disc point (coincident grids).

    Nearest pin point within a thousandth of the smallest candidate spacing, one pin point per disc
    point. The tolerance is relative to the spacing, not to the body size ``scale``: the ring-on-ring
    mesh sits 10 mm off the axis with elements of 0.05 b, and bins of 1e-7 x its size (1e-6 mm) put
    several candidates of a 1e-6 N contact (b = 8e-7 mm) on one pin node, which then came twice in
    the condensation ordering ("ordering is not a permutation"). The grids are built from the same
    coordinate arrays, so they coincide to a few ulps of ``scale``, far below the tolerance."""
    from scipy.spatial import cKDTree

    disc_pts, pin_pts = np.atleast_2d(disc_pts).T, np.atleast_2d(pin_pts).T
    if disc_pts.shape[0] > 1:
        spacing = float(cKDTree(disc_pts).query(disc_pts, k=2)[0][:, 1].min())
    else:
        spacing = float(scale)
    dist, out = cKDTree(pin_pts).query(disc_pts)
    roundoff = 64 * np.finfo(float).eps * float(scale)
    if not 1e-3 * spacing > roundoff:   # the spacing is round-off: the grid cannot be told apart
        raise InputError(f"contact candidates {spacing:.3g} mm apart at a body size of {scale:.3g} mm: "
                         "below floating-point resolution")
    if np.any(dist > 1e-3 * spacing) or np.unique(out).size != out.size:
        raise InputError("pin and disc surface grids do not coincide in the candidate zone (mesh builder bug "
                         "or candidate zone wider than the pin)")
    return out


class ContactModel:
    """Two deformable bodies condensed onto their paired candidate contact nodes; built once per mesh.

    kind: 'axisymmetric' | 'plane-strain' | '3d'. far_field: 'half-space' (Boussinesq/Cerruti
    displacements on the truncated boundary: Hertz's half-space, approach of distant points) or
    'clamped' (test rig: disc bottom fixed, pin top kept parallel and held laterally).
    gap_profile: optional callable(radial distance) -> extra initial gap [mm], for flat (half-space) blocks
    where the pin profile enters only through the gap, exactly as in Hertz theory.
    candidate_radius_mm: lateral distance from the initial contact point within which surface nodes are
    contact candidates (the refined zone). load_fraction: share of the load carried by the model
    (0.5 for the 3D half model). friction: default Coulomb coefficient (gross sliding in +x).
    cache: where condensed bodies are looked up and stored (scaled copies are not refactorised,
    module docstring); None: always factorise.
    """

    def __init__(self, pin: BodyMesh, disc: BodyMesh, pin_material: Material, disc_material: Material,
                 kind: str, candidate_radius_mm: float, *, far_field: str = "half-space",
                 load_fraction: float = 1.0, friction: float = 0.0, center_mm=None, intorder=None,
                 gap_profile=None, cache: CondensationCache | None = CONDENSATION_CACHE):
        t0 = time.perf_counter()
        if far_field not in FAR_FIELDS:
            raise InputError(f"far field must be one of {', '.join(FAR_FIELDS)}, got {far_field!r}")
        self.kind = kind
        self.far_field = far_field
        self.load_fraction = float(load_fraction)
        self.friction = require_nonnegative("friction", friction)
        self.pin_material, self.disc_material = pin_material, disc_material
        dim = disc.mesh.doflocs.shape[0]
        self.dim = dim
        self.vert = dim - 1
        self.friction_supported = kind != "axisymmetric"  # axisymmetric sliding is circumferential: decoupled
        rc = require_positive("candidate radius", candidate_radius_mm, "mm")
        pin_c, disc_c = self._pair_candidates(pin, disc, rc, center_mm)
        if gap_profile is not None:  # half-space idealisation: flat blocks, the profile enters as a gap only
            self.initial_gap_mm = self.initial_gap_mm + gap_profile(self.radial_mm)
        self.candidate_radius_mm = rc
        self.n_candidates = disc_c.size
        self.factorised = []   # names of the bodies factorised here (the others: scaled copies)
        bodies = []
        for name, body, mat, cand, nsign, tsign in (("pin", pin, pin_material, pin_c, 1.0, -1.0),
                                                   ("disc", disc, disc_material, disc_c, -1.0, 1.0)):
            condensed, how = condense_body(self._request(name, body, mat, cand, nsign, tsign, intorder), cache)
            if how == "factorised":
                self.factorised.append(name)
            bodies.append(condensed)
        self.pin, self.disc = bodies
        self.n_nodes = pin.n_nodes + disc.n_nodes
        self.n_dofs = dim * self.n_nodes
        self._c_nn = self.pin.c_nn + self.disc.c_nn
        self._c_nt = (self.pin.friction_sign * self.pin.c_nt + self.disc.friction_sign * self.disc.c_nt) \
            if self.friction_supported else None
        self._last_active = None
        # candidates on the rim of the refined zone: contact reaching them has left the zone
        spacing = float(np.min(self.radial_mm[self.radial_mm > 1e-9 * rc]))  # node spacing at the centre
        self._zone_edge = self.radial_mm > self.radial_mm.max() - 0.75 * spacing
        self.build_s = time.perf_counter() - t0

    def _pair_candidates(self, pin: BodyMesh, disc: BodyMesh, rc: float, center_mm):
        """(pin candidates, disc candidates): the disc's surface nodes within ``rc`` of the centre,
        ordered by their lateral coordinates, and the pin's facing them; sets the candidates'
        coordinates, distances and initial gap."""
        dim = self.dim
        lateral_axes = [0] if dim == 2 else [0, 1]
        center = np.zeros(len(lateral_axes)) if center_mm is None else np.atleast_1d(center_mm).astype(float)
        self.center_mm = center
        dpts = disc.mesh.doflocs[:, disc.surface_nodes]
        lat = dpts[lateral_axes] - center[:, None]
        dist = np.sqrt(np.sum(lat * lat, axis=0))
        sel = dist <= rc * (1 + 1e-9)
        if np.count_nonzero(sel) < 3:
            raise InputError("mesh size: fewer than 3 surface nodes in the contact zone; refine {param}",
                             param="mesh_size", suggest=True)
        disc_c = disc.surface_nodes[sel]
        order = np.lexsort(dpts[lateral_axes][::-1][:, sel]) if dim == 3 else np.argsort(dpts[0, sel])
        disc_c = disc_c[order]
        scale = float(np.ptp(disc.mesh.doflocs[0]))
        pin_surface_lat = pin.mesh.doflocs[np.ix_(lateral_axes, pin.surface_nodes)]
        pin_c = pin.surface_nodes[_match_nodes(disc.mesh.doflocs[np.ix_(lateral_axes, disc_c)],
                                               pin_surface_lat, scale)]
        self.coords_mm = disc.mesh.doflocs[:, disc_c].T.copy()
        self.lateral_mm = self.coords_mm[:, lateral_axes] - center
        self.radial_mm = np.sqrt(np.sum(self.lateral_mm**2, axis=1))
        self.initial_gap_mm = pin.mesh.doflocs[self.vert, pin_c] - disc.mesh.doflocs[self.vert, disc_c]
        return pin_c, disc_c

    def _request(self, name, body: BodyMesh, material: Material, candidates, normal_sign, friction_sign,
                 intorder) -> BodyRequest:
        """What body ``name`` is condensed from: its supports for this model's far field."""
        fixed, vn, vt, rigid = _boundary_conditions(body, material, self.kind, self.far_field, self.vert,
                                                    self.friction_supported)
        return BodyRequest(name=name, body=body, material=material, kind=self.kind, far_field=self.far_field,
                           intorder=intorder, candidates=candidates, normal_sign=normal_sign,
                           friction_sign=friction_sign, fixed=fixed, fixed_n=vn, fixed_t=vt, rigid=rigid,
                           vert=self.vert, with_tangential=self.friction_supported)

    # ------------------------------------------------------------------ solve
    def system(self, load_n: float, friction: float, gap_offset_mm=None, extra_compliance=None):
        """(M, b, model load): the dense contact system g = b - delta + M f, sum f = model load."""
        mu = friction if self.friction_supported else 0.0
        m = self._c_nn.copy()
        if mu:
            m += mu * self._c_nt
        b = self.initial_gap_mm.copy()
        if self.far_field == "half-space":
            b += load_n * (self.pin.far_n + self.disc.far_n)
            if mu:
                b += mu * load_n * (self.pin.friction_sign * self.pin.far_t + self.disc.friction_sign * self.disc.far_t)
        if gap_offset_mm is not None:
            off = require_array("gap_offset_mm", gap_offset_mm)
            if off.shape != b.shape:
                raise InputError(f"gap_offset_mm must have shape ({b.size},), got {off.shape}")
            b += off
        if extra_compliance is not None:
            extra = require_array("extra_compliance", extra_compliance, nonnegative=True)
            if extra.shape != b.shape:
                raise InputError(f"extra_compliance must have shape ({b.size},), got {extra.shape}")
            m[np.diag_indices_from(m)] += extra
        return m, b, load_n * self.load_fraction

    def solve(self, load_n: float, gap_offset_mm=None, extra_compliance=None, friction: float | None = None,
              max_iter: int = 200) -> ContactResult:
        """Contact under total normal load ``load_n`` [N] (per mm of length for plane strain).

        gap_offset_mm (n_c,): added to the initial gap at the candidates (worn material, +: removed).
        extra_compliance (n_c,): [mm per N of nodal force] added to the diagonal of M (an implicit
        wear increment dh = kD*ds*p = kD*ds*f/A_i acts as compliance kD*ds/A_i; A_i =
        ``model.area_mm2``). friction: Coulomb coefficient (default: the model's).
        """
        t0 = time.perf_counter()
        load = require_positive("load", load_n, "N")
        mu = self.friction if friction is None else require_nonnegative("friction", friction)
        m, b, w = self.system(load, mu, gap_offset_mm, extra_compliance)
        f, delta, active, history = solve_lcp(m, b, w, initial_active=self._last_active, max_iter=max_iter)
        self._last_active = active
        gap = b - delta + m @ f
        if np.any(active & self._zone_edge):
            raise InputError(f"load {load:g} N: the contact reaches the edge of the refined zone "
                             f"(candidate radius {self.candidate_radius_mm:g} mm); build the model for this load")
        if np.count_nonzero(active) < 3:
            raise InputError(f"mesh size: only {np.count_nonzero(active)} node(s) in contact; refine {PARAM_SLOT}",
                             param="mesh_size", suggest=True)
        return self._result(load, mu, f, delta, gap, active, history, time.perf_counter() - t0)

    @property
    def area_mm2(self) -> np.ndarray:
        """Tributary areas of the candidate nodes on the disc surface [mm^2] (whole rings for axisymmetric)."""
        return self.disc.area_mm2

    def nodal_pressure(self, f: np.ndarray, which: str = "disc") -> np.ndarray:
        """Force route (theory §5): p_i = f_i / A_i [MPa] on the pin or disc surface.

        The axis node of a quadratic axisymmetric face has A_i = integral of 2 pi r N_i = 0 exactly
        (and f_i ~ 0); there the pressure, even in r, is extrapolated as c0 + c2 r^2 from the two
        nearest nodes on the same face.
        """
        area = (self.pin if which == "pin" else self.disc).area_mm2
        regular = area > 1e-9 * area.max()
        p = np.zeros_like(f)
        p[regular] = f[regular] / area[regular]
        for i in np.flatnonzero(~regular):
            d = np.hypot(*(self.lateral_mm[regular] - self.lateral_mm[i]).T) if self.dim == 3 else \
                np.abs(self.lateral_mm[regular, 0] - self.lateral_mm[i, 0])
            j1, j2 = np.flatnonzero(regular)[np.argsort(d)[:2]]
            r1, r2 = np.sort(d)[:2]
            p[i] = (p[j1] * r2**2 - p[j2] * r1**2) / (r2**2 - r1**2) if r2 > r1 else p[j1]
        return p

    def _result(self, load, mu, f, delta, gap, active, history, wall):
        p_pin = self.nodal_pressure(f, "pin")
        p_disc = self.nodal_pressure(f, "disc")
        mu_eff = mu if self.friction_supported else 0.0
        u_pin = self._surface_displacement(self.pin, f, mu_eff, load, delta)
        u_disc = self._surface_displacement(self.disc, f, mu_eff, load, 0.0)
        line = self.profile_line()
        on_axis = self.kind == "axisymmetric" and not np.any(self.center_mm)
        x_line = self.lateral_mm[line, 0]
        left, right = contact_edges(x_line, p_disc[line], gap[line], symmetric=on_axis)
        radius = right if on_axis else 0.5 * (right - left)
        return ContactResult(
            kind=self.kind, coords_mm=self.coords_mm, pressure_pin_mpa=p_pin, pressure_disc_mpa=p_disc,
            shear_mpa=mu * p_disc, gap_mm=gap, nodal_force_n=f, displacement_pin_mm=u_pin,
            displacement_disc_mm=u_disc, active=active, contact_radius_mm=radius,
            contact_edges_mm=(left, right), approach_mm=delta, total_force_n=float(f.sum() / self.load_fraction),
            max_pressure_mpa=float(p_disc.max()), friction=mu, load_n=load, profile_x_mm=x_line,
            profile_pressure_mpa=p_disc[line], iterations=len(history), history=history, solve_s=wall)

    def profile_line(self) -> np.ndarray:
        """Candidate indices along the sliding direction through the contact centre, sorted by x."""
        if self.dim == 2:
            return np.argsort(self.lateral_mm[:, 0])
        on = np.nonzero(np.abs(self.lateral_mm[:, 1]) <= 1e-9 * self.candidate_radius_mm)[0]
        return on[np.argsort(self.lateral_mm[on, 0])]

    def _surface_displacement(self, body: BodyCompliance, f, mu, load, delta):
        """Vertical displacement [mm] of the candidates (global sign), from the condensed blocks."""
        w = body.c_nn @ f
        if mu:
            w = w + body.c_nt @ (body.friction_sign * mu * f)
        if self.far_field == "half-space":
            w = w + load * body.far_n + (mu * load * body.friction_sign * body.far_t if mu else 0.0)
        return body.normal_sign * w - delta

    # ------------------------------------------------------------------ fields on demand
    def displacement_field(self, result: ContactResult, which: str) -> np.ndarray:
        """Full displacement vector [mm] of body ``which`` ('pin' | 'disc'): one back-substitution."""
        body = self.pin if which == "pin" else self.disc
        k = body.matrix
        dim = body.dim
        u = np.zeros(k.shape[0])
        mu = result.friction if self.friction_supported else 0.0
        load = result.load_n
        ud = np.zeros(body.fixed_dofs.size)
        if self.far_field == "half-space":
            ud = load * body.fixed_unit_normal + mu * load * body.friction_sign * body.fixed_unit_tangential
        u[body.fixed_dofs] = ud
        rhs = np.zeros(k.shape[0])
        rhs[dim * body.candidate_nodes + self.vert] += body.normal_sign * result.nodal_force_n
        if mu:
            rhs[dim * body.candidate_nodes + 0] += body.friction_sign * mu * result.nodal_force_n
        free = body.free_dofs
        u[free] = body.lu.solve(rhs[free] - k[free][:, body.fixed_dofs] @ ud)
        if which == "pin":
            u[self.vert::dim] -= result.approach_mm  # rigid approach of the pin
        return u

    def reaction_force_n(self, result: ContactResult, which: str) -> np.ndarray:
        """Sum of the reaction forces [N] at the constrained dofs of a body, per component (model share)."""
        body = self.pin if which == "pin" else self.disc
        u = self.displacement_field(result, which)
        if which == "pin":
            u = u.copy()
            u[self.vert::body.dim] += result.approach_mm  # rigid motion carries no force
        r = body.matrix @ u
        out = np.zeros(body.dim)
        for c in range(body.dim):
            dofs = body.fixed_dofs[body.fixed_dofs % body.dim == c]
            out[c] = r[dofs].sum()
        return out


def solve_lcp(m: np.ndarray, b: np.ndarray, load: float, *, initial_active=None, max_iter: int = 200,
              weights=None):
    """Find f >= 0, delta: g = b - delta + M f >= 0, f.g = 0, weights.f = load (primal-dual active set).

    Returns (f, delta, active mask, history). The semi-smooth Newton step on
    f - max(0, f - c g) = 0 solves the equality system on the current active set and
    moves every violated node at once; if a set repeats (cycling, possible for a
    non-symmetric M) it falls back to one node per step (least-index rule, finite for P-matrices).
    """
    n = b.size
    wts = np.ones(n) if weights is None else np.asarray(weights, float)
    scale_g = max(float(np.ptp(b)), float(np.abs(np.diag(m)).mean()) * load / n, 1e-300)
    tol_g = 1e-11 * scale_g
    if initial_active is not None and np.any(initial_active):
        active = np.asarray(initial_active, bool).copy()
    else:
        active = np.zeros(n, dtype=bool)
        active[np.argmin(b)] = True
    history, seen, single_step = [], set(), False
    f = np.zeros(n)
    delta = 0.0
    for it in range(max_iter):
        idx = np.nonzero(active)[0]
        k = idx.size
        a = np.zeros((k + 1, k + 1))
        a[:k, :k] = m[np.ix_(idx, idx)]
        a[:k, k] = -1.0
        a[k, :k] = wts[idx]
        rhs = np.concatenate([-b[idx], [load]])
        try:
            sol = np.linalg.solve(a, rhs)
        except np.linalg.LinAlgError as exc:
            raise ConvergenceError(f"singular active-set system at iteration {it}", history) from exc
        f = np.zeros(n)
        f[idx] = sol[:k]
        delta = sol[k]
        g = b - delta + m @ f
        neg_f = active & (f < 0.0)
        pen = ~active & (g < -tol_g)
        history.append(f"it {it}: active {k}, negative forces {int(neg_f.sum())}, "
                       f"penetrating {int(pen.sum())}, min g {g.min():.3e} mm, delta {delta:.6e} mm")
        if not neg_f.any() and not pen.any():
            return f, delta, active, history
        key = active.tobytes()
        if key in seen:
            single_step = True
        seen.add(key)
        new = active.copy()
        if single_step:
            i = int(np.nonzero(neg_f | pen)[0][0])
            new[i] = not new[i]
        else:
            new[neg_f] = False
            new[pen] = True
        if not new.any():
            new[np.argmin(g)] = True
        active = new
    raise ConvergenceError(f"contact active set did not converge in {max_iter} iterations", history)


def contact_edges(x: np.ndarray, p: np.ndarray, gap: np.ndarray, symmetric: bool = False):
    """Contact edges (left, right) [mm] along a sorted line of nodes, located between nodes.

    Near a smooth contact edge p ~ sqrt(distance inside) and g ~ distance^(3/2) outside
    (Johnson 1985, sec. 4.2), so p^2 (inside) and g^(2/3) (outside) are locally linear in x;
    each is extrapolated to zero from the two nodes nearest the edge and the two estimates
    are averaged, clamped between the last-but-one contact node (a node barely in contact may
    lie just outside the true edge: clamping at the last one gave +0.75 % in a) and the first
    open one. The estimate still scatters by about +-0.4 % of a (axisymmetric Q2, h = a/16..a/10)
    with the position of the nodes relative to the edge (docs/fe_contact.md); a quadratic p^2
    fit over several nodes and a gap-only estimate scattered as much.
    ``symmetric``: the line starts on the axis (axisymmetric r >= 0): left = -right.
    """
    act = p > 0
    if not act.any():
        return 0.0, 0.0
    centre = int(np.argmax(p))

    def edge(direction):
        i = centre
        while 0 <= i + direction < x.size and act[i + direction]:
            i += direction
        j = i + direction
        if not (0 <= j < x.size):
            return float(x[i])
        k = i - direction
        k_ok = 0 <= k < x.size and act[k]
        lo, hi = sorted((x[k] if k_ok else x[i], x[j]))
        est = []
        if k_ok and p[k] > p[i]:
            est.append(x[i] + p[i] ** 2 * (x[i] - x[k]) / (p[k] ** 2 - p[i] ** 2))
        jj = j + direction
        if 0 <= jj < x.size and gap[jj] > gap[j] > 0:
            g1, g2 = gap[j] ** (2 / 3), gap[jj] ** (2 / 3)
            est.append(x[j] - g1 * (x[jj] - x[j]) / (g2 - g1))
        est = np.mean(est) if est else 0.5 * (x[i] + x[j])
        return float(np.clip(est, lo, hi))

    right = edge(+1)
    left = -right if symmetric else edge(-1)
    return left, right
