"""FE Wear-Processor on the scikit-fem contact core: Argatov, Archard volumes, ring-on-ring, CLI."""
import json
import math

import numpy as np
import pytest

from fem.wear import argatov_contact_radius_mm, ring_rigid_flattening
from fem.wear_scenes import build_wear_run, load_scene
from lifepredict.cli import main
from lifepredict.physics.hertz import line_contact, sphere_on_flat


def _run(sc, n_out=11, **kw):
    run = build_wear_run(sc, **kw)
    return run, run.processor.run(sc.distance_mm, n_out=n_out)


def test_sphere_on_flat_argatov_fe():
    # Elastic Si3N4 sphere wearing on a flat to s = 200 mm, where a grows > 3x. Argatov (Wear 271
    # (2011) 1147): a^4 = a0^4 + 4 kD F s R / pi, the 2 %. The formula is exact in the
    # rigid limit (worn cap volume pi a^4/(4R) = kD F s) and at s = 0 (a0 = Hertz); in between the
    # elastic radius is larger by up to 1.2 % (s ~ 20 mm, converged boundary-element run, docs/
    # fe_wear.md), so 2 % leaves ~0.8 % for the FE (edge located from the loaded gap, sub-node).
    sc = load_scene("sphere-on-flat", distance_mm=200.0, mesh_size=0.04)
    run, h = _run(sc)
    s = np.array(h.distance_mm)
    a0 = sphere_on_flat(sc.load_n, sc.pin_radius_mm, sc.ec_mpa).a_mm
    ref = argatov_contact_radius_mm(a0, sc.kd_pin, sc.load_n, s, sc.pin_radius_mm)
    assert ref[-1] / ref[0] > 3.0
    np.testing.assert_allclose(h.contact_radius_mm, ref, rtol=0.02)
    assert abs(h.contact_radius_mm[0] / a0 - 1) < 0.005                # elastic start: Hertz a0
    # Worn volume == kD F s (0.5 %): force balance in each implicit solve makes it exact.
    np.testing.assert_allclose(h.volume_mm3["pin"][1:], sc.kd_pin * sc.load_n * s[1:], rtol=0.005)
    assert h.remeshes >= 2 and any("axisymmetric" in d for d in run.decisions)


def test_pin_on_disc_volumes_and_negligible_disc_wear():
    sc = load_scene("pin-on-disc", distance_mm=20.0)
    run, h = _run(sc, n_out=3)
    s = h.distance_mm[-1]
    for body, kd in (("pin", sc.kd_pin), ("disc", sc.kd_disc)):
        # disc: eq. 4.10 streamline integral; trapezoid on 121 x 161 points (< 0.5 %).
        assert abs(h.volume_mm3[body][-1] / (kd * sc.load_n * s) - 1) < 0.005, body
    # Disc depth ~ 2a/(2 pi R_wt) of the pin's for equal kD: negligible (theory §6.2).
    assert h.max_wear_mm["disc"][-1] < 0.02 * h.max_wear_mm["pin"][-1]
    assert h.max_pressure_mpa[-1] < 0.5 * h.max_pressure_mpa[0]       # pressure flattens


def test_ring_on_ring_ratio_rigid_limit_and_pressure():
    # theory §6.1 geometry at 1/10 of the top pressure and 10x kD, so that the worn half width
    # reaches several Hertz half widths (a/b ~ 4.6) before the 3 mm section is worn through.
    # (At the reference load b = 0.93 mm and a/b <= 1.7 at 6e5 rotations: elasticity always matters.)
    sc = load_scene("ring-on-ring", kd_pin=8e-12, kd_disc=2e-12, top_pressure_mpa=300.0, distance_mm=3.0e7,
                    mesh_size=0.15)
    run, h = _run(sc, n_out=11)
    up, lo = np.array(h.max_wear_mm["pin"]), np.array(h.max_wear_mm["disc"])
    np.testing.assert_allclose(up[1:] / lo[1:], 4.0, rtol=1e-6)       # same p and ds: ratio of kD
    q = sc.ring_load_n / (2 * math.pi * sc.mean_radius_mm)
    hz = line_contact(q, sc.pin_radius_mm, sc.ec_mpa)
    assert abs(h.max_pressure_mpa[0] / hz.p_max_mpa - 1) < 0.05      # Hertz-like start
    # Falls as it conforms: to a fifth of Hertz. Once the distribution is flat, which node carries
    # the largest nodal pressure changes from output to output (a few % up or down), so the fall
    # is checked output to output early and over two outputs later.
    pmax = np.array(h.max_pressure_mpa)
    assert pmax[-1] < 0.25 * pmax[0] and np.all(pmax[1:5] < pmax[:4]) and np.all(pmax[2:] < pmax[:-2])
    a, total, _, _ = ring_rigid_flattening(sc.kd_pin, sc.kd_disc, q, sc.pin_radius_mm, np.array(h.distance_mm[1:]))
    ratio = (up[1:] + lo[1:]) / total
    # Rigid flattening (both surfaces wearing) vs elastic FE. Elastic regime, a_rigid < 2.5 b:
    # the elastic approach spreads the load wider than the rigid flat, the FE central wear is
    # clearly lower (measured 4.5 % at a = 2.1 b). Rigid-like regime a_rigid >= 4 b: within 1 %
    # (the FE mesh/step error, test_fem_wear_remesh). In between the deviation shrinks steadily.
    elastic, rigid_like = a / hz.b_mm < 2.5, a / hz.b_mm >= 4.0
    assert elastic.any() and rigid_like.sum() >= 2
    assert np.all(ratio[elastic] < 0.97)
    assert np.all(np.abs(ratio[rigid_like] - 1) < 0.01)
    assert np.all(np.diff(np.abs(ratio - 1)[a / hz.b_mm < 4.0]) < 0)
    load = sc.ring_load_n
    for body, kd in (("pin", sc.kd_pin), ("disc", sc.kd_disc)):
        # sliding 2 pi r per rotation vs s at the mean radius: O((a/R)^2) ~ 0.3 % here.
        assert abs(h.volume_mm3[body][-1] / (kd * load * h.distance_mm[-1]) - 1) < 0.005


def test_ring_on_ring_spec_load_start():
    # theory §6.1 as specified (3000 MPa on the top face): initial pressure Hertzian, peak ~12 GPa
    # (line contact 12.3 GPa, 5 %: the edge elements at mesh size 0.1 b); it falls as wear
    # conforms the rings; brass wears 4x steel; at a ~ 1.1 b the rigid flattening closed form
    # overestimates the wear strongly (elastic regime, FE/rigid measured 0.59).
    sc = load_scene("ring-on-ring")
    sc = load_scene("ring-on-ring", distance_mm=6e4 * sc.rotation_mm)
    _, h = _run(sc, n_out=2)
    q = sc.ring_load_n / (2 * math.pi * sc.mean_radius_mm)
    hz = line_contact(q, sc.pin_radius_mm, sc.ec_mpa)
    assert abs(h.max_pressure_mpa[0] / hz.p_max_mpa - 1) < 0.05 and 11e3 < hz.p_max_mpa < 13e3
    assert h.max_pressure_mpa[1] < 0.95 * h.max_pressure_mpa[0]
    up, lo = h.max_wear_mm["pin"][1], h.max_wear_mm["disc"][1]
    assert up / lo == pytest.approx(4.0, rel=1e-6)
    _, total, _, _ = ring_rigid_flattening(sc.kd_pin, sc.kd_disc, q, sc.pin_radius_mm, h.distance_mm[1])
    assert (up + lo) / total < 0.8


def test_cli_json_contract(capsys, tmp_path):
    code = main(["fe", "wear", "--scene", "sphere-on-flat", "--distance", "5", "--json", "--no-progress",
                 "--out", str(tmp_path)])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("distance_mm", "pin_wear_mm", "disc_wear_mm", "contact_radius_mm", "max_pressure_mpa",
                "contact_solves", "remeshes", "wall_s", "worn_volume_mm3", "archard_volume_mm3"):
        assert key in out
    n = len(out["distance_mm"])
    assert n == 21 and out["distance_mm"][-1] == 5.0
    for key in ("pin_wear_mm", "disc_wear_mm", "contact_radius_mm", "max_pressure_mpa"):
        assert len(out[key]) == n and all(np.isfinite(out[key])), key
    assert set(out["worn_volume_mm3"]) == set(out["archard_volume_mm3"]) == {"pin", "disc"}
    assert isinstance(out["contact_solves"], int) and isinstance(out["remeshes"], int) and out["wall_s"] > 0
    assert out["disc_wear_mm"] == [0.0] * n and out["worn_volume_mm3"]["disc"] == 0.0   # kD disc = 0
    assert abs(out["worn_volume_mm3"]["pin"] / out["archard_volume_mm3"]["pin"] - 1) < 0.005
    assert (tmp_path / "wear_history.parquet").is_file() and (tmp_path / "wear_profile_0000.vtu").is_file()
    assert main(["fe", "wear", "--scene", "sphere-on-flat", "--distance", "-1", "--json"]) == 2


def test_pin_on_disc_against_giwm():
    # theory §6.2 / Fig. 5.12: FE faster early (Hertz peak vs GIWM mean pressure), then parallel,
    # difference "tens of nm" at 71.36 mm (dissertation ~25 nm).
    from lifepredict.physics.giwm import pin_wear

    sc = load_scene("pin-on-disc", distance_mm=71.36)
    _, h = _run(sc, n_out=9)
    s = np.array(h.distance_mm)
    g = pin_wear(sc.load_n, sc.pin_radius_mm, sc.ec_mpa, sc.kd_pin, 71.36, step_mm=71.36 / 2000)
    diff = np.array(h.max_wear_mm["pin"]) - np.interp(s, g.distance_mm, g.wear_depth_mm)
    assert 10e-6 < diff[-1] < 60e-6                       # tens of nm
    assert np.all(diff[1:] > 0)                            # FE ahead from the start
    # parallel later: the gap changes by < 15 % of itself over the second half
    assert abs(diff[-1] - diff[len(s) // 2]) < 0.15 * diff[-1]


def test_cli_resume_after_kill_reproduces_uninterrupted(capsys, tmp_path):
    # A real interruption: the CLI in a subprocess, checkpointing every step, killed (SIGKILL)
    # once a checkpoint exists; `--resume` then must give the uninterrupted run's JSON.
    import os
    import signal
    import subprocess
    import sys
    import time

    cmd = ["fe", "wear", "--scene", "sphere-on-flat", "--distance", "15", "--n-out", "4", "--json", "--no-progress"]
    assert main(cmd + ["--out", str(tmp_path / "full")]) == 0
    full = json.loads(capsys.readouterr().out)
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-c", "import sys; from lifepredict.cli import main; sys.exit(main())",
                             *cmd, "--out", str(out), "--checkpoint-every", "0"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env={**os.environ})
    ckpt = out / "checkpoint.npz"
    deadline = time.monotonic() + 120
    while not ckpt.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL and ckpt.exists()     # it really was interrupted
    assert not (out / "wear_history.csv").exists()
    assert main(cmd + ["--out", str(out), "--resume"]) == 0
    resumed = json.loads(capsys.readouterr().out)
    assert any("resumed from" in line for line in resumed["log"])
    for key in ("distance_mm", "pin_wear_mm", "disc_wear_mm", "contact_radius_mm", "max_pressure_mpa",
                "contact_solves", "remeshes", "steps", "worn_volume_mm3", "archard_volume_mm3"):
        assert resumed[key] == full[key], key
