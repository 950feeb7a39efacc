"""``lifepredict fe contact``: JSON contract, scenes, export, bad input."""
import json

import meshio
import numpy as np
import pytest

from lifepredict.cli import main

SI = ["--pin-material", "si3n4", "--disc-material", "si3n4"]
KEYS = {"max_pressure_mpa", "contact_radius_mm", "approach_mm", "total_force_n", "nodes", "dofs", "wall_s",
        "hertz", "pressure_profile"}


def run_json(capsys, *argv):
    code = main(["fe", "contact", *map(str, argv), "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


def test_sphere_axi_json_contract(capsys):
    d = run_json(capsys, "--scene", "sphere-axi", "--load", 0.2, "--radius", 0.794, *SI, "--mesh-size", 0.1)
    assert KEYS <= set(d)
    assert set(d["pressure_profile"]) == {"x_mm", "p_mpa"}
    assert len(d["pressure_profile"]["x_mm"]) == len(d["pressure_profile"]["p_mpa"]) > 10
    # Hertz values in the JSON are the closed form (eq. 3.2), FE within the documented error
    assert d["hertz"]["max_pressure_mpa"] == pytest.approx(1168.88, rel=1e-4)
    assert d["max_pressure_mpa"] == pytest.approx(d["hertz"]["max_pressure_mpa"], rel=0.005)
    assert d["contact_radius_mm"] == pytest.approx(9.0386e-3, rel=0.01)
    assert d["total_force_n"] == pytest.approx(0.2)


def test_cylinder_and_ring_and_export(capsys, tmp_path):
    d = run_json(capsys, "--scene", "cylinder-2d", "--load", 5, "--radius", 5, *SI, "--friction", 0.3,
                 "--mesh-size", 0.2, "--out", tmp_path)
    assert d["load_unit"] == "N/mm" and d["hertz"]["approach_mm"] is None
    assert d["max_pressure_mpa"] == pytest.approx(d["hertz"]["max_pressure_mpa"], rel=0.01)
    pin = meshio.read(tmp_path / "pin.vtu")
    assert {"displacement_mm", "contact_pressure_mpa", "von_mises_mpa"} <= set(pin.point_data)
    assert np.max(pin.point_data["contact_pressure_mpa"]) == pytest.approx(d["max_pressure_pin_mpa"])
    assert json.loads((tmp_path / "result.json").read_text())["scene"] == "cylinder-2d"
    r = run_json(capsys, "--scene", "ring-on-ring", "--mesh-size", 0.2)
    assert r["load_n"] == pytest.approx(3000 * 6 * 2 * np.pi * 10)
    assert 11000 < r["max_pressure_mpa"] < 13500  # theory §6.1: peak ~12 GPa


@pytest.mark.parametrize("argv,word", [
    (["--scene", "sphere-axi", "--load", "0.2", "--radius", "0", *SI], "--radius"),
    (["--scene", "sphere-axi", "--load", "0.2", "--radius", "0.794", *SI, "--mesh-size", "2"], "--mesh-size"),
    (["--scene", "sphere-axi", "--radius", "0.794", *SI], "--load"),
    (["--scene", "sphere-axi", "--load", "0.2", "--radius", "0.794", *SI, "--friction", "-1"], "--friction"),
    (["--scene", "sphere-axi", "--load", "0.2", "--radius", "0.794", "--pin-material", "unobtainium",
      "--disc-material", "si3n4"], "unknown material"),
    (["--scene", "cylinder-2d", "--load", "1", "--radius", "-5", *SI], "--radius"),
    (["--scene", "pin-on-disc-3d", "--load", "0.2", "--radius", "0.794", *SI, "--mesh-size", "0.9"], "--mesh-size"),
    (["--scene", "ring-on-ring", "--radius", "0"], "--radius"),
    (["--scene", "ring-on-ring", "--load", "nan"], "load"),
    # contact radius not small against the sphere: a/R > 0.2
    (["--scene", "sphere-axi", "--load", "1e4", "--radius", "0.05", *SI], "radius 0.05 mm is too small"),
])
def test_bad_input_one_line_exit_2(capsys, argv, word):
    code = main(["fe", "contact", *argv, "--json"])
    err = capsys.readouterr().err
    assert code == 2
    assert word in err and len(err.strip().splitlines()) == 1


def test_xdmf_export_opens_with_meshio(capsys, tmp_path):
    """--format xdmf writes pin and disc XDMF (+HDF5, h5py is a dependency) that read back with the
    contact pressure field on both bodies."""
    argv = ["fe", "contact", "--scene", "sphere-axi", "--load", "0.2", "--radius", "0.794", *SI,
            "--mesh-size", "0.3", "--out", str(tmp_path), "--format", "xdmf", "--json"]
    code = main(argv)
    capsys.readouterr()
    assert code == 0
    pin = meshio.read(tmp_path / "pin.xdmf")
    disc = meshio.read(tmp_path / "disc.xdmf")
    assert pin.points.shape[0] > 0 and disc.points.shape[0] > 0
    assert float(abs(disc.point_data["contact_pressure_mpa"]).max()) > 0
    assert "contact_pressure_mpa" in pin.point_data
