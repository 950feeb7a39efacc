"""FE path for gears: plane-strain tooth-pair contact at one mesh position.

At a mesh position the two flanks are, to the order of the Hertz band, two cylinders of
radii rho1 and rho2 (rho2 concave for a ring); Hertz theory and the FE model both reduce
that to the equivalent cylinder R (1/R = 1/rho1 +- 1/rho2) on a flat with the two real
materials. ``fe_contact_at_mesh`` solves that with the plane-strain cylinder-on-flat scene
of ``fem.scenes`` (condensed active-set contact) and returns the FE and Hertz pressures.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lifepredict.errors import PARAM_SLOT, InputError, require_positive
from lifepredict.physics.materials import Material


@dataclass(frozen=True)
class EquivalentCylinders:
    """The contact of one tooth pair at one mesh position.

    ``radius1_mm``/``radius2_mm``: flank radii of curvature (radius2 < 0 for a concave ring
    flank); ``load_n_mm``: normal load per face width [N/mm].
    """

    radius1_mm: float
    radius2_mm: float
    load_n_mm: float
    material1: Material
    material2: Material

    @property
    def equivalent_radius_mm(self) -> float:
        inv = 1.0 / self.radius1_mm + 1.0 / self.radius2_mm
        if inv <= 0:
            raise InputError("equivalent radius: the concave flank is not larger than the convex one")
        return 1.0 / inv


@dataclass
class GearFEResult:
    p_max_fe_mpa: float
    p_max_hertz_mpa: float
    half_width_fe_mm: float
    half_width_hertz_mm: float
    solve_seconds: float


def fe_contact_at_mesh(pair: EquivalentCylinders, mesh_size: float = 0.1) -> GearFEResult:
    """Plane-strain FE contact of the equivalent cylinder pair (``fem.scenes.build_cylinder_2d``)."""
    require_positive("radius1_mm", pair.radius1_mm, "mm")
    require_positive("load_n_mm", pair.load_n_mm, "N/mm")
    try:
        from fem.scenes import build_cylinder_2d
    except ImportError as exc:  # the FE core is optional at run time
        raise InputError(f"FE gear path needs fem plane-strain contact ({exc})") from None
    scene = build_cylinder_2d(pair.load_n_mm, pair.equivalent_radius_mm, pair.material1, pair.material2,
                              mesh_size=mesh_size)
    res = scene.model.solve(pair.load_n_mm)
    p = max(float(res.pressure_pin_mpa.max()), float(res.pressure_disc_mpa.max()))
    return GearFEResult(p, scene.hertz.p_max_mpa, float(res.contact_radius_mm), scene.hertz.b_mm,
                        float(res.solve_seconds))


# ------------------------------------------------------------------------------------ tooth-pair FE
def tooth_specs(scene, stage) -> tuple:
    """fem.gear_mesh.ToothSpec of the two gears of ``stage`` (tip radii from the validated geometry).

    Root radii from the basic rack (ISO 53 A, dedendum 1.25 m): external r - (1.25 - x) m, ring
    r + (1.25 + x) m (KHK sign of the internal profile shift, as in ``geometry``).
    """
    from fem.gear_mesh import ToothSpec

    m, alpha = scene.module_mm, scene.pressure_angle_deg
    out = []
    for gear, tip in ((stage.gear1, stage.geometry.ra1_mm), (stage.gear2, stage.geometry.ra2_mm)):
        r = m * gear.teeth / 2.0
        root = r + (1.25 + gear.profile_shift) * m if gear.internal else r - (1.25 - gear.profile_shift) * m
        out.append(ToothSpec(m, gear.teeth, gear.profile_shift, alpha, tip, root, internal=gear.internal))
    return tuple(out)


def tooth_mesh_refusal(scene, stage) -> str | None:
    """None if ``fem.gear_mesh`` can mesh both teeth of ``stage``, else why not. The basic rack's root fillet
    must fit beside the neighbouring tooth, which a high pressure angle on a small gear can break although
    the scene's geometry checks pass."""
    from fem.gear_mesh import tooth_outline

    try:
        for spec in tooth_specs(scene, stage):
            tooth_outline(spec)
    except InputError as exc:
        return str(exc)
    return None


def tooth_pair(scene, stage):
    """fem.tooth_contact.ToothPair of one mesh stage of a gear scene."""
    from fem.tooth_contact import ToothPair

    s1, s2 = tooth_specs(scene, stage)
    g = stage.geometry
    return ToothPair(s1, s2, stage.gear1.material, stage.gear2.material, g.center_distance_mm,
                     g.operating_pressure_angle_rad)


def find_stage(scene, name: str | None):
    """The stage called ``name`` (default: the first); InputError listing the names otherwise."""
    if name is None:
        return scene.stages[0]
    for st in scene.stages:
        if st.name == name:
            return st
    raise InputError(f"{PARAM_SLOT} {name!r} is not in the scene; choose one of {', '.join(s.name for s in scene.stages)}",
                     param="stage")


def position_from(stage, roll_angle_deg: float | None = None, position_mm: float | None = None) -> float:
    """xi [mm] on the line of action from T1: given directly, or as the pinion's involute roll angle
    (xi = rb1 * roll angle: the roll angle of the involute of gear 1 at the contact point)."""
    if (roll_angle_deg is None) == (position_mm is None):
        raise InputError("give exactly one of roll_angle_deg or position_mm")
    g = stage.geometry
    xi = position_mm if position_mm is not None else g.rb1_mm * math.radians(roll_angle_deg)
    if not g.xi_start_mm - 1e-9 <= xi <= g.xi_end_mm + 1e-9:
        lo, hi = g.xi_start_mm, g.xi_end_mm
        raise InputError(f"position {xi:.6g} mm is outside the path of contact {lo:.6g}..{hi:.6g} mm "
                         f"(roll angle {math.degrees(lo / g.rb1_mm):.4g}..{math.degrees(hi / g.rb1_mm):.4g} deg)",
                         param="position_mm")
    return float(xi)


def tooth_contact(scene, stage_name: str | None = None, *, roll_angle_deg: float | None = None,
                  position_mm: float | None = None, friction: float = 0.0, **options):
    """Plane-strain FE of the real tooth pair of one stage at one mesh position, under the stage's load.

    Returns (model, result, stage, xi). See fem/tooth_contact.py for the model and docs/gears.md.
    """
    from fem.tooth_contact import ToothContactModel

    stage = find_stage(scene, stage_name)
    xi = position_from(stage, roll_angle_deg, position_mm)
    model = ToothContactModel(tooth_pair(scene, stage), xi, stage.load_n_mm, **options)
    res = model.solve(stage.load_n_mm, friction=friction)
    return model, res, stage, xi
