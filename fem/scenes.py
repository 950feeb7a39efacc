"""Scene builders shared by ``lifepredict fe contact`` and the wear processor.

Each builder returns a ``Scene``: the condensed ``ContactModel`` plus the Hertz reference for
the nominal load. Sizes are relative to the Hertz contact size ``a`` (radius, or half width b
in plane strain) of the nominal load: ``mesh_size`` = element edge length in the refined zone / a.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from lifepredict.errors import InputError, require_positive
from lifepredict.physics.hertz import line_contact, sphere_on_flat
from lifepredict.physics.materials import Material, effective_modulus_mpa

from fem.contact import ContactModel
from fem.meshes import block_2d, block_3d, graded_coordinates, sphere_profile, symmetric_coordinates

SCENES = ("sphere-axi", "cylinder-2d", "pin-on-disc-3d", "ring-on-ring")


@dataclass
class Scene:
    name: str
    model: ContactModel
    hertz: object
    load_n: float
    contact_size_mm: float
    element_size_mm: float
    notes: str = ""


def _check_mesh_size(mesh_size: float) -> float:
    h = require_positive("mesh size", mesh_size)
    if h > 0.5:
        raise InputError(f"mesh size {h:g} (element size / contact size) gives too few contact nodes; use <= 0.5")
    return h


def _pin_geometry(far_field: str, radius_mm: float):
    """(pin face profile, gap profile): half-space -> flat blocks with the profile as initial gap
    (exactly Hertz's idealisation); clamped test rig -> the pin face follows the real profile."""
    prof = sphere_profile(radius_mm)
    return (None, prof) if far_field == "half-space" else (prof, None)


def build_sphere_axi(load_n: float, radius_mm: float, pin: Material, disc: Material, *,
                     mesh_size: float = 0.05, zone: float = 1.25, domain: float = 40.0, growth: float = 1.25,
                     far_field: str = "half-space", friction: float = 0.0,
                     pin_wear: Callable | None = None, disc_wear: Callable | None = None) -> Scene:
    """Sphere (pin) on flat (disc), axisymmetric, quadratic quadrilaterals (Q2, quadratic geometry).

    Refined zone (uniform elements ``mesh_size*a``) up to ``zone*a`` (the contact candidates);
    blocks of width and height ``domain*a`` graded by ``growth``. far_field 'half-space': Boussinesq
    displacements on the truncated boundary (the Hertz setting); 'clamped': disc bottom fixed, pin top
    kept parallel, pin face on the real sphere (then the width is limited to 0.45 R).
    ``pin_wear`` / ``disc_wear``: callable(r) -> vertical wear depth [mm] carried by the geometry
    (worn-profile re-mesh): the pin face is raised, the disc face lowered by it.
    """
    load = require_positive("load", load_n, "N")
    r = require_positive("radius", radius_mm, "mm")
    h_rel = _check_mesh_size(mesh_size)
    hz = sphere_on_flat(load, r, effective_modulus_mpa(pin, disc))
    a = hz.a_mm
    if a > 0.2 * r:
        raise InputError(f"radius {r:g} mm is too small for load {load:g} N: Hertz contact radius {a:.3g} mm "
                         f"is not small against the sphere (a/R = {a / r:.2f} > 0.2)")
    face, gap = _pin_geometry(far_field, r)
    length = domain * a if far_field == "half-space" else min(domain * a, 0.45 * r)
    h = h_rel * a
    xs = graded_coordinates(h, zone * a, length, growth)
    zs = graded_coordinates(h, 0.5 * zone * a, length, growth)
    if pin_wear is not None:
        unworn = face
        face = (lambda x: pin_wear(x)) if unworn is None else (lambda x: unworn(x) + pin_wear(x))
    pin_mesh = block_2d(xs, zs, pin=True, profile=face, axis_at_zero=True)
    disc_mesh = block_2d(xs, zs, pin=False, axis_at_zero=True, profile=disc_wear)
    model = ContactModel(pin_mesh, disc_mesh, pin, disc, "axisymmetric", zone * a, far_field=far_field,
                         friction=friction, gap_profile=gap)
    return Scene("sphere-axi", model, hz, load, a, h)


def build_cylinder_2d(load_n_per_mm: float, radius_mm: float, pin: Material, disc: Material, *,
                      mesh_size: float = 0.05, zone: float = 1.3, domain: float = 100.0, growth: float = 1.25,
                      far_field: str = "half-space", friction: float = 0.0) -> Scene:
    """Cylinder (pin) on flat (disc) in plane strain; load per unit length [N/mm], sliding along +x.

    In 2D the half-space displacement is logarithmic (no finite value at infinity), so the
    'half-space' idealisation here is flat blocks (profile as initial gap) clamped at a large
    distance ``domain*b`` (bottom of the disc fixed, top of the pin kept flat and held laterally);
    pressure and half width converge as (b/L)^2, the approach depends on L (reported, no Hertz value).
    'clamped': the same supports with the pin face on the real cylinder (width limited to 0.45 R).
    """
    load = require_positive("load", load_n_per_mm, "N/mm")
    r = require_positive("radius", radius_mm, "mm")
    h_rel = _check_mesh_size(mesh_size)
    hz = line_contact(load, r, effective_modulus_mpa(pin, disc))
    b = hz.b_mm
    if b > 0.2 * r:
        raise InputError(f"radius {r:g} mm is too small for load {load:g} N/mm: Hertz half width {b:.3g} mm "
                         f"is not small against the cylinder (b/R = {b / r:.2f} > 0.2)")
    face, gap = _pin_geometry(far_field, r)
    length = domain * b if far_field == "half-space" else min(domain * b, 0.45 * r)
    h = h_rel * b
    xs = symmetric_coordinates(h, zone * b, length, growth)
    zs = graded_coordinates(h, 0.5 * zone * b, length, growth)
    pin_mesh = block_2d(xs, zs, pin=True, profile=face)
    disc_mesh = block_2d(xs, zs, pin=False)
    model = ContactModel(pin_mesh, disc_mesh, pin, disc, "plane-strain", zone * b, far_field="clamped",
                         friction=friction, gap_profile=gap)
    return Scene("cylinder-2d", model, hz, load, b, h)


def build_pin_on_disc_3d(load_n: float, radius_mm: float, pin: Material, disc: Material, *,
                         mesh_size: float = 0.15, zone: float = 1.25, candidates: float = 1.5,
                         domain: float = 5.0, growth: float = 1.5,
                         far_field: str = "half-space", friction: float = 0.0, quadratic: bool = False,
                         disc_thickness_mm: float = 1.0, pin_height_mm: float | None = None,
                         pin_width_mm: float | None = None) -> Scene:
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
    load = require_positive("load", load_n, "N")
    r = require_positive("radius", radius_mm, "mm")
    h_rel = _check_mesh_size(mesh_size)
    hz = sphere_on_flat(load, r, effective_modulus_mpa(pin, disc))
    a = hz.a_mm
    if a > 0.2 * r:
        raise InputError(f"radius {r:g} mm is too small for load {load:g} N: Hertz contact radius {a:.3g} mm "
                         f"is not small against the sphere (a/R = {a / r:.2f} > 0.2)")
    face, gap = _pin_geometry(far_field, r)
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
    xs = symmetric_coordinates(h, zone * a, width, growth)
    ys = graded_coordinates(h, zone * a, width, growth)
    pin_mesh = block_3d(xs, ys, graded_coordinates(h, 0.5 * zone * a, pin_h, growth), pin=True, profile=face,
                        quadratic=quadratic)
    disc_mesh = block_3d(xs, ys, graded_coordinates(h, 0.5 * zone * a, disc_h, growth), pin=False,
                         quadratic=quadratic)
    model = ContactModel(pin_mesh, disc_mesh, pin, disc, "3d", candidates * a, far_field=far_field,
                         friction=friction, gap_profile=gap, load_fraction=0.5)
    return Scene("pin-on-disc-3d", model, hz, load, a, h)


# theory §6.1 defaults (dissertation Fig. 5.1): brass half ring of section radius 3 mm on a flat steel
# ring spanning radii 5..15 mm, contact at r = 10 mm, 3000 N/mm^2 on the 6 mm wide top face,
# i.e. 18 000 N per mm of circumference. The lower ring thickness is not given: 5 mm is assumed.
RING_MEAN_RADIUS_MM = 10.0
RING_SECTION_RADIUS_MM = 3.0
RING_INNER_MM, RING_OUTER_MM = 5.0, 15.0
RING_THICKNESS_MM = 5.0
RING_TOP_PRESSURE_MPA = 3000.0
RING_DEFAULT_LOAD_N = RING_TOP_PRESSURE_MPA * 2.0 * RING_SECTION_RADIUS_MM * 2.0 * math.pi * RING_MEAN_RADIUS_MM


def build_ring_on_ring(load_n: float | None, pin: Material, disc: Material, *, radius_mm: float | None = None,
                       mesh_size: float = 0.05, zone: float = 1.3, growth: float = 1.25,
                       friction: float = 0.0) -> Scene:
    """Ring-on-ring, axisymmetric (theory §6.1): upper half ring (pin) on a flat lower ring (disc).

    load_n: total normal force on the whole ring [N] (default: 3000 MPa on the 6 mm top face,
    1.13e6 N). The upper ring section is the semicircle truncated at +-80 deg (vertical flanks
    0.52 mm high: a quadrilateral mesh cannot end in the semicircle's zero-angle corners); its top is
    kept flat (rigid approach) instead of carrying a uniform pressure -- same resultant, differences
    only near the top, 3 mm from the contact. Lower ring bottom fixed. Reference: Hertz line contact
    with the load per circumference F/(2 pi r_mean) (the contact is 1.9 mm wide, b/R = 0.31, so
    this is the the theory's 'Hertzian-like' initial state rather than a strict validation).
    Friction acts circumferentially and does not couple with the axisymmetric normal problem.
    """
    load = RING_DEFAULT_LOAD_N if load_n is None else require_positive("load", load_n, "N")
    rs = RING_SECTION_RADIUS_MM if radius_mm is None else require_positive("radius", radius_mm, "mm")
    h_rel = _check_mesh_size(mesh_size)
    if rs > 0.5 * (RING_OUTER_MM - RING_INNER_MM):
        raise InputError(f"radius {rs:g} mm: the upper ring section does not fit on the lower ring "
                         f"(radii {RING_INNER_MM:g}..{RING_OUTER_MM:g} mm)")
    per_length = load / (2.0 * math.pi * RING_MEAN_RADIUS_MM)
    hz = line_contact(per_length, rs, effective_modulus_mpa(pin, disc))
    b = hz.b_mm
    if zone * b > 0.8 * rs:
        raise InputError(f"load {load:g} N: Hertz half width {b:.3g} mm is too large for the ring section "
                         f"radius {rs:g} mm")
    h = h_rel * b
    half = 0.5 * (RING_OUTER_MM - RING_INNER_MM)
    xs_disc = RING_MEAN_RADIUS_MM + symmetric_coordinates(h, zone * b, half, growth)
    flank = rs * math.sin(math.radians(80.0))
    xs_pin = xs_disc[np.abs(xs_disc - RING_MEAN_RADIUS_MM) <= flank + 1e-12]
    circle = sphere_profile(rs)
    pin_mesh = block_2d(xs_pin, graded_coordinates(h, 0.5 * zone * b, rs, growth), pin=True,
                        profile=lambda r: circle(r - RING_MEAN_RADIUS_MM))
    disc_mesh = block_2d(xs_disc, graded_coordinates(h, 0.5 * zone * b, RING_THICKNESS_MM, growth), pin=False)
    model = ContactModel(pin_mesh, disc_mesh, pin, disc, "axisymmetric", zone * b, far_field="clamped",
                         friction=friction, center_mm=[RING_MEAN_RADIUS_MM])
    return Scene("ring-on-ring", model, hz, load, b, h,
                 notes="lower ring thickness 5 mm assumed; top of the upper ring kept flat")
