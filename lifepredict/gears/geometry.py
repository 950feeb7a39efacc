"""Gear scenes: involute spur pairs (external, internal) and planetary stages from TOML.

Geometry follows the usual involute relations (e.g. KHK "Gear technical reference",
Niemann/Winter vol. II), with module m, reference pressure angle alpha, teeth z and
profile shift coefficients x:
  r = m z / 2, rb = r cos(alpha), p_b = pi m cos(alpha)
  external pair: inv(alpha_w) = inv(alpha) + 2 tan(alpha) (x1 + x2)/(z1 + z2),
                 a_w = m (z1 + z2) cos(alpha) / (2 cos(alpha_w)),  ra = r + m (1 + x)
  internal pair: inv(alpha_w) = inv(alpha) + 2 tan(alpha) (x2 - x1)/(z2 - z1),
                 a_w = m (z2 - z1) cos(alpha) / (2 cos(alpha_w)),  ra2 = r2 - m (1 - x2)
Tip radii carry no tip shortening (assumption, stated in every report). The formulas are
those of ``lifepredict.physics.gear_geometry`` (the one copy, shared with fem's tooth meshes);
``involute`` and ``inverse_involute`` are re-exported from there. The pressure angle's range is
checked once, by the scene schema (``lifepredict.schema.GEAR_SCENE``), not again here.
Validation raises ``InputError`` naming the parameter: contact ratio > 1, no rack
undercut (x >= 1 - z sin^2(alpha)/2), no involute interference (the mating tip must
meet the flank above its base circle), no pointed tips, and for planetary stages
equal centre distances (z_ring = z_sun + 2 z_planet when unshifted), the assembly
condition (z_sun + z_ring)/N integer and no clash of neighbouring planets.

Loads and speeds: the input torque acts on the pinion (pair) or the sun (planetary,
ring fixed, carrier output). In a planetary stage the N planets share the sun
torque equally (ideal load sharing: assumption), and the planet's moment balance
makes the normal force of its ring mesh equal to that of its sun mesh. Kinematics
are evaluated in the carrier frame, where all axes are fixed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from lifepredict.errors import InputError, require_nonnegative, require_positive
from lifepredict.gears.contact import MeshGeometry
from lifepredict.physics.gear_geometry import involute, inverse_involute  # noqa: F401  (re-exported)
from lifepredict.physics.gear_geometry import (base_pitch_mm, base_radius_mm, half_tooth_angle, operating_mesh,
                                               tip_radius_mm, undercut_min_shift)
from lifepredict.physics.hertz import line_half_width_mm
from lifepredict.physics.materials import Material, effective_modulus_mpa, get_material, resolve_material

# ISO 6336-1 single tooth pair stiffness for solid steel spur gears, c' ~ 14 N/(mm um),
# scaled with the combined modulus for other materials (assumption: same tooth shape).
ISO_STEEL_MESH_STIFFNESS_N_MM2 = 14.0e3
_ISO_STEEL = Material("steel (ISO 6336)", 206000.0, 0.3, "ISO 6336-1")
STEEL_PAIR_EC_MPA = effective_modulus_mpa(_ISO_STEEL, _ISO_STEEL)


@dataclass(frozen=True)
class Gear:
    """One gear: ``teeth``, ``profile_shift`` (x), ``material``; ``internal`` for a ring."""

    name: str
    teeth: int
    profile_shift: float
    material: Material
    internal: bool = False


@dataclass(frozen=True)
class MeshStage:
    """One mesh of the scene, with its loads and speeds. Gear 1 is the external gear.

    ``load_n_mm``: normal load of the mesh per face width [N/mm]; ``omega1_rad_s``: gear 1
    angular speed in the frame with fixed axes; ``meshes_per_input_rev1``/``2``: how many
    times one tooth flank of gear 1 / gear 2 goes through this mesh per input revolution;
    ``multiplicity``: identical meshes in the stage (N planets); ``friction``: the tooth pair's Coulomb
    friction coefficient (``operation.friction``, 0 if the scene gives none), in the torque balance that
    sets the pairs' normal loads (``contact.friction_torque_factor``) of the fast model and the FE.
    """

    name: str
    gear1: Gear
    gear2: Gear
    geometry: MeshGeometry
    ec_mpa: float
    load_n_mm: float
    omega1_rad_s: float
    meshes_per_input_rev1: float
    meshes_per_input_rev2: float
    flank1: str
    flank2: str
    mesh_stiffness_n_mm2: float
    multiplicity: int = 1
    friction: float = 0.0


@dataclass(frozen=True)
class DutyBin:
    """One ``[[duty]]`` bin (docs/gears.md "Duty cycles"): input torque and speed, the share of the
    operating time, and the drive ``direction`` ("reverse": the other flank of every tooth is loaded)."""

    input_torque_n_mm: float
    input_speed_rpm: float
    time_share: float
    direction: str = "forward"


@dataclass(frozen=True)
class GearScene:
    kind: str
    module_mm: float
    pressure_angle_deg: float
    face_width_mm: float
    gears: dict
    stages: tuple
    input_torque_n_mm: float
    input_speed_rpm: float
    allowable_wear_mm: float
    hours_per_day: float | None = None
    friction: float | None = None
    friction_std: float = 0.0
    planets: int | None = None
    source: str = ""
    assumptions: tuple = field(default_factory=tuple)
    fe_positions: int | None = None   # [fe] positions: FE flank wear positions per base pitch (None: default)
    duty: tuple = ()                  # [[duty]] bins (DutyBin); empty: [operation] is the one bin
    requirements: dict = field(default_factory=dict)   # [requirements] as checked (lifepredict.schema)

    @property
    def input_omega_rad_s(self) -> float:
        return 2.0 * math.pi * self.input_speed_rpm / 60.0

    def hours_for_revolutions(self, revolutions: float) -> float:
        return revolutions / (self.input_speed_rpm * 60.0)


def _tip_radius(gear: Gear, m: float) -> float:
    return tip_radius_mm(m, gear.teeth, gear.profile_shift, gear.internal)


def _check_external_gear(gear: Gear, m: float, alpha: float) -> None:
    """Rack undercut and pointed tip checks for an external gear."""
    x_min = undercut_min_shift(gear.teeth, alpha)
    if gear.profile_shift < x_min - 1e-9:
        raise InputError(f"gears.{gear.name}.profile_shift = {gear.profile_shift:g}: {gear.teeth} teeth are "
                         f"undercut by the generating rack; need profile_shift >= {x_min:.3f}")
    ra = _tip_radius(gear, m)
    s_tip = 2.0 * ra * float(half_tooth_angle(ra, m, gear.teeth, gear.profile_shift, alpha))
    if s_tip <= 0.0:
        raise InputError(f"gears.{gear.name}.profile_shift = {gear.profile_shift:g}: the tooth tip is pointed "
                         f"(tip thickness {s_tip:.3g} mm); reduce the profile shift")


def build_mesh(g1: Gear, g2: Gear, module_mm: float, pressure_angle_deg: float,
               face_width_mm: float) -> MeshGeometry:
    """Operating geometry of the pair g1 (external) with g2 (external or internal), validated."""
    m = require_positive("module_mm", module_mm, "mm")
    alpha_deg = require_positive("pressure_angle_deg", pressure_angle_deg, "deg")  # range: the schema's
    b = require_positive("face_width_mm", face_width_mm, "mm")
    alpha = math.radians(alpha_deg)
    if g1.internal:
        raise InputError(f"gears.{g1.name}: the first gear of a mesh must be external")
    _check_external_gear(g1, m, alpha)
    z1, z2 = g1.teeth, g2.teeth
    if g2.internal:
        if z2 - z1 < 4:
            raise InputError(f"gears.{g2.name}.teeth = {z2}: a ring needs clearly more teeth than its "
                             f"pinion ({z1})")
    else:
        _check_external_gear(g2, m, alpha)
    alpha_w, a_w = operating_mesh(m, z1, z2, g1.profile_shift, g2.profile_shift, alpha, g2.internal)
    rb1, rb2 = base_radius_mm(m, z1, alpha), base_radius_mm(m, z2, alpha)
    ra1, ra2 = _tip_radius(g1, m), _tip_radius(g2, m)
    if g2.internal and ra2 <= rb2:
        raise InputError(f"gears.{g2.name}: ring tip radius {ra2:.4g} mm lies inside its base circle "
                         f"{rb2:.4g} mm (no involute there); increase gears.{g2.name}.profile_shift or teeth")
    geom = MeshGeometry(rb1, rb2, ra1, ra2, a_w, alpha_w, base_pitch_mm(m, alpha), b, g2.internal)
    if geom.xi_start_mm <= 0.0:
        raise InputError(f"gears.{g1.name}.profile_shift: involute interference - the tip of {g2.name} meets "
                         f"{g1.name} below its base circle (start of contact {geom.xi_start_mm:.4g} mm from T1); "
                         f"increase the profile shift of {g1.name} or reduce that of {g2.name}")
    if not g2.internal and geom.xi_end_mm >= geom.line_length_mm:
        raise InputError(f"gears.{g2.name}.profile_shift: involute interference - the tip of {g1.name} meets "
                         f"{g2.name} below its base circle; increase the profile shift of {g2.name}")
    if geom.contact_ratio <= 1.0:
        raise InputError(f"contact ratio of {g1.name}/{g2.name} is {geom.contact_ratio:.3f} <= 1; increase "
                         "the teeth numbers or reduce the pressure angle / profile shift")
    return geom


def mesh_stiffness_for(ec_mpa: float, override_n_mm_um: float | None = None) -> float:
    """c' [N/mm per mm face width]: ISO 6336 steel value scaled by Ec, or the user's value."""
    if override_n_mm_um is not None:
        return 1e3 * require_positive("mesh_stiffness_n_mm_um", override_n_mm_um, "N/(mm um)")
    return ISO_STEEL_MESH_STIFFNESS_N_MM2 * ec_mpa / STEEL_PAIR_EC_MPA


def _material(spec, where: str) -> Material:
    if isinstance(spec, str):
        return get_material(spec)
    if isinstance(spec, dict):
        return resolve_material(spec.get("name"), spec.get("e_mpa"), spec.get("nu"), role=where)
    raise InputError(f"{where}: material must be a library name or a table with e_mpa and nu")


def _gear(name: str, d: dict, internal: bool = False) -> Gear:
    where = f"gears.{name}"
    if not isinstance(d, dict):
        raise InputError(f"{where} must be a table")
    unknown = set(d) - {"teeth", "profile_shift", "material"}
    if unknown:
        raise InputError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    if "teeth" not in d:
        raise InputError(f"{where}.teeth is missing")
    z = d["teeth"]
    if isinstance(z, bool) or not isinstance(z, int) or z < 5:
        raise InputError(f"{where}.teeth must be an integer >= 5, got {z!r}")
    x = d.get("profile_shift", 0.0)
    try:
        x = float(x)
    except (TypeError, ValueError):
        raise InputError(f"{where}.profile_shift must be a number, got {x!r}") from None
    if not math.isfinite(x) or abs(x) > 1.5:
        raise InputError(f"{where}.profile_shift = {x!r} is outside -1.5..1.5")
    if "material" not in d:
        raise InputError(f"{where}.material is missing")
    return Gear(name, z, x, _material(d["material"], f"{where}.material"), internal)


def _section(d: dict, key: str) -> dict:
    s = d.get(key)
    if not isinstance(s, dict):
        raise InputError(f"[{key}] table is missing")
    return s


def _number(sec: dict, secname: str, key: str, unit: str, positive: bool = True, default=None):
    if key not in sec:
        if default is not None or not positive:
            return default
        raise InputError(f"{secname}.{key} [{unit}] is missing")
    f = require_positive if positive else require_nonnegative
    return f(f"{secname}.{key}", sec[key], unit)


@dataclass(frozen=True)
class _SceneTerms:
    """The [scene] and [operation] values of a checked scene dict, read once (``_scene_terms``)."""

    kind: str
    m: float
    alpha: float
    b: float
    h_allow: float
    torque: float
    rpm: float
    hpd: float | None
    mu: float | None
    mu_std: float
    stiff_override: float | None
    omega_in: float


# what every gear scene assumes (a pair or a planetary stage adds its own load lines)
_SCENE_ASSUMPTIONS = (
    "involute spur teeth, no tip relief, no tip shortening, no manufacturing errors",
    "all teeth of a gear wear alike (each tooth sees the same mesh history); unidirectional drive",
    "tooth pair compliance: ISO 6336 single pair stiffness 14 N/(mm um) for steel, scaled by Ec",
    "dry sliding, local Archard law with the calibrated kD on both flanks",
)


def scene_from_dict(d: dict, source: str = "") -> GearScene:
    """Build and validate a scene from the parsed TOML (layout: see docs/gears.md).

    Types, ranges and key names are checked first against ``lifepredict.schema.GEAR_SCENE``
    (unknown keys refused with the nearest valid name); messages name the TOML key. The steps:
    ``_scene_terms`` ([scene], [operation]), then ``_pair_stages`` or ``_planetary_stages``.
    """
    d = _checked(d, source)
    scene = _section(d, "scene")
    op = _section(d, "operation")
    gears = _section(d, "gears")
    t = _scene_terms(scene, op)
    build = _pair_stages if t.kind == "pair" else _planetary_stages
    gear_map, stages, planets, notes = build(d, gears, t)
    req = d.get("requirements") or {}
    hpd = _hours_per_day(t.hpd, req.get("hours_per_day"))
    duty = tuple(DutyBin(**b) for b in d.get("duty") or ())
    for i, bin_ in enumerate(duty):   # every bin's load inside the Hertz range, as [operation]'s
        for st in stages:
            _check_contact_scale(replace(st, load_n_mm=st.load_n_mm * bin_.input_torque_n_mm / t.torque),
                                 f"duty[{i}].input_torque_n_mm / scene.face_width_mm")
    return GearScene(t.kind, t.m, t.alpha, t.b, gear_map, stages, t.torque, t.rpm, t.h_allow, hpd, t.mu,
                     t.mu_std, planets, source, _SCENE_ASSUMPTIONS + notes,
                     fe_positions=(d.get("fe") or {}).get("positions"), duty=duty, requirements=dict(req))


def _hours_per_day(operation: float | None, requirements: float | None) -> float | None:
    """hours_per_day from [operation] or [requirements] (both: they must agree)."""
    if operation is not None and requirements is not None and operation != requirements:
        raise InputError(f"operation.hours_per_day = {operation:g} and requirements.hours_per_day = "
                         f"{requirements:g} differ: give it once")
    return operation if operation is not None else requirements


def _scene_terms(scene: dict, op: dict) -> _SceneTerms:
    """Kind, geometry, allowable wear, load, speed, duty and friction of the scene, with the
    checks that tie them together (hours per day <= 24, friction_std needs friction)."""
    kind = scene.get("kind")
    if kind not in ("pair", "planetary"):
        raise InputError(f"scene.kind must be 'pair' or 'planetary', got {kind!r}")
    m = _number(scene, "scene", "module_mm", "mm")
    alpha = _number(scene, "scene", "pressure_angle_deg", "deg")
    b = _number(scene, "scene", "face_width_mm", "mm")
    h_allow = _number(scene, "scene", "allowable_wear_mm", "mm")
    torque = _number(op, "operation", "input_torque_n_mm", "N*mm")
    rpm = _number(op, "operation", "input_speed_rpm", "1/min")
    hpd = op.get("hours_per_day")
    if hpd is not None:
        hpd = require_positive("operation.hours_per_day", hpd, "h")
        if hpd > 24:
            raise InputError(f"operation.hours_per_day = {hpd:g} > 24")
    mu = op.get("friction")
    mu = None if mu is None else require_nonnegative("operation.friction", mu)
    mu_std = require_nonnegative("operation.friction_std", op.get("friction_std", 0.0))
    if mu_std > 0 and mu is None:
        raise InputError("operation.friction_std needs operation.friction")
    stiff_override = scene.get("mesh_stiffness_n_mm_um")
    omega_in = 2.0 * math.pi * rpm / 60.0
    return _SceneTerms(kind, m, alpha, b, h_allow, torque, rpm, hpd, mu, mu_std, stiff_override, omega_in)


def _sections(gears: dict) -> str:
    """The [gears.NAME] sections a scene gave, for a message that names what it got."""
    return ", ".join(f"[gears.{k}]" for k in gears) or "no [gears.*] section"


def _pair_stages(d: dict, gears: dict, t: _SceneTerms):
    """(gears, stages, planets, assumptions) of a pinion-gear pair (external or internal gear)."""
    if set(gears) != {"pinion", "gear"}:
        raise InputError(f"a pair scene needs exactly [gears.pinion] and [gears.gear], got {_sections(gears)}")
    internal = bool(gears["gear"].get("internal", False)) if isinstance(gears["gear"], dict) else False
    gd = dict(gears["gear"])
    gd.pop("internal", None)
    g1 = _gear("pinion", gears["pinion"])
    g2 = _gear("gear", gd, internal)
    geom = build_mesh(g1, g2, t.m, t.alpha, t.b)
    ec = effective_modulus_mpa(g1.material, g2.material)
    stage = MeshStage("pinion-gear", g1, g2, geom, ec, t.torque / geom.rb1_mm / t.b, t.omega_in,
                      1.0, g1.teeth / g2.teeth, "pinion", "gear", mesh_stiffness_for(ec, t.stiff_override),
                      friction=float(t.mu or 0.0))
    _check_contact_scale(stage, "operation.input_torque_n_mm / scene.face_width_mm")
    return {"pinion": g1, "gear": g2}, (stage,), None, ("input torque on the pinion",)


def _planetary_stages(d: dict, gears: dict, t: _SceneTerms):
    """(gears, stages, planets, assumptions) of a planetary stage: ring fixed, sun input, carrier
    output; the assembly checks (centre distances, (z_sun + z_ring)/N, neighbouring planets) first."""
    if set(gears) != {"sun", "planet", "ring"}:
        raise InputError("a planetary scene needs exactly [gears.sun], [gears.planet] and [gears.ring], got "
                         f"{_sections(gears)}")
    plan = _section(d, "planetary")
    n = plan.get("planets")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InputError(f"planetary.planets must be an integer >= 1, got {n!r}")
    m, alpha, b = t.m, t.alpha, t.b
    sun, planet = _gear("sun", gears["sun"]), _gear("planet", gears["planet"])
    ring = _gear("ring", gears["ring"], internal=True)
    unshifted = sun.profile_shift == planet.profile_shift == ring.profile_shift == 0.0
    if unshifted and ring.teeth != sun.teeth + 2 * planet.teeth:
        raise InputError(f"gears.ring.teeth = {ring.teeth}: an unshifted stage needs z_ring = z_sun + 2 z_planet "
                         f"= {sun.teeth + 2 * planet.teeth}")
    if (sun.teeth + ring.teeth) % n:
        raise InputError(f"planetary.planets = {n}: assembly condition (z_sun + z_ring)/N = "
                         f"{(sun.teeth + ring.teeth) / n:g} is not an integer")
    g_sp = build_mesh(sun, planet, m, alpha, b)
    g_pr = build_mesh(planet, ring, m, alpha, b)
    if abs(g_sp.center_distance_mm - g_pr.center_distance_mm) > 1e-6 * g_sp.center_distance_mm:
        raise InputError(f"gears.ring.profile_shift: sun-planet centre distance {g_sp.center_distance_mm:.6g} mm "
                         f"differs from planet-ring {g_pr.center_distance_mm:.6g} mm; adjust the profile shifts")
    ra_p = _tip_radius(planet, m)
    if n > 1 and 2 * ra_p >= 2 * g_sp.center_distance_mm * math.sin(math.pi / n):
        raise InputError(f"planetary.planets = {n}: neighbouring planets clash (tip diameter {2 * ra_p:.4g} mm >= "
                         f"planet spacing {2 * g_sp.center_distance_mm * math.sin(math.pi / n):.4g} mm)")
    zs, zp, zr = sun.teeth, planet.teeth, ring.teeth
    carrier_fraction = zs / (zs + zr)  # carrier rev per sun rev, ring fixed (Willis)
    omega_sun_rel = t.omega_in * (1.0 - carrier_fraction)
    omega_planet_rel = omega_sun_rel * zs / zp
    fn = t.torque / (n * g_sp.rb1_mm)  # normal force per planet mesh, equal sharing
    ec_sp = effective_modulus_mpa(sun.material, planet.material)
    ec_pr = effective_modulus_mpa(planet.material, ring.material)
    # meshes per input (sun) revolution for one tooth flank:
    sun_meshes = n * (1.0 - carrier_fraction)        # sun passes N planets per relative revolution
    planet_meshes = (1.0 - carrier_fraction) * zs / zp  # one sun mesh and one ring mesh per relative rev
    ring_meshes = n * carrier_fraction                # N planets pass a ring tooth per carrier rev
    st_sp = MeshStage("sun-planet", sun, planet, g_sp, ec_sp, fn / b, omega_sun_rel, sun_meshes, planet_meshes,
                      "sun", "planet (sun side)", mesh_stiffness_for(ec_sp, t.stiff_override), n, float(t.mu or 0.0))
    st_pr = MeshStage("planet-ring", planet, ring, g_pr, ec_pr, fn / b, omega_planet_rel, planet_meshes,
                      ring_meshes, "planet (ring side)", "ring", mesh_stiffness_for(ec_pr, t.stiff_override), n,
                      float(t.mu or 0.0))
    for st in (st_sp, st_pr):
        _check_contact_scale(st, "operation.input_torque_n_mm / scene.face_width_mm")
    notes = ("ring fixed, input torque and speed on the sun, carrier output",
             f"the {n} planets share the load equally; kinematics in the carrier frame",
             "planet flanks: the sun mesh and the ring mesh load opposite flanks of a tooth")
    return {"sun": sun, "planet": planet, "ring": ring}, (st_sp, st_pr), n, notes


def load_gear_scene(path) -> GearScene:
    """Read a gear scene TOML file (see docs/gears.md for the layout)."""
    from lifepredict.schema import load_toml

    p = Path(path)
    return scene_from_dict(load_toml(p, "gear file"), str(p))


#: the public name (lifepredict.gears, README, tests)
load_scene = load_gear_scene


def _checked(d: dict, source: str) -> dict:
    """The parsed TOML checked against the gear-scene schema (types, ranges, key names)."""
    from lifepredict.schema import GEAR, GEAR_SCENE, check_table

    prefix = f"gear file {Path(source).name}: " if source else ""
    if not isinstance(d, dict):
        raise InputError(f"{prefix}a gear scene is a TOML table")
    top = {k: None for k in (*GEAR_SCENE, "gears", "duty")}
    out = {}
    for key, value in d.items():
        if key not in top:
            from lifepredict.schema import nearest

            raise InputError(f"{prefix}unknown table [{key}]{nearest(key, top)}")
        if key == "gears":
            if not isinstance(value, dict):
                raise InputError(f"{prefix}[gears] must hold [gears.NAME] tables")
            out[key] = {name: check_table(f"{prefix}gears.{name}", g, GEAR) for name, g in value.items()}
        elif key == "duty":
            from lifepredict.schema import check_duty

            out[key] = check_duty(value, f"{prefix}duty")
        else:
            out[key] = check_table(f"{prefix}{key}", value, GEAR_SCENE[key])
    if isinstance(out.get("scene"), dict):
        from lifepredict.schema import check_gear_scene

        check_gear_scene(out["scene"], f"{prefix}scene")
    return out


def _check_contact_scale(stage: "MeshStage", where: str) -> None:
    """The Hertz half width at the most curved ends of the active path against the flank radii.

    Single-tooth load (the whole stage load on one pair) at the start and end of the path of
    contact, where the relative radius of curvature is smallest; the limit is the one of every
    model (``lifepredict.schema.HERTZ_MAX_RADIUS_RATIO``), the message names the TOML keys.
    """
    from lifepredict.schema import check_hertz_ratio

    g = stage.geometry
    for xi in (g.xi_start_mm, g.xi_end_mm):
        r = float(g.equivalent_radius_mm(xi))
        if not r > 0:
            continue
        b = line_half_width_mm(stage.load_n_mm, r, stage.ec_mpa)
        check_hertz_ratio(b, r, f"{where} on the {stage.name} mesh", "relative flank radius of curvature")
