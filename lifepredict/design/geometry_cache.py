"""The scale-free tooth geometry of a design and the one unworn mesh pass it needs, cached.

What a mesh pass depends on. The unworn Winkler pass (``gears.wear.mesh_pass``, worn load
sharing: the sharing uses only the kinematics and the torque balance) of a stage is fixed by the
tooth geometry in units of the module: tooth numbers, profile shifts, pressure angle, internal /
external, planets (the meshes per input revolution), and by the friction coefficient (dimensionless). Every length in it is proportional to the module
m (positions along the path, roll distances, the Hertz radius), its wear rates per mesh are
proportional to the load per face width q and contain neither the module nor the speed nor
the elastic constants (|vs| dt over an arc ~ m / m), its Hertz pressures go as
sqrt(q Ec / m), its half widths as sqrt(q m / Ec) and its sliding speeds as omega m. kD does
not enter it at all (the wear is kD times the rates). So one pass per scale-free geometry
serves every module, face width, torque, speed, material (modulus, Poisson's ratio) and kD:
``scaled_pass`` turns it into the design's own pass to round-off (tests/test_design_scale_free.py:
a module change costs no mesh pass, and the rows equal ``report`` to 1e-9).

``scale_free_key``: a content digest of the scene dict without the module, the materials and the
keys the wear model scales (``model.SCALING_KEYS``): exact values, never a rounded physical
number, so two geometries share a pass only when they are the same geometry.
``reference_geometry``: the pass of one member, computed once and cached on disk under that
digest and the code's digest (``spec.cache_key``), so a later sweep over other modules,
loads or materials reuses it; it says how many passes it computed (0: read from the cache), what
design.json reports as ``method.mesh_passes``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from lifepredict.design.runner import cache_path, pickle_load, pickle_save

#: in the cache key of a stored reference geometry (what ``ReferenceGeometry`` holds, and how:
#: "-2" a plain pickle, ``runner.pickle_save``; "-1" was joblib's, not read by ``pickle_load``)
GEOMETRY_FORMAT = "scale-free-pass-2"


def scale_free_key(scene_dict: dict) -> str:
    """Digest of what a mesh pass cannot scale: the scene without ``scene.module_mm``, the materials
    and the ``SCALING_KEYS`` (face width, loads, speed, allowable wear, stiffness, friction scatter)."""
    from lifepredict.design.model import SCALING_KEYS
    from lifepredict.design.spec import design_id

    drop = {tuple(k.split(".")) for k in SCALING_KEYS + ("scene.module_mm",)}
    # a shallow rebuild (the scene dict is tables of scalars): the design's own dict is not touched
    d = {sec: ({k: v for k, v in tab.items() if (sec, k) not in drop} if isinstance(tab, dict) else tab)
         for sec, tab in scene_dict.items()}
    if isinstance(d.get("gears"), dict):
        d["gears"] = {name: ({k: v for k, v in g.items() if k != "material"} if isinstance(g, dict) else g)
                      for name, g in d["gears"].items()}
    return design_id("scale-free geometry", d)


@dataclass(frozen=True)
class ReferenceGeometry:
    """The unworn mesh pass of each stage of one member of a scale-free geometry group:
    ``stages``: per stage (MeshStage, MeshPass) as ``gears.wear.mesh_pass`` made them;
    ``module_mm``: the member's module (the pass's length scale)."""

    stages: tuple
    module_mm: float


def unworn_pass(stage):
    """The stage's unworn mesh pass exactly as the gear surrogate makes it (``surrogate_stage_history``)."""
    import numpy as np

    from lifepredict.gears.wear import flank_grids, mesh_pass

    g = stage.geometry
    grids = flank_grids(g, 481)
    zero = np.zeros(481)
    return mesh_pass(g, stage.omega1_rad_s, stage.load_n_mm, stage.ec_mpa, stage.mesh_stiffness_n_mm2, zero, zero,
                     grids, 241, sharing="worn", meshes_per_rev=(stage.meshes_per_input_rev1,
                                                                 stage.meshes_per_input_rev2), friction=stage.friction)


def compute_reference(scene_dict: dict) -> ReferenceGeometry:
    from lifepredict.gears.geometry import scene_from_dict

    scene = scene_from_dict(scene_dict, "design")
    return ReferenceGeometry(tuple((st, unworn_pass(st)) for st in scene.stages), float(scene.module_mm))


def _reference_path(key: str, cache_dir):
    from lifepredict.design.spec import cache_key

    return cache_path(cache_dir, f"geometry-{cache_key(GEOMETRY_FORMAT, key)}.pkl")


def geometry_stored(key: str, cache_dir) -> bool:
    """The reference passes of the scale-free geometry ``key`` are in ``cache_dir`` (a pass not to make)."""
    path = _reference_path(key, cache_dir)
    return path is not None and path.exists()


def reference_geometry(scene_dict: dict, cache_dir=None, key: str | None = None) -> tuple[ReferenceGeometry, int]:
    """(the reference passes of ``scene_dict``'s scale-free geometry, the mesh passes computed for them
    here): from ``cache_dir`` if stored there (0 passes), else computed (one pass per stage) and
    stored. ``key``: its ``scale_free_key`` if the caller has it."""
    key = key or scale_free_key(scene_dict)
    path = _reference_path(key, cache_dir)
    hit = pickle_load(path)
    if isinstance(hit, ReferenceGeometry):
        return hit, 0
    ref = compute_reference(scene_dict)
    pickle_save(path, ref)
    return ref, len(ref.stages)


def scale_factors(ref_stage, stage, ref_module_mm: float, module_mm: float) -> dict:
    """The factors that turn the reference stage's unworn pass into ``stage``'s (module doc):
    loads and rates ``q``, pressures ``p``, half widths ``b``, sliding speeds ``v``, lengths ``s``."""
    s = module_mm / ref_module_mm
    fq = stage.load_n_mm / ref_stage.load_n_mm
    fe = stage.ec_mpa / ref_stage.ec_mpa
    return {"q": fq, "p": math.sqrt(fq * fe / s), "b": math.sqrt(fq * s / fe),
            "v": stage.omega1_rad_s / ref_stage.omega1_rad_s * s, "s": s}


def scaled_pass(ref_stage, ref_pass, stage, ref_module_mm: float | None = None, module_mm: float | None = None):
    """The unworn mesh pass of ``stage`` from its geometry's reference pass (module doc); without the
    modules, the same module (the lengths unchanged)."""
    f = scale_factors(ref_stage, stage, ref_module_mm or 1.0, module_mm or ref_module_mm or 1.0)
    raw = ref_pass.p_max_raw_mpa
    return replace(ref_pass, rate1=ref_pass.rate1 * f["q"], rate2=ref_pass.rate2 * f["q"],
                   load_n_mm=ref_pass.load_n_mm * f["q"], p_max_mpa=ref_pass.p_max_mpa * f["p"],
                   b_mm=ref_pass.b_mm * f["b"], sliding_mm_s=ref_pass.sliding_mm_s * f["v"],
                   xi_mm=ref_pass.xi_mm * f["s"], shift_mm=ref_pass.shift_mm * f["s"],
                   rho1_mm=ref_pass.rho1_mm * f["s"], rho2_mm=ref_pass.rho2_mm * f["s"],
                   p_max_raw_mpa=None if raw is None else raw * f["p"])
