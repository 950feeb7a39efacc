"""Plane-strain FE contact of a spur tooth pair at one mesh position (roll angle).

Frame (see docs/gears.md "Tooth-pair FE"): pinion centre O1 at the origin, pitch point C on
+y; the pinion drives counter-clockwise. The line of action touches the pinion base circle
at T1 = rb1 (sin aw, cos aw) with unit direction e = (-cos aw, sin aw); a contact at xi_mm
(distance from T1, as in lifepredict.gears.contact) is at T1 + xi e. The pinion flank is
the involute with curvature centre T1, the pinion body on the -e side of the contact, the
mating body on the +e side. External gear: centre (0, a_w), turns clockwise; ring:
centre (0, -a_w), turns counter-clockwise. All engaged pairs lie on the same line, so one
normal e serves every contact; e_t = z x e is the tangent.

Bodies and boundary conditions: each gear is a sector of consecutive teeth (every engaged
tooth plus one unloaded neighbour on each side) on a rim of 3.5 m below the root circle
(fem/gear_mesh.py). The rim circle and both radial cut faces of the driven gear are clamped;
those of the pinion follow a rigid rotation theta about O1, the Lagrange multiplier of the
input torque. A rigid rotation is stress free, so the pinion's elastic response is that of
the clamped sector and the rotation enters the gap as rb1 theta along e (the transmission
error along the line of action; the tangential offsets of the candidates, O(b/rb1), are
neglected).

Contact (theory §2, 5 as in fem/contact.py, node-to-segment here because the two flank
meshes differ): the candidates are the pinion flank nodes within a zone of each contact
point; the mating flank's normal displacement is interpolated linearly in the tangent
coordinate t (matrix P). The initial gap is the exact one between the two involutes,
g0(t) = n_gear(t) - n_pinion(t), sampled from the analytic curves (not from the faceted
mesh). Each body is condensed onto its candidate dofs by a Schur complement (fem/ordering);
with compliance blocks C_ee (normal displacement per normal force) and C_et (normal
displacement per tangential force) the gap is

    g = g0 + offset - rb1 theta + M f,   M = C1_ee + P C2_ee P^T + mu (C1_et + P C2_et P^T) S,

S = diag(s_a) (Coulomb friction in gross sliding, on the pinion -mu f S e_t; s_a the sliding sign of
each flank node's own flank points, sign(v1 - v2), hat-averaged on the mortar vertices, so it turns
over inside a band that straddles the pitch point: fem/tooth_friction.py),
and the torque balance sum f_i (1 + mu s_i xi_i / rb1) = T / rb1 = P' closes the system,
solved exactly by the active-set LCP of fem/contact.py. Load sharing between the engaged
pairs comes out of the coupled compliance (tooth bending, shear, rim and Hertz flattening).
"""
from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field

import numpy as np

from lifepredict.errors import InputError, require_positive
from lifepredict.physics import gear_geometry as gg
from lifepredict.physics.hertz import line_half_width_mm
from lifepredict.physics.materials import Material
from lifepredict.progress import blas_threads

from fem.elasticity import isotropic_stiffness, lame_mpa
from fem.ordering import SchurFactor, nested_dissection, node_adjacency, resolve_backend
from fem.gear_mesh import RefineTarget, ToothSpec, sector_mesh, tooth_outline
from fem.tooth_condensed import CondensedToothContact, contact_result, solve_contact
from fem.tooth_friction import mortar_signs, sliding_signs
from fem.tooth_fields import export_vtu, max_principal_mpa, plane_stress_mpa  # noqa: F401  (export_vtu: re-exported)
from fem.tooth_pair import PairContact, ToothContactResult, ToothPair  # noqa: F401  (ToothPair: re-exported)


@dataclass
class _Body:
    name: str
    spec: ToothSpec
    material: Material
    center: np.ndarray
    rotation: float
    sector: object
    scalar: object
    k: object
    fixed: np.ndarray
    free: np.ndarray
    factor: object
    cand: np.ndarray           # candidate scalar dofs (P2 nodes), grouped per pair
    cand_pair: np.ndarray      # pair index of each candidate
    t: np.ndarray              # tangent coordinate of each candidate, relative to its pair's contact point
    c_ee: np.ndarray
    c_et: np.ndarray
    tooth_of_pair: dict
    _vector_basis: object = field(default=None, repr=False)
    _fillet: object = field(default=None, repr=False)

    @property
    def basis(self):
        """Vector P2 basis of the whole sector, built on first use (only the VTU export needs it)."""
        if self._vector_basis is None:
            from skfem import ElementTriP2, ElementVector

            self._vector_basis = self.scalar.with_element(ElementVector(ElementTriP2()))
        return self._vector_basis


def _rot(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


_flank_curve = gg.involute_points     # the involute about a centre (name kept for lifepredict.gears.fe_wear)


def _one_blas_thread(method):
    """Run ``method`` with the BLAS pools already loaded (numpy's) limited to LIFEPREDICT_BLAS_THREADS
    threads (lifepredict.progress.resolve_blas_threads: default 1; the CLI applies the same to a whole
    command). The dense work here is small (Schur blocks and compliances of a few hundred rows), and
    numpy's threaded OpenBLAS spends more time waiting than working on a busy 2-core box: np.linalg.inv
    of the 228 x 228 Schur block of the steel pair took 0.3 s with two threads under load, 6 ms with one.
    ``progress.blas_threads`` as a library call: only the pools already loaded (thread variables would
    also pin the pools that first load during a build, scipy's OpenBLAS, OpenMP, for the rest of a
    library user's process)."""
    @functools.wraps(method)
    def wrapper(*args, **kwargs):
        with blas_threads():
            return method(*args, **kwargs)

    return wrapper


class ToothContactModel:
    """Build once per mesh position; ``solve`` re-uses the condensed compliance for other loads/offsets.

    mesh_size: element size in the contact zone / Hertz half width at the full load (default 1/10);
    zone: candidate zone half length / that half width (default 1.6).
    """

    @_one_blas_thread
    def __init__(self, pair: ToothPair, xi_mm: float, load_n_mm: float, *, mesh_size: float = 0.1,
                 zone: float = 1.6, h_tooth_rel: float = 1 / 5, h_fillet_rel: float = 1 / 20,
                 extra_teeth: int = 1, backend: str | None = None, grading: float = 0.45):
        t0 = time.perf_counter()
        self.backend = backend
        self.grading = grading
        self.pair = pair
        self.xi_mm = float(xi_mm)
        load = require_positive("load_n_mm", load_n_mm, "N/mm")
        if not pair.xi_start_mm - 1e-9 <= xi_mm <= pair.xi_end_mm + 1e-9:
            raise InputError(f"position xi = {xi_mm:.6g} mm is outside the path of contact "
                             f"{pair.xi_start_mm:.6g}..{pair.xi_end_mm:.6g} mm")
        self.engaged = pair.engaged(xi_mm)
        aw = pair.working_pressure_angle_rad
        self.e = np.array([-math.cos(aw), math.sin(aw)])
        self.et = np.array([-self.e[1], self.e[0]])
        self.t1 = pair.rb1 * np.array([math.sin(aw), math.cos(aw)])
        rb1, rb2, L = pair.rb1, pair.rb2, pair.line_length_mm
        # Hertz estimate at the full load for the mesh size
        self.points = []
        for k, x in self.engaged:
            rho1, rho2 = x, pair.rho2_mm(x)
            b = line_half_width_mm(load, gg.equivalent_radius_mm(rho1, rho2, pair.internal), pair.ec_mpa)
            self.points.append((k, x, self.t1 + x * self.e, b, rho1, rho2))
        ks = [k for k, _ in self.engaged]
        self.teeth_range1 = (min(ks) - extra_teeth, max(ks) + extra_teeth)
        # gear 2 tooth index of the pair k: external -k (its teeth run the other way), ring k
        ks2 = [(-k if not pair.internal else k) for k in ks]
        self.teeth_range2 = (min(ks2) - extra_teeth, max(ks2) + extra_teeth)
        beta1 = math.pi / 2 - aw
        spec1, spec2 = pair.pinion, pair.gear
        j0 = -self.teeth_range1[0]                       # local index of tooth k = 0
        psi_b1 = float(spec1.psi_involute(rb1 * (1 + 1e-12)))
        tau_loc1 = math.pi / 2 + psi_b1
        rot1 = beta1 + xi_mm / rb1 - (tau_loc1 + 2 * math.pi * j0 / spec1.teeth)
        j0b = -self.teeth_range2[0]
        if pair.internal:
            c2 = np.array([0.0, -pair.center_distance_mm])
            beta2 = math.pi / 2 - aw
            tau_loc2 = math.pi / 2 - float(spec2.psi_involute(rb2 * (1 + 1e-12)))
        else:
            c2 = np.array([0.0, pair.center_distance_mm])
            beta2 = 1.5 * math.pi - aw
            tau_loc2 = math.pi / 2 + float(spec2.psi_involute(rb2 * (1 + 1e-12)))
        rho2_0 = pair.rho2_mm(xi_mm)
        rot2 = beta2 + rho2_0 / rb2 - (tau_loc2 + 2 * math.pi * j0b / spec2.teeth)
        self.tau0_1 = beta1 + xi_mm / rb1
        self.tau0_2 = beta2 + rho2_0 / rb2
        self.c1, self.c2 = np.zeros(2), c2
        self.mesh_size, self.zone = mesh_size, zone
        self.bodies = {}
        for name, spec, mat, centre, rot, rng in (("pinion", spec1, pair.pinion_material, self.c1, rot1,
                                                    self.teeth_range1),
                                                   ("gear", spec2, pair.gear_material, c2, rot2,
                                                    self.teeth_range2)):
            self.bodies[name] = self._build_body(name, spec, mat, centre, rot, rng, h_tooth_rel, h_fillet_rel)
        self._assemble_contact()
        self.build_s = time.perf_counter() - t0
        self._last_active = None

    # -------------------------------------------------------------------------------- bodies
    def _to_local(self, centre, rot, pts):
        return _rot(-rot) @ (pts - centre[:, None])

    def _to_global(self, centre, rot, pts):
        return _rot(rot) @ pts + centre[:, None]

    def _interior_order(self, scalar, pos, n_free, last):
        """Fill-reducing order of the free dofs that are not candidates (those go last, fem/ordering.py).

        CHOLMOD: approximate minimum degree (AMD) of the node graph of those dofs, both components of a
        node kept together. On these graded 2D sectors it gives half the factor fill of the geometric
        nested dissection of fem/ordering (1.5e6 instead of 3.2e6 nonzeros in L for the steel pair, so
        about half the factorisation time); the Schur block, and with it every result, is the same up to
        round-off (condensed compliances within ~1e-12 relative, tests/test_gear_fe_contact.py).
        SuperLU: the nested dissection as before (its results stay bit-identical).
        """
        is_last = np.zeros(n_free, dtype=bool)
        is_last[last] = True
        adjacency = node_adjacency(scalar.element_dofs, scalar.N)
        if resolve_backend(self.backend) == "cholmod":
            from sksparse.cholmod import analyze

            dof0 = pos[0::2]                           # free position of each node's x dof (-1: clamped)
            keep = np.flatnonzero((dof0 >= 0) & ~is_last[np.maximum(dof0, 0)])
            graph = adjacency[keep][:, keep].astype(float).tocsc()
            node_order = keep[analyze(graph, ordering_method="amd").P()]
        else:
            node_order = nested_dissection(scalar.doflocs, adjacency)
        dof_order = pos[(2 * node_order[:, None] + np.arange(2)).ravel()]
        dof_order = dof_order[dof_order >= 0]
        return dof_order[~is_last[dof_order]]

    def _build_body(self, name, spec, mat, centre, rot, rng, h_tooth_rel, h_fillet_rel):
        """One gear's sector (``rot`` puts its local tooth j0 = -rng[0] on the reference pair): the mesh
        refined at the contacts, P2 stiffness, clamped dofs, flank candidates, condensed compliance."""
        from skfem import Basis, ElementTriP2

        loaded = [(k if name == "pinion" or self.pair.internal else -k) - rng[0] for k, *_ in self.points]
        sector = self._sector(spec, centre, rot, rng[1] - rng[0] + 1, loaded, h_tooth_rel, h_fillet_rel)
        scalar = Basis(sector.mesh, ElementTriP2(), intorder=4)
        lam, mu = lame_mpa(mat)
        kmat = isotropic_stiffness(scalar, lam, mu)
        fixed = self._clamped_dofs(spec, sector, scalar)
        cand, cand_pair, t_all = self._candidates(name, spec, sector.mesh, scalar, centre, rot)
        free, factor, c_ee, c_et, e_l, et_l = self._condense(name, scalar, kmat, fixed, cand, rot)
        body = _Body(name, spec, mat, centre, rot, sector, scalar, kmat, fixed, free, factor, cand,
                     cand_pair, t_all, c_ee, c_et, {})
        body.e_local, body.et_local = e_l, et_l
        body.loaded_teeth = loaded
        return body

    def _sector(self, spec, centre, rot, n_teeth, loaded, h_tooth_rel, h_fillet_rel):
        """The sector mesh, refined to mesh_size x the Hertz half width around each contact point."""
        targets = []
        for k, x, p, b, _, _ in self.points:
            loc = self._to_local(centre, rot, p[:, None])[:, 0]
            tl = _rot(-rot) @ self.et
            targets.append(RefineTarget(loc[0], loc[1], self.mesh_size * b, 1.2 * b, self.grading,
                                        math.atan2(tl[1], tl[0])))
        return sector_mesh(spec, n_teeth, targets, fillet_teeth=loaded, h_tooth_rel=h_tooth_rel,
                           h_fillet_rel=h_fillet_rel)

    @staticmethod
    def _clamped_dofs(spec, sector, scalar):
        """Clamped / rigidly moved dofs: those on the rim circle and the two cut faces."""
        loc = scalar.doflocs
        r = np.hypot(*loc)
        ang = np.arctan2(loc[1], loc[0])
        th0, th1 = sector.side_angles
        tol = 1e-7 * spec.module_mm
        on_rim = np.abs(r - spec.rim_mm) < 1e-6 * spec.module_mm
        between = (r - spec.root_radius_mm) * (r - spec.rim_mm) <= tol
        on_side = between & ((np.abs(r * np.sin(ang - th0)) < tol) | (np.abs(r * np.sin(ang - th1)) < tol))
        fixed_nodes = np.flatnonzero(on_rim | on_side)
        return np.sort(np.concatenate([2 * fixed_nodes, 2 * fixed_nodes + 1]))

    def _candidates(self, name, spec, mesh, scalar, centre, rot):
        """Toothed-boundary dofs within the zone of each contact point (global coordinates), grouped per
        pair: (scalar dofs, pair index, tangent coordinate t)."""
        loc = scalar.doflocs
        bdofs = np.unique(scalar.get_dofs(mesh.boundary_facets()).all())
        g = self._to_global(centre, rot, loc[:, bdofs])
        # only the involute part of the flank (the exact gap is that of the involutes): not the fillet
        # below the form circle, not the tip
        rr = np.hypot(*loc[:, bdofs])
        lo_r, hi_r = sorted((tooth_outline(spec).form_radius_mm, spec.tip_radius_mm))
        tip = spec.tip_radius_mm
        on_involute = (rr >= lo_r * (1 - 1e-9)) & (rr <= hi_r * (1 + 1e-9)) & (np.abs(rr - tip) > 1e-7 * tip)
        cand, cpair, tt = [], [], []
        zone_scale = 1.0 if name == "pinion" else 1.25    # the mating side covers the pinion's zone
        for ip, (k, x, p, b, rho1, rho2) in enumerate(self.points):
            d = g - p[:, None]
            t = d.T @ self.et
            n = d.T @ self.e
            # this flank, not the next one: within the flank's own sag (zb)^2/(2 rho) of the tangent, plus a margin
            zb = self.zone * b * zone_scale
            near = np.abs(n) < (zb * zb / (2.0 * (rho1 if name == "pinion" else rho2)) + 0.02 * spec.module_mm)
            sel = (np.abs(t) <= self.zone * b * zone_scale) & near & on_involute
            idx = np.flatnonzero(sel)
            idx = idx[np.argsort(t[idx])]
            vert = bdofs[idx] < mesh.p.shape[1]
            if np.any(vert):   # the zone starts and ends on element vertices (corner nodes)
                first, lastv = np.flatnonzero(vert)[[0, -1]]
                idx = idx[first:lastv + 1]
            cand.append(bdofs[idx])
            cpair.append(np.full(idx.size, ip))
            tt.append(t[idx])
            if idx.size < 5:
                rho = rho1 if name == "pinion" else rho2
                r_c = math.hypot(spec.base_radius_mm, rho)      # this flank's contact radius
                if not lo_r * (1 - 1e-9) <= r_c <= hi_r * (1 + 1e-9):
                    where = "below its form circle (on the root fillet)" if r_c < lo_r else "beyond its tip"
                    raise InputError(
                        f"the contact at roll {x:.4g} mm lies on the {name} at radius {r_c:.5g} mm, {where}: the "
                        f"involute ends at {lo_r:.5g} .. {hi_r:.5g} mm, so the mate's tip meets the {name} off its "
                        "involute (tip-fillet interference of the generated teeth); change the profile shifts or "
                        "the tip radii -- a finer mesh does not help")
                raise InputError("{param}: fewer than 5 flank nodes in a contact zone; reduce the mesh size",
                                 param="mesh_size", suggest=True, spelled="mesh size")
        cand = np.concatenate(cand)
        if np.unique(cand).size != cand.size:
            raise InputError("two contact zones overlap on one flank (mesh position at a tip edge)")
        return cand, np.concatenate(cpair), np.concatenate(tt)

    def _condense(self, name, scalar, kmat, fixed, cand, rot):
        """Schur complement on the candidates (a fill-reducing order of the interior, _interior_order, with
        the candidates last: the Schur block of the factor is the condensed stiffness, fem/ordering.py) and
        the compliances C_ee, C_et along e / e_t. Returns (free, factor, c_ee, c_et, e local, e_t local)."""
        ndof = kmat.shape[0]
        is_free = np.ones(ndof, dtype=bool)
        is_free[fixed] = False
        free = np.flatnonzero(is_free)
        pos = np.full(ndof, -1)
        pos[free] = np.arange(free.size)
        last = np.concatenate([pos[2 * cand], pos[2 * cand + 1]])
        if np.any(last < 0):
            raise InputError(f"{name}: a contact candidate is clamped; the contact is too close to the rim")
        kfree = kmat[free][:, free]
        factor = SchurFactor(kfree, last, self._interior_order(scalar, pos, free.size, last),
                             backend=self.backend)
        gmat = np.linalg.inv(factor.schur)               # (2nc, 2nc): [x dofs; y dofs] in local axes
        nc = cand.size
        # local components of the global directions e and e_t
        r_loc = _rot(-rot)
        e_l, et_l = r_loc @ self.e, r_loc @ self.et
        emat = np.concatenate([np.eye(nc) * e_l[0], np.eye(nc) * e_l[1]])
        tmat = np.concatenate([np.eye(nc) * et_l[0], np.eye(nc) * et_l[1]])
        return free, factor, emat.T @ gmat @ emat, emat.T @ gmat @ tmat, e_l, et_l

    # -------------------------------------------------------------------------------- contact
    def _assemble_contact(self):
        b1, b2 = self.bodies["pinion"], self.bodies["gear"]
        pair = self.pair
        n1, n2 = b1.cand.size, b2.cand.size
        interp = np.zeros((n1, n2))
        g0 = np.zeros(n1)
        slip = np.zeros(n1)
        self.pair_slices = []
        self.truncated = []       # per pair: (low end, high end) of the zone is a flank end, not the zone limit
        for ip, (k, x, p, b, rho1, rho2) in enumerate(self.points):
            i1 = np.flatnonzero(b1.cand_pair == ip)
            i2 = np.flatnonzero(b2.cand_pair == ip)
            t1, t2 = b1.t[i1], b2.t[i2]
            # pinion candidates beyond the mating flank's end (its tip or form circle) face no material
            covered = (t1 >= t2.min()) & (t1 <= t2.max())
            if np.count_nonzero(covered) < 5:
                raise InputError("contact zone: the mating flank covers fewer than 5 candidates (tip contact)")
            j = np.clip(np.searchsorted(t2, t1) - 1, 0, t2.size - 2)
            w = np.clip((t1 - t2[j]) / (t2[j + 1] - t2[j]), 0.0, 1.0)
            interp[i1[covered], i2[j[covered]]] = 1 - w[covered]
            interp[i1[covered], i2[j[covered] + 1]] = w[covered]
            self.truncated.append((not covered[0] or bool(t1[0] > -0.9 * self.zone * b),
                                   not covered[-1] or bool(t1[-1] < 0.9 * self.zone * b)))
            # exact involutes around the contact: pinion tangent angle tau0_1 + 2 pi k / z1, roll u
            span = 3 * self.zone * b
            # (roll parameters u > 0 only: below the base circle there is no involute and t would fold back)
            u1 = x / pair.rb1 + np.linspace(-1, 1, 4001) * span / max(x, 1e-9)
            u1 = u1[u1 > 1e-9]
            c1 = _flank_curve(self.c1, pair.rb1, self.tau0_1 + 2 * math.pi * k / pair.pinion.teeth, u1)
            k2 = -k if not pair.internal else k
            u2 = rho2 / pair.rb2 + np.linspace(-1, 1, 4001) * span / rho2
            u2 = u2[u2 > 1e-9]
            c2 = _flank_curve(self.c2, pair.rb2, self.tau0_2 + 2 * math.pi * k2 / pair.gear.teeth, u2)
            n_of_t, u_of_t = [], []
            for c, u in ((c1, u1), (c2, u2)):
                d = c - p[:, None]
                tc, nc = d.T @ self.et, d.T @ self.e
                o = np.argsort(tc)
                n_of_t.append(np.interp(t1, tc[o], nc[o]))
                u_of_t.append(np.interp(t1, tc[o], u[o]))     # roll parameter of the flank point at t
            g0[i1] = np.where(covered, n_of_t[1] - n_of_t[0], 1.0 * self.pair.pinion.module_mm)
            slip[i1] = u_of_t[0] - u_of_t[1]      # (v1 - v2)/(omega1 rb1) of each node's own flank points
            self.pair_slices.append(i1)
        self.interp = interp
        self.g0 = g0
        self.slip = slip
        self.sliding_sign = sliding_signs(slip, np.zeros(n1))
        self.c_ee = b1.c_ee + interp @ b2.c_ee @ interp.T
        self.c_et = b1.c_et + interp @ b2.c_et @ interp.T
        self.xi_of_candidate = np.array([self.points[ip][1] for ip in b1.cand_pair])
        self.n_dofs = b1.k.shape[0] + b2.k.shape[0]
        self._mortar(b1)

    def _mortar(self, b1):
        """Piecewise-linear pressure on the pinion flank, weak (mortar) gap at its element vertices.

        Node-wise contact on quadratic elements makes the corner and mid-side forces alternate (about
        1:1 instead of the 1:4:1 of a consistent load), so f_i/A_i zig-zags by +-40 %. Instead the
        unknowns are lambda_a = D_a p_a at the vertices a of the flank edges, with p linear on each
        edge; the nodal forces are the consistent F = W D^-1 lambda, W_ia = integral phi_i N_a ds, and
        the gap is enforced weakly, g_a = D_a^-1 sum_i W_ia g_i (D_a = sum_i W_ia, the tributary length).
        """
        n = b1.cand.size
        is_vert = b1.cand < b1.sector.mesh.p.shape[1]
        cols = np.flatnonzero(is_vert)
        wmat = np.zeros((n, cols.size))
        col_of = {int(c): j for j, c in enumerate(cols)}
        xg, wg = np.polynomial.legendre.leggauss(4)
        xs = 0.5 * (xg + 1)
        ws = 0.5 * wg
        phi = np.array([(1 - xs) * (1 - 2 * xs), 4 * xs * (1 - xs), xs * (2 * xs - 1)])
        lin = np.array([1 - xs, xs])
        pts = b1.scalar.doflocs[:, b1.cand]
        for i1 in self.pair_slices:
            for a in range(i1[0], i1[-1] - 1, 2):
                if not (is_vert[a] and not is_vert[a + 1] and is_vert[a + 2]):
                    raise InputError("contact zone: the flank nodes are not a chain of quadratic edges")
                h = np.hypot(*(pts[:, a + 2] - pts[:, a]))
                loc = h * np.einsum("iq,jq,q->ij", phi, lin, ws)   # (3 nodes, 2 vertices)
                for ii, node in enumerate((a, a + 1, a + 2)):
                    wmat[node, col_of[a]] += loc[ii, 0]
                    wmat[node, col_of[a + 2]] += loc[ii, 1]
        d = wmat.sum(axis=0)
        self.w_mortar, self.d_mortar = wmat, d
        wd = wmat / d[None, :]
        self.m_ee = wd.T @ self.c_ee @ wd
        self.m_et = wd.T @ self.c_et @ wd
        self.g0_v = wd.T @ self.g0
        self.vertex = cols
        # friction factor of each vertex: its own sliding sign, hat-averaged (fem/tooth_friction.py)
        self.sign_v = mortar_signs(pts, self.slip, cols, self.pair_slices)
        self.xi_v = self.xi_of_candidate[cols]
        self.pair_slices_v = [np.flatnonzero(np.isin(cols, i1)) for i1 in self.pair_slices]
        self.t_v = b1.t[cols]

    # -------------------------------------------------------------------------------- solve
    @_one_blas_thread
    def solve(self, load_n_mm: float, friction: float = 0.0, gap_offset_mm=None,
              pair_compliance_mm_per_n=None) -> ToothContactResult:
        """Contact under the normal load per face width ``load_n_mm`` (= input torque / (rb1 b)).

        gap_offset_mm (n_candidates,): material removed (wear) measured along e at the pinion candidates,
        added to the initial gap (both flanks' wear interpolated to the pinion candidates).
        pair_compliance_mm_per_n (n_pairs,): c_k, a gap growth c_k P_k of every candidate of pair k with its
        load P_k (an implicit wear increment over a cycle jump: rank-one blocks added to M).
        """
        t0 = time.perf_counter()
        pairs, f, p, te_um, iterations, load, mu = solve_contact(self, load_n_mm, friction, gap_offset_mm,
                                                                 pair_compliance_mm_per_n)
        return contact_result(self, pairs, f, p, te_um, iterations, load, mu, self.root_stress(f, mu), t0)

    def condensed(self) -> CondensedToothContact:
        """This position's contact operator alone (fem/tooth_condensed.py): solves as this model without
        the root stress, holding ~0.2 MB instead of the meshes, bases, stiffness and factorisation."""
        return CondensedToothContact(self)

    # -------------------------------------------------------------------------------- fields
    def displacement(self, name: str, f: np.ndarray, mu: float) -> np.ndarray:
        """Elastic displacement (local axes of the body's sector, clamped rim/cut faces) under the contact forces."""
        body = self.bodies[name]
        # tangential nodal forces consistent with the LCP's friction (mu s_a p_a at the vertices): f = W p
        p = np.linalg.lstsq(self.w_mortar, f, rcond=None)[0]
        q = mu * (self.w_mortar @ (self.sign_v * p))
        if name == "pinion":
            fn, ft = -f, -q
        else:
            fn, ft = self.interp.T @ f, self.interp.T @ q
        fx = fn * body.e_local[0] + ft * body.et_local[0]
        fy = fn * body.e_local[1] + ft * body.et_local[1]
        rhs = np.zeros(body.k.shape[0])
        rhs[2 * body.cand] += fx
        rhs[2 * body.cand + 1] += fy
        u = np.zeros(body.k.shape[0])
        u[body.free] = body.factor.solve(rhs[body.free])
        return u

    def root_stress(self, f: np.ndarray, mu: float) -> dict:
        """Maximum tensile (max principal, in-plane) stress [MPa] on the root fillets of each gear's teeth."""
        out = {}
        for name, body in self.bodies.items():
            u = self.displacement(name, f, mu)
            stress = plane_stress_mpa(self._fillet_basis(body).interpolate(u).grad, body.material)
            out[name] = float(max_principal_mpa(*stress).max())
        return out

    @staticmethod
    def _fillet_basis(body):
        """Vector P2 facet basis on the root-fillet facets of the loaded teeth (built once per body: the
        fillets do not depend on the load, and every solve reads the stress there)."""
        if body._fillet is None:
            from skfem import ElementTriP2, ElementVector, FacetBasis

            mesh = body.sector.mesh
            spec = body.spec
            bf = mesh.boundary_facets()
            mid = mesh.p[:, mesh.facets[:, bf]].mean(axis=1)
            r = np.hypot(*mid)
            lo, hi = sorted((spec.root_radius_mm, tooth_outline(spec).form_radius_mm))
            ang = np.arctan2(mid[1], mid[0])
            # the fillets of the loaded teeth only (half a pitch either side of their centre lines)
            loaded = np.zeros(bf.size, dtype=bool)
            for j in body.loaded_teeth:
                c = math.pi / 2 + 2 * math.pi * j / spec.teeth
                loaded |= np.abs(np.angle(np.exp(1j * (ang - c)))) < math.pi / spec.teeth
            fil = bf[(r >= lo - 1e-9 * spec.module_mm) & (r <= hi + 0.05 * spec.module_mm) & loaded]
            body._fillet = FacetBasis(mesh, ElementVector(ElementTriP2()), facets=fil, intorder=4)
        return body._fillet
