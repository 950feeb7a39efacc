"""FE path for gears: plane-strain tooth-pair contact at one mesh position.

At a mesh position the two flanks are, to the order of the Hertz band, two cylinders of
radii rho1 and rho2 (rho2 concave for a ring); Hertz theory and the FE model both reduce
that to the equivalent cylinder R (1/R = 1/rho1 +- 1/rho2) on a flat with the two real
materials. ``fe_contact_at_mesh`` solves that with the plane-strain cylinder-on-flat scene
of ``fem.scenes`` (condensed active-set contact) and returns the FE and Hertz pressures.
"""
from __future__ import annotations

from dataclasses import dataclass

from lifepredict.errors import InputError, require_positive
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
                        float(getattr(res, "solve_seconds", float("nan"))))
