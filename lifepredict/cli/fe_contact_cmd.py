"""``lifepredict fe contact``: one frictional FE contact solve of a built-in scene (fem/scenes.py)."""
from __future__ import annotations

import argparse
import math
import time

from lifepredict.errors import InputError, require_nonnegative, require_positive
from lifepredict.cli.common import (add_json_flag, add_material_args, add_max_memory_flag, emit, guarded,
                                    material_from_args, progress)

#: Scenes modelled axisymmetric: sliding friction breaks the symmetry, so they cannot carry it.
AXISYMMETRIC = ("sphere-axi", "ring-on-ring")
#: Files ``--out`` holds after a run (an earlier run's set is replaced as a whole).
OWNED = ("*.vtu", "*.xdmf", "*.h5", "result.json")

SCENE_CHOICES = ("sphere-axi", "cylinder-2d", "pin-on-disc-3d", "ring-on-ring", "gear-pair")


def register(verbs) -> None:
    p = verbs.add_parser(
        "contact", help="FE contact of a sphere, cylinder, pin-on-disc or ring-on-ring against Hertz",
        description="Deformable-deformable Signorini contact with Coulomb friction in gross sliding "
                    "(infinitesimal sliding along +x), solved exactly by an active-set method on the "
                    "condensed compliance. Prints the FE result next to the Hertz closed form.",
        epilog="Units: N, mm, MPa. cylinder-2d: --load is per unit length [N/mm]. ring-on-ring: --load is "
               "the total force on the whole ring [N] (default theory §6.1: 3000 MPa on the 6 mm top face = "
               "1.13e6 N), --radius the section radius (default 3 mm), materials default brass on steel-200. "
               "--mesh-size: element edge in the contact zone / Hertz contact radius (half width in 2D); "
               "defaults 0.05 (2D, axisymmetric, quadratic elements) and 0.15 (3D, trilinear).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--scene", required=True, choices=SCENE_CHOICES, help="contact scene")
    p.add_argument("--load", type=float, metavar="N",
                   help="normal load [N] (cylinder-2d: [N/mm]; ring-on-ring: optional, theory §6.1 default)")
    p.add_argument("--radius", type=float, metavar="MM",
                   help="pin tip / cylinder radius [mm] (ring-on-ring: section radius, default 3)")
    add_material_args(p, "pin")
    add_material_args(p, "disc")
    p.add_argument("--friction", type=float, default=0.0, metavar="MU",
                   help="Coulomb friction coefficient in gross sliding (pin slides in +x)")
    p.add_argument("--mesh-size", type=float, default=None, metavar="REL",
                   help="element size in the contact zone relative to the Hertz contact size")
    p.add_argument("--far-field", choices=("half-space", "clamped"), default="half-space",
                   help="half-space: Hertz idealisation (flat blocks, profile as gap, Boussinesq far field in "
                        "axisymmetric/3D); clamped: test rig (real profile, disc bottom fixed, pin top parallel)")
    p.add_argument("--gear", metavar="GEAR.toml", help="gear-pair: the gear scene (pair or planetary TOML)")
    p.add_argument("--stage", metavar="NAME", help="gear-pair: mesh stage of the scene (default: the first)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--roll-angle", type=float, metavar="DEG",
                       help="gear-pair: involute roll angle of gear 1 at the reference contact (xi = rb1 * angle)")
    where.add_argument("--position-mm", type=float, metavar="XI",
                       help="gear-pair: contact position on the line of action from T1 [mm]")
    p.add_argument("--out", metavar="DIR", help="write deformed pin and disc meshes with fields (and result.json)")
    p.add_argument("--format", choices=("vtu", "xdmf"), default="vtu", help="mesh file format for --out")
    add_max_memory_flag(p)
    add_json_flag(p)
    p.set_defaults(func=guarded(handler))


def _materials(args):
    if args.scene == "ring-on-ring":
        from lifepredict.physics.materials import get_material

        pin = get_material("brass") if args.pin_material is None and args.pin_e is None else None
        disc = get_material("steel-200") if args.disc_material is None and args.disc_e is None else None
        return (pin or material_from_args(args, "pin"), disc or material_from_args(args, "disc"))
    return material_from_args(args, "pin"), material_from_args(args, "disc")


def build_from_args(args):
    """The ContactScene for the parsed arguments (shared by the handler and scripts)."""
    from fem import scenes

    from lifepredict.schema import CASE_RANGES, check_contact_inputs, check_hertz_ratio, check_value

    pin, disc = _materials(args)
    mu = require_nonnegative("--friction", args.friction)
    mu = check_value("--friction", mu, CASE_RANGES["friction"])
    if mu > 0 and args.scene in AXISYMMETRIC:
        raise InputError(f"--friction {mu:g}: scene {args.scene} is axisymmetric and cannot carry sliding friction "
                         "(the sliding direction breaks the symmetry; the result would be the frictionless one); "
                         "use --scene pin-on-disc-3d (or cylinder-2d) for friction, or --friction 0")
    kw = {} if args.mesh_size is None else {"mesh_size": args.mesh_size}
    if args.scene != "ring-on-ring":
        if args.load is None:
            raise InputError(f"--load is required for scene {args.scene}")
        if args.radius is None:
            raise InputError(f"--radius is required for scene {args.scene}")
    # the schema's ranges for every scene (ring-on-ring too: both are optional there), before any
    # build; InputError.param names the parameter, guarded shows its flag
    check_contact_inputs(args.load, args.radius, None)
    if args.mesh_size is not None:
        check_value("mesh size", args.mesh_size, CASE_RANGES["mesh_size"], param="mesh_size")
    if args.scene in ("sphere-axi", "pin-on-disc-3d") and args.load is not None and args.radius is not None:
        from lifepredict.physics.hertz import sphere_on_flat
        from lifepredict.physics.materials import effective_modulus_mpa

        ec = effective_modulus_mpa(pin, disc)
        check_hertz_ratio(sphere_on_flat(args.load, args.radius, ec).a_mm, args.radius,
                          f"--load {args.load:g} N on --radius {args.radius:g} mm (Ec {ec:.4g} MPa)")
    # resource estimate before the build: refuse with the estimate and the limit
    from fem.memory import check_resources

    kind = {"sphere-axi": "axisymmetric", "ring-on-ring": "axisymmetric", "cylinder-2d": "2d",
            "pin-on-disc-3d": "3d"}[args.scene]
    default = 0.15 if kind == "3d" else 0.05
    size = args.mesh_size if args.mesh_size is not None else default
    scale = 1.0
    if args.scene == "pin-on-disc-3d":
        # the 3D grid is known exactly before the build (fem.scenes.pin_on_disc_3d_grid): scale the
        # size model to its node count (the 'clamped' blocks grade from the contact size to ~R)
        from fem.memory import estimate_fe

        kind = "3d" if args.far_field == "half-space" else "3d-clamped"
        grid = scenes.pin_on_disc_3d_grid(args.load, args.radius, pin, disc, far_field=args.far_field, **kw)
        scale = grid.nodes / max(estimate_fe(kind, size)[0], 1)
    check_resources(f"--mesh-size {size:g} (--far-field {args.far_field})" if args.scene == "pin-on-disc-3d"
                    else f"--mesh-size {size:g}", kind, size, args.max_memory, scale=scale)
    if args.scene == "sphere-axi":
        return scenes.build_sphere_axi(args.load, args.radius, pin, disc, far_field=args.far_field, friction=mu, **kw)
    if args.scene == "cylinder-2d":
        return scenes.build_cylinder_2d(args.load, args.radius, pin, disc, far_field=args.far_field, friction=mu,
                                        **kw)
    if args.scene == "pin-on-disc-3d":
        return scenes.build_pin_on_disc_3d(args.load, args.radius, pin, disc, far_field=args.far_field,
                                           friction=mu, **kw)
    return scenes.build_ring_on_ring(args.load, pin, disc, radius_mm=args.radius, friction=mu, **kw)


def handler(args) -> int:
    t0 = time.perf_counter()
    if args.out:
        from fem.results import check_export_format

        from lifepredict.files import check_output_dir

        check_export_format(args.format)
        check_output_dir(args.out, "--out")
    import contextlib

    from lifepredict.files import staged_output

    # --out locked and staged for the whole run: the meshes and result.json appear together, or not at all
    with staged_output(args.out, "--out", owned=OWNED) if args.out else contextlib.nullcontext() as stage:
        if args.scene == "gear-pair":
            return _gear_pair(args, t0, stage)
        return _solve(args, t0, stage)


def _solve(args, t0, stage) -> int:
    scene = build_from_args(args)
    model = scene.model
    if not args.json:
        progress(f"fe contact {scene.name}: {model.n_nodes} nodes, {model.n_candidates} candidate pairs, "
                 f"built in {model.build_s:.2f} s")
    res = model.solve(scene.load_n)
    wall = time.perf_counter() - t0
    hz = scene.hertz
    if scene.name == "cylinder-2d" or scene.name == "ring-on-ring":
        hertz = {"max_pressure_mpa": hz.p_max_mpa, "contact_radius_mm": hz.b_mm, "approach_mm": None,
                 "kind": "line contact (Johnson eq. 4.45), contact_radius_mm = half width b",
                 "load_per_length_n_per_mm": hz.load_per_length_n_per_mm}
    else:
        hertz = {"max_pressure_mpa": hz.p_max_mpa, "contact_radius_mm": hz.a_mm, "approach_mm": hz.approach_mm,
                 "kind": "sphere on flat (eq. 3.2)"}
    payload = {
        "scene": scene.name,
        "load_n": scene.load_n,
        "load_unit": "N/mm" if scene.name == "cylinder-2d" else "N",
        "friction": res.friction,
        "far_field": model.far_field,
        "mesh_size": scene.element_size_mm / scene.contact_size_mm,
        "element_size_mm": scene.element_size_mm,
        "max_pressure_mpa": res.max_pressure_mpa,
        "max_pressure_pin_mpa": float(res.pressure_pin_mpa.max()),
        "contact_radius_mm": res.contact_radius_mm,
        "contact_edges_mm": list(res.contact_edges_mm),
        "approach_mm": res.approach_mm,
        "total_force_n": res.total_force_n,
        "nodes": model.n_nodes,
        "dofs": model.n_dofs,
        "contact_candidates": model.n_candidates,
        "active_nodes": res.n_active,
        "iterations": res.iterations,
        "wall_s": wall,
        "build_s": model.build_s,
        "solve_s": res.solve_s,
        "hertz": hertz,
        "pressure_profile": {"x_mm": res.profile_x_mm, "p_mpa": res.profile_pressure_mpa},
    }
    if scene.notes:
        payload["notes"] = scene.notes
    if args.out:
        import json
        from pathlib import Path

        from fem.results import export_deformed

        from lifepredict.cli.common import to_jsonable

        paths = export_deformed(model, res, stage, fmt=args.format)
        (stage / "result.json").write_text(json.dumps(to_jsonable(payload), indent=2), encoding="utf-8")
        payload["files"] = [str(Path(args.out) / Path(p).name) for p in paths] + [str(Path(args.out) / "result.json")]
    text = (f"{scene.name}: p_max {res.max_pressure_mpa:.6g} MPa (Hertz {hertz['max_pressure_mpa']:.6g}), "
            f"contact radius {res.contact_radius_mm:.6g} mm (Hertz {hertz['contact_radius_mm']:.6g}), "
            f"approach {res.approach_mm:.6g} mm"
            + (f" (Hertz {hertz['approach_mm']:.6g})" if hertz["approach_mm"] else "")
            + f", force {res.total_force_n:.6g}, {model.n_nodes} nodes, {wall:.2f} s")
    emit(args, payload, text)
    return 0


def _gear_pair(args, t0, stage_dir=None) -> int:
    """Tooth-pair FE of one stage of a gear TOML at one mesh position (lifepredict.gears.fe.tooth_contact)."""
    from lifepredict.gears import fe as gear_fe
    from lifepredict.gears.geometry import load_gear_scene

    if not args.gear:
        raise InputError("--gear GEAR.toml is required for scene gear-pair")
    if args.roll_angle is None and args.position_mm is None:
        raise InputError("scene gear-pair needs --roll-angle DEG or --position-mm XI")
    mu = require_nonnegative("--friction", args.friction)
    kw = {} if args.mesh_size is None else {"mesh_size": require_positive("--mesh-size", args.mesh_size)}
    scene = load_gear_scene(args.gear)
    # the library's errors name their parameter (stage, position_mm, mesh_size): guarded shows the flag
    model, res, stage, xi = gear_fe.tooth_contact(scene, args.stage, roll_angle_deg=args.roll_angle,
                                                  position_mm=args.position_mm, friction=mu, **kw)
    names = (stage.gear1.name, stage.gear2.name)
    payload = {
        "scene": "gear-pair", "gear_file": args.gear, "stage": stage.name,
        "position_mm": xi, "roll_angle_deg": math.degrees(xi / stage.geometry.rb1_mm),
        "load_n_per_mm": stage.load_n_mm, "friction": mu,
        "max_pressure_mpa": res.max_pressure_mpa,
        "contact_half_width_mm": res.contact_half_width_mm,
        "load_share": res.load_share,
        "mesh_stiffness_n_mm_um": res.mesh_stiffness_n_mm_um,
        "transmission_error_um": res.transmission_error_um,
        "root_stress_mpa": {names[0]: res.root_stress_mpa["pinion"], names[1]: res.root_stress_mpa["gear"]},
        "pairs": [{"position_mm": q.xi_mm, "load_n_per_mm": q.load_n_mm, "max_pressure_mpa": q.max_pressure_mpa,
                   "contact_half_width_mm": q.half_width_mm, "radius1_mm": q.radius1_mm, "radius2_mm": q.radius2_mm}
                  for q in res.pairs],
        "dofs": res.n_dofs, "build_s": model.build_s, "solve_s": res.wall_s,
        "wall_s": time.perf_counter() - t0,
    }
    if args.out:
        import json
        from pathlib import Path

        from fem.tooth_contact import export_vtu

        from lifepredict.cli.common import to_jsonable

        target = stage_dir if stage_dir is not None else Path(args.out)   # staged by the handler
        paths = export_vtu(model, res, target, names=[n.split(" ")[0] for n in names], fmt=args.format)
        (target / "result.json").write_text(json.dumps(to_jsonable(payload), indent=2), encoding="utf-8")
        payload["files"] = [str(Path(args.out) / Path(p).name) for p in paths] + [str(Path(args.out) / "result.json")]
    text = (f"gear-pair {stage.name} at xi {xi:.6g} mm: p_max {res.max_pressure_mpa:.6g} MPa, half width "
            f"{res.contact_half_width_mm:.4g} mm, load share {', '.join(f'{v:.3f}' for v in res.load_share)}, "
            f"mesh stiffness {res.mesh_stiffness_n_mm_um:.4g} N/(mm um), TE {res.transmission_error_um:.4g} um, "
            f"root stress {names[0]} {res.root_stress_mpa['pinion']:.4g} / {names[1]} "
            f"{res.root_stress_mpa['gear']:.4g} MPa, {payload['wall_s']:.2f} s")
    emit(args, payload, text)
    return 0
