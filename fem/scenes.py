"""Scene builders shared by ``lifepredict fe contact`` and the wear processor.

Each builder returns a ``ContactScene``: the condensed ``ContactModel`` plus the Hertz reference
for the nominal load. (Layers name their scenes apart: ``ContactScene`` here, the wear run's inputs
``fem.wear_scenes.WearScene``, the gear drive ``lifepredict.gears.geometry.GearScene``.)
Sizes are relative to the Hertz contact size ``a`` (radius, or half width b
in plane strain) of the nominal load: ``mesh_size`` = element edge length in the refined zone / a.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from lifepredict.errors import PARAM_SLOT, InputError, require_positive
from lifepredict.physics.hertz import line_contact, sphere_on_flat
from lifepredict.physics.materials import Material, effective_modulus_mpa
from lifepredict.schema import CASE_RANGES

from fem.contact import CONDENSATION_CACHE, ContactModel
from fem.meshes import block_2d, block_3d, graded_coordinates, sphere_profile, symmetric_coordinates

SCENES = ("sphere-axi", "cylinder-2d", "pin-on-disc-3d", "ring-on-ring")


@dataclass
class ContactScene:
    """A built contact scene: the model, its Hertz reference and the sizes the mesh was made for."""

    name: str
    model: ContactModel
    hertz: object
    load_n: float
    contact_size_mm: float
    element_size_mm: float
    notes: str = ""


def _check_mesh_size(mesh_size: float) -> float:
    h = require_positive("mesh size", mesh_size, param="mesh_size")
    if h > 0.5:
        raise InputError(f"{PARAM_SLOT} {h:g} (element size / contact size) gives too few contact nodes; use <= 0.5",
                         param="mesh_size", spelled="mesh size")
    return h


def _pin_geometry(far_field: str, radius_mm: float):
    """(pin face profile, gap profile): half-space -> flat blocks with the profile as initial gap
    (exactly Hertz's idealisation); clamped test rig -> the pin face follows the real profile."""
    prof = sphere_profile(radius_mm)
    return (None, prof) if far_field == "half-space" else (prof, None)


def _hertz_scene(load_n: float, radius_mm: float, pin: Material, disc: Material, mesh_size: float, *,
                 line: bool) -> tuple:
    """(load, radius, relative mesh size, Hertz solution, its contact size a or b) of a sphere scene,
    or with ``line`` a cylinder scene per unit length (load in N/mm), checked: the contact must be
    small against the radius (a/R <= 0.2, the Hertz assumption the scene's reference rests on)."""
    unit, body, size, sym = ("N/mm", "cylinder", "half width", "b") if line else ("N", "sphere", "contact radius", "a")
    load = require_positive("load", load_n, unit)
    r = require_positive("radius", radius_mm, "mm")
    h_rel = _check_mesh_size(mesh_size)
    hz = (line_contact if line else sphere_on_flat)(load, r, effective_modulus_mpa(pin, disc))
    a = hz.b_mm if line else hz.a_mm
    if a > 0.2 * r:
        raise InputError(f"radius {r:g} mm is too small for load {load:g} {unit}: Hertz {size} {a:.3g} mm "
                         f"is not small against the {body} ({sym}/R = {a / r:.2f} > 0.2)")
    return load, r, h_rel, hz, a


def build_sphere_axi(load_n: float, radius_mm: float, pin: Material, disc: Material, *,
                     mesh_size: float = 0.05, zone: float = 1.25, domain: float = 40.0, growth: float = 1.25,
                     far_field: str = "half-space", friction: float = 0.0,
                     pin_wear: Callable | None = None, disc_wear: Callable | None = None,
                     cache=CONDENSATION_CACHE, depth_zone: float | None = None) -> ContactScene:
    """Sphere (pin) on flat (disc), axisymmetric, quadratic quadrilaterals (Q2, quadratic geometry).

    Refined zone (uniform elements ``mesh_size*a``) up to ``zone*a`` (the contact candidates) along
    the face and ``depth_zone*a`` deep (default ``zone/2``); blocks of width and height ``domain*a``
    graded by ``growth``. ``depth_zone=mesh_size`` (one fine layer, then graded) gives the same
    contact radius errors and smaller p_max errors than the default with half the nodes
    (benchmarks/bench_peers.py, hertz). far_field 'half-space': Boussinesq
    displacements on the truncated boundary (the Hertz setting); 'clamped': disc bottom fixed, pin top
    kept parallel, pin face on the real sphere (then the width is limited to 0.45 R).
    ``pin_wear`` / ``disc_wear``: callable(r) -> vertical wear depth [mm] carried by the geometry
    (worn-profile re-mesh): the pin face is raised, the disc face lowered by it.
    ``cache``: condensed bodies reused for scaled copies of a mesh (``fem.contact``); None: factorise.
    """
    load, r, h_rel, hz, a = _hertz_scene(load_n, radius_mm, pin, disc, mesh_size, line=False)
    face, gap = _pin_geometry(far_field, r)
    length = domain * a if far_field == "half-space" else min(domain * a, 0.45 * r)
    h = h_rel * a
    xs = graded_coordinates(h, zone * a, length, growth)
    depth = 0.5 * zone if depth_zone is None else require_positive("depth zone", depth_zone)
    zs = graded_coordinates(h, depth * a, length, growth)
    if pin_wear is not None:
        unworn = face
        face = (lambda x: pin_wear(x)) if unworn is None else (lambda x: unworn(x) + pin_wear(x))
    pin_mesh = block_2d(xs, zs, pin=True, profile=face, axis_at_zero=True)
    disc_mesh = block_2d(xs, zs, pin=False, axis_at_zero=True, profile=disc_wear)
    model = ContactModel(pin_mesh, disc_mesh, pin, disc, "axisymmetric", zone * a, far_field=far_field,
                         friction=friction, gap_profile=gap, cache=cache)
    return ContactScene("sphere-axi", model, hz, load, a, h)


def build_cylinder_2d(load_n_per_mm: float, radius_mm: float, pin: Material, disc: Material, *,
                      mesh_size: float = 0.05, zone: float = 1.3, domain: float = 100.0, growth: float = 1.25,
                      far_field: str = "half-space", friction: float = 0.0) -> ContactScene:
    """Cylinder (pin) on flat (disc) in plane strain; load per unit length [N/mm], sliding along +x.

    In 2D the half-space displacement is logarithmic (no finite value at infinity), so the
    'half-space' idealisation here is flat blocks (profile as initial gap) clamped at a large
    distance ``domain*b`` (bottom of the disc fixed, top of the pin kept flat and held laterally);
    pressure and half width converge as (b/L)^2, the approach depends on L (reported, no Hertz value).
    'clamped': the same supports with the pin face on the real cylinder (width limited to 0.45 R).
    """
    load, r, h_rel, hz, b = _hertz_scene(load_n_per_mm, radius_mm, pin, disc, mesh_size, line=True)
    face, gap = _pin_geometry(far_field, r)
    length = domain * b if far_field == "half-space" else min(domain * b, 0.45 * r)
    h = h_rel * b
    xs = symmetric_coordinates(h, zone * b, length, growth)
    zs = graded_coordinates(h, 0.5 * zone * b, length, growth)
    pin_mesh = block_2d(xs, zs, pin=True, profile=face)
    disc_mesh = block_2d(xs, zs, pin=False)
    model = ContactModel(pin_mesh, disc_mesh, pin, disc, "plane-strain", zone * b, far_field="clamped",
                         friction=friction, gap_profile=gap)
    return ContactScene("cylinder-2d", model, hz, load, b, h)


def build_pin_on_disc_3d(load_n: float, radius_mm: float, pin: Material, disc: Material, *,
                         mesh_size: float = 0.15, zone: float = 1.25, candidates: float = 1.5,
                         domain: float = 5.0, growth: float = 1.5,
                         far_field: str = "half-space", friction: float = 0.0, quadratic: bool = False,
                         disc_thickness_mm: float = 1.0, pin_height_mm: float | None = None,
                         pin_width_mm: float | None = None, cache=CONDENSATION_CACHE) -> ContactScene:
    """Pin-on-disc, 3D half model cut on the sliding plane y = 0 (theory §6.2); sliding along +x.

    'half-space' (default, the Hertz setting): flat blocks of size ``domain*a`` with the sphere profile
    as initial gap and Boussinesq + Cerruti displacements on the truncated boundary (Johnson eqs.
    3.19, 3.22), so the approach is that of distant points. 'clamped' (the test rig of theory §6.2): a slice
    of the disc around the track, thickness ``disc_thickness_mm`` with its bottom fixed, and the pin
    tip (face on the real sphere, half width ``pin_width_mm`` default 0.45 R, height ``pin_height_mm``,
    default the width) with its top kept parallel to the disc and held laterally. The disc slice has
    the same lateral size. A pin tip only a few contact radii high, held laterally at its top,
    produces a large spurious friction-induced pressure shift (docs/fe_contact.md): keep it ~R.
    Elements: trilinear hexahedra (Hex1, 2x2x2 Gauss) or Hex2 with ``quadratic``.
    """
    g = pin_on_disc_3d_grid(load_n, radius_mm, pin, disc, mesh_size=mesh_size, zone=zone, domain=domain,
                            growth=growth, far_field=far_field, disc_thickness_mm=disc_thickness_mm,
                            pin_height_mm=pin_height_mm, pin_width_mm=pin_width_mm)
    face, gap = _pin_geometry(far_field, radius_mm)
    pin_mesh = block_3d(g.xs, g.ys, g.zs_pin, pin=True, profile=face, quadratic=quadratic)
    disc_mesh = block_3d(g.xs, g.ys, g.zs_disc, pin=False, quadratic=quadratic)
    model = ContactModel(pin_mesh, disc_mesh, pin, disc, "3d", candidates * g.hertz.a_mm, far_field=far_field,
                         friction=friction, gap_profile=gap, load_fraction=0.5, cache=cache)
    return ContactScene("pin-on-disc-3d", model, g.hertz, load_n, g.hertz.a_mm, g.h_mm)


@dataclass(frozen=True)
class Grid3D:
    """The node coordinates of the pin-on-disc 3D blocks (x symmetric, y from the cut plane, z per body)."""
    hertz: object
    h_mm: float
    xs: np.ndarray
    ys: np.ndarray
    zs_pin: np.ndarray
    zs_disc: np.ndarray

    @property
    def nodes(self) -> int:
        """Vertices of both blocks (Hex1): what the memory of the build grows with."""
        return len(self.xs) * len(self.ys) * (len(self.zs_pin) + len(self.zs_disc))


def pin_on_disc_3d_grid(load_n: float, radius_mm: float, pin: Material, disc: Material, *,
                        mesh_size: float = 0.15, zone: float = 1.25, domain: float = 5.0, growth: float = 1.5,
                        far_field: str = "half-space", disc_thickness_mm: float = 1.0,
                        pin_height_mm: float | None = None, pin_width_mm: float | None = None) -> Grid3D:
    """The coordinates ``build_pin_on_disc_3d`` meshes, without building anything (microseconds), so
    that the node count of a run is known before its memory is spent: with the 'clamped' far field the
    blocks are ~R wide and graded down to the contact size, so their node count grows with log(R/a)
    per axis (a 1 nN load on a 0.794 mm pin: ~10^5 nodes, several GB), which no fixed size model sees."""
    load, r, h_rel, hz, a = _hertz_scene(load_n, radius_mm, pin, disc, mesh_size, line=False)
    h = h_rel * a
    if far_field == "half-space":
        width = domain * a
        pin_h = disc_h = width
    else:
        width = 0.45 * r if pin_width_mm is None else require_positive("pin width", pin_width_mm, "mm")
        if width >= r:
            raise InputError(f"pin width {width:g} mm must be smaller than the radius {r:g} mm")
        pin_h = width if pin_height_mm is None else require_positive("pin height", pin_height_mm, "mm")
        disc_h = require_positive("disc thickness", disc_thickness_mm, "mm")
    return Grid3D(hz, h, symmetric_coordinates(h, zone * a, width, growth),
                  graded_coordinates(h, zone * a, width, growth), graded_coordinates(h, 0.5 * zone * a, pin_h, growth),
                  graded_coordinates(h, 0.5 * zone * a, disc_h, growth))


@dataclass(frozen=True)
class RingGeometry:
    """The ring-on-ring test (theory §6.1, dissertation Fig. 5.1), one definition for the contact
    scene (``build_ring_on_ring``) and the wear scene (``fem.wear_scenes``, whose TOML keys override
    these defaults): an upper half ring (brass, section radius 3 mm) on a flat lower ring (steel,
    radii 5..15 mm) at mean radius 10 mm, 3000 N/mm^2 on the 6 mm wide top face. The lower ring
    thickness is not given: 5 mm is assumed.

    The upper ring section is the semicircle truncated at +-``flank_deg`` (80 deg): meshing it out to
    its zero-angle corners (x = +-R) puts a first-layer element under a nearly vertical face (0.02 mm
    thick, face rising 0.87 mm over its 0.13 mm width at mesh 0.05), whose Jacobian is so
    ill-conditioned that scikit-fem's isoparametric inverse map (``FacetBasis``) stalls at round-off
    above its absolute 1e-12 Newton tolerance (a re-mesh at mesh 0.05, tol 0.03 failed so).
    """

    mean_radius_mm: float = 10.0
    section_radius_mm: float = 3.0
    lower_inner_radius_mm: float = 5.0
    lower_outer_radius_mm: float = 15.0
    lower_thickness_mm: float = 5.0
    top_pressure_mpa: float = 3000.0
    flank_deg: float = 80.0

    @property
    def flank_mm(self) -> float:
        """Half width of the truncated upper ring section."""
        return self.section_radius_mm * math.sin(math.radians(self.flank_deg))

    @property
    def default_load_n(self) -> float:
        """Total normal force: top pressure x top face annulus (1.13e6 N for the defaults)."""
        r0 = self.mean_radius_mm - self.section_radius_mm
        r1 = self.mean_radius_mm + self.section_radius_mm
        return self.top_pressure_mpa * math.pi * (r1 * r1 - r0 * r0)

    def meshes(self, h_mm: float, zone_mm: float, growth: float = 1.25, pin_wear: Callable | None = None,
               disc_wear: Callable | None = None):
        """(pin, disc) ``BodyMesh``: elements ``h_mm`` up to ``zone_mm`` from the mean radius, graded
        by ``growth`` out to the flanks; the lower ring continues with the last step to its radii.
        ``pin_wear`` / ``disc_wear``: callable(x - mean radius) -> vertical wear depth carried by the
        geometry (worn-profile re-mesh): pin face raised, disc face lowered by it."""
        rm, rs, flank = self.mean_radius_mm, self.section_radius_mm, self.flank_mm
        half = graded_coordinates(h_mm, zone_mm, flank, growth)
        inner = np.concatenate([rm - half[:0:-1], rm + half])
        step = half[-1] - half[-2]
        g_in = graded_coordinates(step, 0.0, rm - flank - self.lower_inner_radius_mm, growth)
        g_out = graded_coordinates(step, 0.0, self.lower_outer_radius_mm - rm - flank, growth)
        xs_disc = np.concatenate([(rm - flank) - g_in[:0:-1], inner, (rm + flank) + g_out[1:]])
        zs_pin = graded_coordinates(h_mm, 0.5 * zone_mm, rs + 1.0, growth)
        zs_disc = graded_coordinates(h_mm, 0.5 * zone_mm, self.lower_thickness_mm, growth)
        circle = sphere_profile(rs)
        face = (lambda x: circle(x - rm) + pin_wear(x - rm)) if pin_wear is not None else \
            (lambda x: circle(x - rm))
        pin_mesh = block_2d(inner, zs_pin, pin=True, profile=face)
        disc_mesh = block_2d(xs_disc, zs_disc, pin=False,
                             profile=(lambda x: disc_wear(x - rm)) if disc_wear is not None else None)
        return pin_mesh, disc_mesh


RING = RingGeometry()
#: The smallest ring-on-ring node step, in ulps of the largest coordinate (``build_ring_on_ring``).
_RING_MIN_STEP_ULPS = 2.0**20


def build_ring_on_ring(load_n: float | None, pin: Material, disc: Material, *, radius_mm: float | None = None,
                       mesh_size: float = 0.05, zone: float = 1.3, growth: float = 1.25,
                       friction: float = 0.0, geometry: RingGeometry = RING,
                       cache=CONDENSATION_CACHE) -> ContactScene:
    """Ring-on-ring, axisymmetric (theory §6.1, ``RingGeometry``): upper half ring (pin) on a flat
    lower ring (disc).

    load_n: total normal force on the whole ring [N] (default: 3000 MPa on the 6 mm top face,
    1.13e6 N). ``radius_mm``: section radius (default the geometry's 3 mm). The upper ring
    section is truncated at +-80 deg (``RingGeometry``); its top is kept flat (rigid approach)
    instead of carrying a uniform pressure -- same resultant, differences only near the top, 4 mm
    from the contact. Lower ring bottom fixed. Reference: Hertz line contact with the load per
    circumference F/(2 pi r_mean) (the contact is 1.9 mm wide, b/R = 0.31, so this is the theory's
    'Hertzian-like' initial state rather than a strict validation).
    Friction acts circumferentially and does not couple with the axisymmetric normal problem.
    """
    load = geometry.default_load_n if load_n is None else require_positive("load", load_n, "N")
    rs = geometry.section_radius_mm if radius_mm is None else require_positive("radius", radius_mm, "mm")
    geom = replace(geometry, section_radius_mm=rs)
    h_rel = _check_mesh_size(mesh_size)
    if rs > 0.5 * (geom.lower_outer_radius_mm - geom.lower_inner_radius_mm):
        raise InputError(f"radius {rs:g} mm: the upper ring section does not fit on the lower ring "
                         f"(radii {geom.lower_inner_radius_mm:g}..{geom.lower_outer_radius_mm:g} mm)")
    circumference = 2.0 * math.pi * geom.mean_radius_mm
    per_length = load / circumference
    floor = CASE_RANGES["load_n"].lo
    if per_length < floor:
        # the reference is a line contact of load per circumference: its range (lifepredict.schema,
        # >= 1 nN, below it adhesion dominates) is a floor on the ring load, named in the ring's terms
        raise InputError(f"{PARAM_SLOT} {load:g} N is below the ring-on-ring limit {floor * circumference:.3g} N: over the "
                         f"{circumference:.4g} mm mean circumference it is {per_length:.3g} N/mm, below the "
                         f"line-contact range (>= {floor:g} N/mm)", param="load_n")
    hz = line_contact(per_length, rs, effective_modulus_mpa(pin, disc))
    b = hz.b_mm
    h_min = _RING_MIN_STEP_ULPS * np.finfo(float).eps * geom.lower_outer_radius_mm
    if 0.5 * h_rel * b < h_min:
        # The ring's nodes sit up to lower_outer_radius_mm (15 mm) off the axis, so a node step carries
        # only step / ulp(15 mm) of resolution: below 2^20 ulps (1e-6 relative: the element geometry, the
        # gap profile and the tolerances that pair and find the face nodes) the mesh is round-off, not
        # the contact. b ~ sqrt(load): the smallest load that keeps the step is load (h_min / step)^2.
        need = load * (h_min / (0.5 * h_rel * b)) ** 2
        raise InputError(f"{PARAM_SLOT} {load:g} N on the ring section radius {rs:g} mm (Ec "
                         f"{effective_modulus_mpa(pin, disc):.4g} MPa) at mesh size {h_rel:g}: Hertz half width "
                         f"{b:.3g} mm, node step {0.5 * h_rel * b:.3g} mm below the {h_min:.3g} mm that floating point "
                         f"resolves {geom.lower_outer_radius_mm:g} mm off the axis; the ring needs {PARAM_SLOT} >= {need:.3g} N "
                         "(or a larger mesh size)", param="load_n")
    if zone * b > 0.8 * rs:
        raise InputError(f"load {load:g} N: Hertz half width {b:.3g} mm is too large for the ring section "
                         f"radius {rs:g} mm")
    h = h_rel * b
    pin_mesh, disc_mesh = geom.meshes(h, zone * b, growth)
    model = ContactModel(pin_mesh, disc_mesh, pin, disc, "axisymmetric", zone * b, far_field="clamped",
                         friction=friction, center_mm=[geom.mean_radius_mm], cache=cache)
    return ContactScene("ring-on-ring", model, hz, load, b, h,
                        notes=f"lower ring thickness {geom.lower_thickness_mm:g} mm assumed; top of the upper "
                              "ring kept flat")
