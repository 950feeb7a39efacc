"""The tooth pair of the FE (fem/tooth_contact.py) and its results: plain numbers, no gear-scene import.

``ToothPair``: the two ``fem.gear_mesh.ToothSpec`` with their materials and the operating centre
distance / pressure angle; its path-of-contact quantities (xi from T1 along the line of action, as
in lifepredict.gears.contact) are those of lifepredict.physics.gear_geometry, the one copy.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lifepredict.physics import gear_geometry as gg
from lifepredict.physics.materials import Material, effective_modulus_mpa

from fem.gear_mesh import ToothSpec


@dataclass(frozen=True)
class ToothPair:
    """A spur mesh for the FE: gear 1 (pinion, external) with gear 2 (external or ring)."""

    pinion: ToothSpec
    gear: ToothSpec
    pinion_material: Material
    gear_material: Material
    center_distance_mm: float
    working_pressure_angle_rad: float

    @property
    def internal(self) -> bool:
        return self.gear.internal

    @property
    def rb1(self) -> float:
        return self.pinion.base_radius_mm

    @property
    def rb2(self) -> float:
        return self.gear.base_radius_mm

    # the path-of-contact formulas: lifepredict.physics.gear_geometry (as lifepredict.gears.contact)
    @property
    def line_length_mm(self) -> float:
        return gg.line_of_action_mm(self.center_distance_mm, self.working_pressure_angle_rad)

    @property
    def base_pitch_mm(self) -> float:
        return gg.base_pitch_mm(self.pinion.module_mm, self.pinion.alpha)

    @property
    def xi_pitch_mm(self) -> float:
        return gg.pitch_point_xi_mm(self.rb1, self.working_pressure_angle_rad)

    @property
    def xi_start_mm(self) -> float:
        return gg.contact_start_xi_mm(self.gear.tip_radius_mm, self.rb2, self.line_length_mm, self.internal)

    @property
    def xi_end_mm(self) -> float:
        return gg.contact_end_xi_mm(self.pinion.tip_radius_mm, self.rb1)

    def rho2_mm(self, xi):
        return gg.mating_radius_mm(xi, self.line_length_mm, self.internal)

    @property
    def ec_mpa(self) -> float:
        return effective_modulus_mpa(self.pinion_material, self.gear_material)

    def engaged(self, xi_mm: float) -> list[tuple[int, float]]:
        """(k, xi_k) of the pairs in contact when the reference pair (k = 0) is at xi (xi_k = xi + k p_b)."""
        tol = 1e-9 * self.base_pitch_mm
        out = []
        for k in range(-4, 5):
            x = xi_mm + k * self.base_pitch_mm
            if self.xi_start_mm - tol <= x <= self.xi_end_mm + tol:
                out.append((k, x))
        return out


@dataclass
class PairContact:
    """One engaged tooth pair: tangent coordinate t [mm] of the pinion candidates, pressure, gap, force."""

    k: int
    xi_mm: float
    t_mm: np.ndarray
    pressure_mpa: np.ndarray
    gap_mm: np.ndarray
    load_n_mm: float
    max_pressure_mpa: float
    half_width_mm: float
    edges_mm: tuple
    sliding_sign: float
    radius1_mm: float
    radius2_mm: float


@dataclass
class ToothContactResult:
    xi_mm: float
    load_n_mm: float
    friction: float
    pairs: list
    transmission_error_um: float
    mesh_stiffness_n_mm_um: float
    root_stress_mpa: dict
    max_pressure_mpa: float
    contact_half_width_mm: float
    n_dofs: int
    iterations: int
    wall_s: float
    bodies: dict = field(default_factory=dict)

    @property
    def load_share(self) -> list:
        """Normal load of each engaged pair over the total normal load (sums to 1; without friction the
        total is the nominal P' = T/(rb1 b), with friction the torque balance shifts it by mu xi/rb1)."""
        total = sum(p.load_n_mm for p in self.pairs)
        return [p.load_n_mm / total for p in self.pairs]
