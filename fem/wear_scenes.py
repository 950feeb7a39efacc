"""Wear scenes: presets (theory §6.1, 6.2, Argatov sphere-on-flat), TOML overrides, model factories.

A scene says what is sliding on what; ``build_wear_run`` turns it into a ``WearProcessor`` on the
scikit-fem contact core (``fem.contact.ContactModel``), deciding what the scene does not need:
  * friction 0 and an axisymmetric geometry -> the axisymmetric model (2D instead of 3D);
    friction > 0 (or ``model = "3d"``) -> the 3D half model of the pin-on-disc test (theory §6.2,
    ``fem.scenes.build_pin_on_disc_3d``, cut on the sliding plane) with Coulomb friction in gross
    sliding: pin wear dh/ds = kD p at every pin surface node, disc wear along circular
    streamlines once per revolution (eq. 4.10, ``fem.streamlines.StreamlineTrack``);
  * kD of a body 0 -> its wear is not tracked;
  * pin-on-disc disc wear: integrated along circular streamlines (eq. 4.10); with the
    axisymmetric model it is fed back into the gap as its average around the pin axis (the
    disc track depth is ~2a/(2 pi R_wt) of the pin's for equal kD, so the non-axisymmetric
    part of its feedback is negligible; logged).
Every decision is logged.

TOML scene file (all keys optional, they override the preset), e.g.::

    scene = "pin-on-disc"
    load_n = 0.2
    pin_radius_mm = 0.794
    pin_material = "si3n4"          # or pin_e_mpa + pin_nu
    disc_material = "si3n4"
    kd_pin = 13.5e-9                # mm^3/(N mm)
    kd_disc = 13.5e-9
    friction = 0.0
    track_radius_mm = 3.0
    distance_mm = 71.36
    mesh_size = 0.1                 # element size / contact radius in the refined zone
    zone = 1.6                      # refined zone radius / Hertz contact radius at the start
    tolerance = 0.01
    model = "auto"                  # "auto" | "axisymmetric" | "3d" (auto: 3D iff friction > 0)
    mesh_size_3d = 0.5              # 3D: element edge / Hertz radius (quadratic Hex2 elements)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from lifepredict.errors import InputError, require_nonnegative, require_positive
from lifepredict.progress import get_logger
from lifepredict.physics.hertz import line_contact, sphere_on_flat
from lifepredict.physics.materials import Material, effective_modulus_mpa, get_material

from fem.remesh import RemeshPolicy, ZoneExceeded
from fem.scenes import RING, RingGeometry
from fem.stepping import StepControl
from fem.wear import WearBody, WearProcessor, contact_radius_from_pressure

_LOG = get_logger(__name__)

WEAR_SCENES = ("pin-on-disc", "ring-on-ring", "sphere-on-flat")
MODEL_CHOICES = ("auto", "axisymmetric", "3d")


@dataclass(frozen=True)
class WearScene:
    """Inputs of a wear run. Units in the names; kD in mm^3/(N mm)."""

    scene: str
    load_n: float
    pin_radius_mm: float
    pin_material: str | Material
    disc_material: str | Material
    kd_pin: float
    kd_disc: float
    friction: float = 0.0
    track_radius_mm: float = 3.0
    distance_mm: float = 71.36
    mesh_size: float = 0.1
    zone: float = 1.6
    tolerance: float = 0.01
    n_out: int = 21
    # pin-on-disc / sphere-on-flat: which FE model ("auto": 3D iff friction > 0)
    model: str = "auto"
    # 3D model only: element edge / Hertz radius in the refined zone (Hex2 elements: node spacing
    # half of it), truncated block size / Hertz radius (half-space far field on its boundary).
    mesh_size_3d: float = 0.5
    domain_3d: float = 3.0
    quadratic_3d: bool = True
    # Re-mesh on the worn profile (the new mesh's faces carry the accumulated wear) instead of
    # carrying all wear as a gap offset; None: per scene (ring-on-ring true, axisymmetric
    # sphere/pin false: its half-space pin face is flat by construction; 3D: not available).
    worn_geometry: bool | None = None
    # ring-on-ring only (theory §6.1; defaults: the one ring definition, fem.scenes.RING;
    # pin_radius_mm is its section radius)
    mean_radius_mm: float = RING.mean_radius_mm
    top_pressure_mpa: float = RING.top_pressure_mpa
    lower_inner_radius_mm: float = RING.lower_inner_radius_mm
    lower_outer_radius_mm: float = RING.lower_outer_radius_mm
    lower_thickness_mm: float = RING.lower_thickness_mm
    notes: tuple = field(default_factory=tuple)

    def __post_init__(self):
        if self.scene not in WEAR_SCENES:
            raise InputError(f"scene must be one of {', '.join(WEAR_SCENES)}, got {self.scene!r}")
        for name in ("pin_radius_mm", "track_radius_mm", "distance_mm", "mesh_size", "zone", "tolerance"):
            require_positive(name, getattr(self, name))
        if self.scene != "ring-on-ring":
            require_positive("load_n", self.load_n, "N")
        for name in ("kd_pin", "kd_disc", "friction"):
            require_nonnegative(name, getattr(self, name))
        if self.model not in MODEL_CHOICES:
            raise InputError(f"model must be one of {', '.join(MODEL_CHOICES)}, got {self.model!r}")
        require_positive("mesh_size_3d", self.mesh_size_3d)
        if self.mesh_size_3d > 0.5:
            raise InputError(f"mesh_size_3d {self.mesh_size_3d:g} (element size / contact radius) gives too few "
                             "contact nodes; use <= 0.5")
        require_positive("domain_3d", self.domain_3d)
        if self.scene == "ring-on-ring" and self.model == "3d":
            raise InputError("ring-on-ring is modelled axisymmetric only (its friction acts circumferentially "
                             "and does not couple with the normal problem); use model = \"auto\"")
        if self.worn_geometry and self.uses_3d:
            raise InputError("worn_geometry = true is available for the axisymmetric models only (the 3D model "
                             "carries wear as a gap offset); set it false or use friction 0")
        if self.model == "axisymmetric" and self.friction > 0:
            raise InputError(f"friction {self.friction:g} cannot be modelled axisymmetric (the sliding direction "
                             "breaks the symmetry); use model = \"3d\" or \"auto\"")

    @property
    def uses_3d(self) -> bool:
        """Pin-on-disc / sphere-on-flat on the 3D half model: friction > 0 or asked for."""
        return self.scene != "ring-on-ring" and (self.friction > 0.0 or self.model == "3d")

    @property
    def pin(self) -> Material:
        return self.pin_material if isinstance(self.pin_material, Material) else get_material(self.pin_material)

    @property
    def disc(self) -> Material:
        return self.disc_material if isinstance(self.disc_material, Material) else get_material(self.disc_material)

    @property
    def ec_mpa(self) -> float:
        return effective_modulus_mpa(self.pin, self.disc)

    @property
    def rotation_mm(self) -> float:
        """Sliding distance of one rotation (at the track / mean radius)."""
        r = self.mean_radius_mm if self.scene == "ring-on-ring" else self.track_radius_mm
        return 2.0 * math.pi * r

    @property
    def ring_geometry(self) -> RingGeometry:
        """The ring-on-ring test of this scene (``fem.scenes.RingGeometry``)."""
        return replace(RING, mean_radius_mm=self.mean_radius_mm, section_radius_mm=self.pin_radius_mm,
                       lower_inner_radius_mm=self.lower_inner_radius_mm,
                       lower_outer_radius_mm=self.lower_outer_radius_mm,
                       lower_thickness_mm=self.lower_thickness_mm, top_pressure_mpa=self.top_pressure_mpa)

    @property
    def ring_load_n(self) -> float:
        """Ring-on-ring total normal force: top pressure x top face annulus (theory §6.1)."""
        return self.ring_geometry.default_load_n


PRESETS = {
    # theory §6.2 / Table 5.1: Si3N4 pin (RP = 0.794 mm) on Si3N4 disc, 200 mN, kD = 13.5e-9, track 3 mm.
    "pin-on-disc": WearScene("pin-on-disc", 0.2, 0.794, "si3n4", "si3n4", 13.5e-9, 13.5e-9, friction=0.0,
                             track_radius_mm=3.0, distance_mm=71.36),
    # theory §6.1: brass semicircular ring (R 3 mm) on a flat steel ring at mean radius 10 mm, 3000 MPa on
    # the 6 mm top face, kD brass 8e-13, steel 2e-13, 6e5 rotations.
    "ring-on-ring": WearScene("ring-on-ring", 0.0, RING.section_radius_mm, "brass", "steel-200", 8e-13, 2e-13,
                              friction=0.0, distance_mm=6e5 * 2 * math.pi * RING.mean_radius_mm, mesh_size=0.1,
                              zone=1.6),
    # Argatov (Wear 271 (2011) 1147) check: Si3N4 sphere wearing on a non-wearing flat, s to a ~ 3 a0.
    "sphere-on-flat": WearScene("sphere-on-flat", 0.2, 0.794, "si3n4", "si3n4", 13.5e-9, 0.0,
                                distance_mm=200.0, track_radius_mm=3.0),
}


def load_wear_scene(name: str, toml_path: str | Path | None = None, **overrides) -> WearScene:
    """The preset ``name`` with the TOML file's keys and then ``overrides`` (None values ignored) applied."""
    if name not in PRESETS:
        raise InputError(f"unknown wear scene {name!r}; known: {', '.join(WEAR_SCENES)}")
    values = {}
    if toml_path is not None:
        from lifepredict.schema import WEAR_SCENE, check_table, load_toml

        path = Path(toml_path)
        # types, ranges and key names first (unknown keys refused with the nearest valid name)
        values = check_table(f"scene file {path.name}", load_toml(path, "scene file"), WEAR_SCENE)
        if not values:
            raise InputError(f"scene file {path} sets no key (empty, or only comments)")
        if values.get("scene", name) != name:
            raise InputError(f"scene file {path} is for scene {values['scene']!r}, not {name!r}")
        values.pop("scene", None)
        for role in ("pin", "disc"):
            e, nu = values.pop(f"{role}_e_mpa", None), values.pop(f"{role}_nu", None)
            if e is not None or nu is not None:
                if e is None or nu is None:
                    raise InputError(f"scene file {path}: give both {role}_e_mpa and {role}_nu")
                values[f"{role}_material"] = Material(role, float(e), float(nu))
    known = {f.name for f in fields(WearScene)}
    values.update({k: v for k, v in overrides.items() if v is not None})
    unknown = sorted(set(values) - known)
    if unknown:
        raise InputError(f"unknown scene key(s): {', '.join(unknown)}; known: {', '.join(sorted(known - {'notes'}))}")
    return replace(PRESETS[name], **values)


# --------------------------------------------------------------------------- FE adapters
class FEWearModel:
    """The contact core's ``ContactModel`` seen through the wear processor's ``fem.wear.WearContact`` protocol.

    Pressure unit conversion: the core's extra compliance is per N of nodal force, the wear
    increment is kD*ds*p = kD*ds*f/A_i, so extra_core = extra_per_mpa / A_i (A_i the disc-side
    tributary area: the projection on the contact plane). The gap offset is the vertical
    projection of the normal wear (h_n / cos(theta) on a face inclined by theta, with
    p_pin = f/A_pin = f cos(theta)/A_flat, this is kD*ds*f/A_flat: exactly the flat-area form).
    """

    def __init__(self, contact_model, load_n: float, element_height_mm: float, refined_radius_mm: float,
                 half_width_contact: bool = False, friction: float | None = None,
                 geometry_wear_mm: np.ndarray | None = None, area_mm2: np.ndarray | None = None):
        """``geometry_wear_mm``: the part of the accumulated wear (both bodies, vertical, at the
        candidates) that the mesh geometry already carries (worn-profile re-mesh); the processor
        keeps passing the TOTAL wear as gap offset, this model subtracts what its geometry holds,
        so u_total = u_elastic + u_wear is the same whichever carries it. ``area_mm2``: nodal
        weights to use instead of the core's face areas (a worn disc face: its projection)."""
        self.core = contact_model
        self.load_n = load_n
        self.coords_mm = np.array(contact_model.lateral_mm, copy=True)
        self.radial_mm = np.array(contact_model.radial_mm, copy=True)
        base_area = contact_model.area_mm2 if area_mm2 is None else np.asarray(area_mm2, dtype=float)
        self.area_mm2 = np.array(base_area, copy=True) / contact_model.load_fraction
        # Degenerate tributary areas: the axis vertex of a quadratic axisymmetric face integrates
        # 2 pi r N_i to ~0, yet the node carries contact force. Give such nodes the area of their
        # nearest regular neighbour, for the pressure f/A AND as volume weight, so that
        # sum(h*A) = kD*ds*sum(f) holds exactly (Archard's global law, eq. 2.34).
        tiny = self.area_mm2 <= 1e-9 * np.max(self.area_mm2)
        regular = np.flatnonzero(~tiny)
        for i in np.flatnonzero(tiny):
            self.area_mm2[i] = self.area_mm2[regular[np.argmin(np.abs(self.radial_mm[regular] - self.radial_mm[i]))]]
        self.element_height_mm = np.full(len(self.area_mm2), float(element_height_mm))
        n = len(self.area_mm2)
        self.geometry_wear_mm = np.zeros(n) if geometry_wear_mm is None else np.asarray(geometry_wear_mm, float)
        # The unworn gap: the processor adds the total wear to it.
        self.initial_gap_mm = np.array(contact_model.initial_gap_mm, copy=True) - self.geometry_wear_mm
        self.refined_radius_mm = float(refined_radius_mm)
        self._half_width = half_width_contact
        self._friction = friction
        self.last_result = None

    @property
    def compliance_mm_per_mpa(self) -> np.ndarray:
        """dg = C dp on the candidates: the core's nodal-force compliance (with its friction
        coupling) times the nodal areas the pressure is referred to (explicit stepping's limit)."""
        core = self.core
        m = core._c_nn
        mu = core.friction if self._friction is None else self._friction
        if mu and core.friction_supported:
            m = m + mu * core._c_nt
        return m * (self.area_mm2 * core.load_fraction)[None, :]

    def solve(self, gap_offset_mm, extra_compliance):
        try:
            res = self._solve(gap_offset_mm, extra_compliance)
        except InputError as exc:
            if "edge of the refined zone" in str(exc):
                raise ZoneExceeded(str(exc)) from None
            raise
        self.last_result = res
        self._last_p = res.nodal_force_n / (self.area_mm2 * self.core.load_fraction)
        return self._last_p

    def _solve(self, gap_offset_mm, extra_compliance):
        return self.core.solve(self.load_n, gap_offset_mm=np.asarray(gap_offset_mm) - self.geometry_wear_mm,
                              extra_compliance=np.asarray(extra_compliance) / (self.area_mm2 * self.core.load_fraction),
                              friction=self._friction)

    def contact_radius_mm(self, p):
        # 2D/axisymmetric: the loaded gap of the solve that gave p locates the edge between nodes
        # (worn profiles: the pressure stays flat to the last contact node), see fem.wear.
        gap = self.last_result.gap_mm if (self.last_result is not None and self.coords_mm.shape[1] == 1
                                          and np.array_equal(p, self._last_p)) else None
        if gap is None and self.last_result is not None and p is self._last_p:
            # The core's estimate uses the pressure (p^2) and the gap (g^(2/3)) at the edge.
            return float(self.last_result.contact_radius_mm)
        if not self._half_width:
            return contact_radius_from_pressure(self.radial_mm, p, gap)
        x = self.coords_mm[:, 0]
        right = contact_radius_from_pressure(np.where(x >= 0, x, np.inf), np.where(x >= 0, p, 0.0), gap)
        left = contact_radius_from_pressure(np.where(x <= 0, -x, np.inf), np.where(x <= 0, p, 0.0), gap)
        return 0.5 * (right + left)


#: the older name (tests, docs/fe_wear.md)
load_scene = load_wear_scene


AXI_DOMAIN = 40.0   # axisymmetric blocks: width and height / Hertz radius at the first mesh


def _sphere_axi_factory(sc: WearScene, log, cache):
    from fem.scenes import build_sphere_axi

    pin, disc = sc.pin, sc.disc
    a0 = sphere_on_flat(sc.load_n, sc.pin_radius_mm, sc.ec_mpa).a_mm

    def factory(refined_radius_mm: float, worn=None):
        # Keep ~zone/mesh_size elements across the refined zone whatever its size: the element
        # size scales with the zone (the contact is larger, the pressure smoother), and so do the
        # blocks, so that an unworn re-mesh is the first mesh scaled by refined / first refined
        # radius: its condensation is the first one's, scaled (fem.contact), not refactorised.
        zone = refined_radius_mm / a0
        growth = zone / sc.zone
        mesh_size = sc.mesh_size * growth
        w_pin, w_disc = _worn_profile(worn, "pin"), _worn_profile(worn, "disc")
        scene = build_sphere_axi(sc.load_n, sc.pin_radius_mm, pin, disc, mesh_size=min(mesh_size, 0.5),
                                 zone=zone, domain=AXI_DOMAIN * max(growth, 1.0), friction=0.0,
                                 pin_wear=w_pin if worn and "pin" in worn else None,
                                 disc_wear=w_disc if worn and "disc" in worn else None, cache=cache)
        model = scene.model
        geometry = w_pin(model.radial_mm) + w_disc(model.radial_mm) if worn else None
        area = _projected_disc_areas(model.disc.body, model.coords_mm[:, 0]) if worn and "disc" in worn else None
        return FEWearModel(model, sc.load_n, scene.element_size_mm, refined_radius_mm,
                           geometry_wear_mm=geometry, area_mm2=area)

    return factory, a0 * sc.zone


def _worn_profile(knots, name):
    """Vertical wear depth of body ``name`` as a function of the lateral coordinate (0 if none)."""
    if not knots or name not in knots:
        return lambda x: np.zeros_like(np.asarray(x, dtype=float))
    xs, vs = knots[name]
    return lambda x: np.interp(np.asarray(x, dtype=float), xs, vs)


def _projected_disc_areas(disc_body, lateral_mm) -> np.ndarray:
    """Axisymmetric nodal areas of a worn (curved) disc face, projected on the contact plane, at the
    candidates' lateral positions: the vertical wear is weighed with the face's projection."""
    from fem.meshes import projected_face_areas

    face = np.sort(disc_body.nodes[0, disc_body.surface_nodes])
    return projected_face_areas(face, axisymmetric=True)[np.searchsorted(face, lateral_mm)]


def _ring_factory(sc: WearScene, log, cache):
    """2D axisymmetric ring-on-ring (theory §6.1) on the meshes of ``fem.scenes.RingGeometry``.

    ``factory(refined_radius_mm, worn=None)``; ``worn``: {body: (lateral knots, vertical wear)}
    of the piecewise-linear accumulated wear, which the new mesh then carries in its geometry
    (pin face raised, disc face lowered by it; ``fem.meshes.block_2d(profile=...)``).
    """
    from fem.contact import ContactModel

    pin, disc = sc.pin, sc.disc
    geom = sc.ring_geometry
    rm, rs = geom.mean_radius_mm, geom.section_radius_mm
    q = sc.ring_load_n / (2.0 * math.pi * rm)            # load per mm of circumference at rm
    b0 = line_contact(q, rs, sc.ec_mpa).b_mm

    def factory(refined_radius_mm: float, worn=None):
        if refined_radius_mm > 0.9 * rs:
            raise InputError(f"ring-on-ring: the worn contact ({refined_radius_mm / 1.6:.3g} mm) approaches the "
                             f"section radius {rs:g} mm; the ring is worn through its profile")
        h = sc.mesh_size * b0 * (refined_radius_mm / (sc.zone * b0))
        w_pin, w_disc = _worn_profile(worn, "pin"), _worn_profile(worn, "disc")
        pin_mesh, disc_mesh = geom.meshes(h, refined_radius_mm, 1.25, pin_wear=w_pin,
                                          disc_wear=w_disc if worn and "disc" in worn else None)
        model = ContactModel(pin_mesh, disc_mesh, pin, disc, "axisymmetric", refined_radius_mm,
                             far_field="clamped", center_mm=[rm], cache=cache)
        lateral = model.lateral_mm[:, 0]
        geometry = w_pin(lateral) + w_disc(lateral) if worn else None
        area = _projected_disc_areas(disc_mesh, model.coords_mm[:, 0]) if worn and "disc" in worn else None
        return FEWearModel(model, sc.ring_load_n, h, refined_radius_mm, half_width_contact=True,
                           geometry_wear_mm=geometry, area_mm2=area)

    return factory, sc.zone * b0


def _pin_on_disc_3d_factory(sc: WearScene, log, cache):
    """3D half model of the pin-on-disc contact (theory §6.2) with Coulomb friction, pin sliding in +x.

    Half-space far field (flat blocks, the sphere profile as initial gap, Boussinesq + Cerruti
    displacements on the truncated boundary): the Hertz setting, in which the only
    normal-tangential coupling is the material one (Dundurs beta, Johnson 1985 sec. 7.2), not an
    artefact of how the test rig is clamped. Quadratic hexahedra by default: trilinear Hex1 at
    coarse resolution under-resolves the coupling badly for a nearly incompressible pin (PTFE,
    nu = 0.46: the coupling goes with (1 - 2 nu)/G, the volumetric part Hex1 locks), see
    docs/fe_wear.md. The whole refined zone is contact candidates; element size scales with it.
    """
    pin, disc = sc.pin, sc.disc
    a0 = sphere_on_flat(sc.load_n, sc.pin_radius_mm, sc.ec_mpa).a_mm

    def factory(refined_radius_mm: float):
        # The builder sizes its mesh relative to the Hertz radius of the load it is given; the
        # condensed model itself is linear and independent of the load (solved later with the
        # real one). So build it for the "sizing load" whose Hertz radius is refined/zone: the
        # element size, refined zone and block then scale with the worn contact, and the node
        # count (hence the cost) stays that of the first mesh.
        # The builder wants its Hertz radius <= 0.2 RP; beyond that the element size stops growing
        # and the zone holds more elements (a worn contact that large is no longer small-slope).
        a_size = min(refined_radius_mm / sc.zone, 0.199 * sc.pin_radius_mm)
        zone = refined_radius_mm / a_size
        sizing_load = sc.load_n * (a_size / a0) ** 3
        # The condensed model does not depend on the friction coefficient (passed per solve) nor on
        # the sliding distance, and the mesh of a re-mesh (or of another load) is a scaled copy of
        # the first: the condensation cache (fem.contact) factorises once per distinct mesh shape.
        # Sharing is safe: a solve leaves only the active-set warm start behind, and the LCP's
        # solution is unique.
        from fem.scenes import build_pin_on_disc_3d

        # zone and sizing load exactly as computed (no value is rounded for a cache key: the
        # condensation cache matches a scaled mesh by its node positions, to 1e-11 of its extent;
        # zone is sc.zone up to ulps, far inside the candidate selection's 1e-9 tolerance)
        scene = build_pin_on_disc_3d(sizing_load, sc.pin_radius_mm, pin, disc,
                                     mesh_size=sc.mesh_size_3d, zone=zone, candidates=zone,
                                     domain=max(sc.domain_3d, 1.9 * zone), friction=0.0,
                                     quadratic=sc.quadratic_3d, cache=cache)
        # Hex2: the surface nodes are h/2 apart; the element under a node is h high.
        return FEWearModel(scene.model, sc.load_n, scene.element_size_mm, refined_radius_mm,
                           friction=sc.friction)

    return factory, a0 * sc.zone


@dataclass
class WearRun:
    """A configured run: the processor plus what the scene decided (for the CLI and reports)."""

    scene: WearScene
    processor: WearProcessor
    model_kind: str
    decisions: list


def _pin_and_disc_bodies(sc: WearScene, note, track_note: str) -> list:
    """Pin wears locally; the disc of a pin-on-disc test along its track (eq. 4.10), else locally."""
    if sc.scene != "pin-on-disc":
        return [WearBody("pin", sc.kd_pin), WearBody("disc", sc.kd_disc)]
    if sc.kd_disc > 0:
        note(track_note)
    return [WearBody("pin", sc.kd_pin),
            WearBody("disc", sc.kd_disc, kind="track", track_radius_mm=sc.track_radius_mm, half_model=True)]


def build_wear_run(sc: WearScene, stepping: str = "implicit", tolerance: float | None = None,
                   log=None, remesh: RemeshPolicy | None = None, reuse_factorisations: bool = True) -> WearRun:
    """Configure the processor for a scene; decisions are appended to the log, logged (``logging``,
    INFO) and passed to ``log`` if given.

    ``reuse_factorisations``: condense a re-meshed (scaled) mesh by scaling the first one's
    condensation, through the process-wide ``fem.contact.CONDENSATION_CACHE``; False: factorise
    every mesh (the reference the scaled path is tested against).
    """
    from fem.contact import CONDENSATION_CACHE

    cache = CONDENSATION_CACHE if reuse_factorisations else None
    decisions = []

    def collect(msg):       # the processor's hook: it logs its own lines
        decisions.append(msg)
        if log is not None:
            log(msg)

    def note(msg):
        collect(msg)
        _LOG.info(msg)

    control = StepControl(strategy=stepping, tolerance=tolerance if tolerance is not None else sc.tolerance)
    policy = remesh or RemeshPolicy(height_fraction=1e9)
    note("wear is carried as a gap offset on a fixed mesh (small strain: the worn profile enters only "
         "through the gap); re-mesh when the contact outgrows the refined zone")
    if sc.scene == "ring-on-ring":
        factory, r0 = _ring_factory(sc, log, cache)
        kind = "axisymmetric"
        note("ring-on-ring: 2D axisymmetric model (frictionless axisymmetric sliding; both rings slide "
             "2 pi r per rotation)")
        if sc.friction > 0:
            note(f"ring-on-ring: friction {sc.friction:g} acts circumferentially and does not couple with the "
                 "axisymmetric normal problem: not modelled")
        rel = lambda m: (sc.mean_radius_mm + m.coords_mm[:, 0]) / sc.mean_radius_mm  # noqa: E731
        bodies = [WearBody("pin", sc.kd_pin, sliding_factor=rel), WearBody("disc", sc.kd_disc, sliding_factor=rel)]
    elif sc.uses_3d:
        factory, r0 = _pin_on_disc_3d_factory(sc, log, cache)
        kind = "3d"
        why = f"friction {sc.friction:g} > 0" if sc.friction > 0 else "model = 3d asked for"
        note(f"{sc.scene}: {why} -> 3D half model (cut on the sliding plane y = 0) with Coulomb friction in "
             f"gross sliding along +x (theory §6.2); pin wear dh/ds = kD p at each pin surface node")
        bodies = _pin_and_disc_bodies(
            sc, note, "disc wear: integrated along circular streamlines once per revolution (eq. 4.10): each disc "
            "point passes under the pin once per revolution, the pin is always in contact; the 3D "
            "track depth h(r) enters the gap at each node")
    else:
        factory, r0 = _sphere_axi_factory(sc, log, cache)
        kind = "axisymmetric"
        note(f"{sc.scene}: friction 0 and a spherical pin -> axisymmetric model instead of 3D")
        bodies = _pin_and_disc_bodies(
            sc, note, "disc wear: streamline integration once per revolution (eq. 4.10), fed back as its "
            "average around the pin axis (axisymmetric model)")
    worn = sc.worn_geometry if sc.worn_geometry is not None else sc.scene == "ring-on-ring"
    if worn:
        note("re-mesh on the worn profile: at a re-mesh the graded mesh is regenerated with each wearing body's "
             "face moved by its accumulated wear (vertical, the gap direction), and the gap offset the new model "
             "carries is reset to the residual, so u_total = u_elastic + u_wear is unchanged"
             + (" (ring-on-ring default: its wear reaches 0.09 R of the curved section)" if sc.worn_geometry is None
                else ""))
    elif kind != "3d":
        note("re-mesh on the original profile, wear carried as a gap offset"
             + (" (default for the half-space sphere/pin model: its pin face is flat by construction, the sphere "
                "enters only through the gap, so the geometry has no curved face to wear; set worn_geometry = true "
                "to carry the wear in the mesh anyway)" if sc.worn_geometry is None else " (worn_geometry = false)"))
    proc = WearProcessor(factory, bodies, control, policy, refined_radius_mm=r0, log=collect,
                         worn_geometry=bool(worn))
    for line in decisions:
        if line not in proc.log_lines:
            proc.log_lines.insert(0, line)
    return WearRun(sc, proc, kind, decisions)


def simulate_pin_wear(load_n: float, radius_mm: float, pin_material, disc_material, kd_pin: float,
                      kd_disc: float, friction: float, distance_mm: float, n_out: int = 11, *,
                      track_radius_mm: float = 3.0, mesh_size: float = 0.1, tolerance: float = 0.03):
    """FE pin-on-disc wear for surrogate training data -> pandas.DataFrame.

    Columns: distance_mm, pin_wear_mm, disc_wear_mm (max linear wear per body), contact_radius_mm,
    max_pressure_mpa, at ``n_out`` equally spaced sliding distances from 0. Materials: names of the
    built-in library or ``Material``. Fast settings by default (mesh_size 0.1 of the contact
    radius, step tolerance 3 %: ~2 % on the wear depth). friction 0 runs the axisymmetric model,
    friction > 0 the 3D frictional half model (the scene's own choice, logged).
    """
    sc = load_wear_scene("pin-on-disc", load_n=load_n, pin_radius_mm=radius_mm, pin_material=pin_material,
                    disc_material=disc_material, kd_pin=kd_pin, kd_disc=kd_disc, friction=friction,
                    distance_mm=distance_mm, track_radius_mm=track_radius_mm, mesh_size=mesh_size,
                    tolerance=tolerance)
    hist = build_wear_run(sc).processor.run(sc.distance_mm, n_out=n_out)
    df = hist.to_frame()
    return df[["distance_mm", "pin_wear_mm", "disc_wear_mm", "contact_radius_mm", "max_pressure_mpa"]]
