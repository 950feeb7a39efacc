"""The public API of each package: ``__all__`` resolvable, and package imports stay light.

Each package ``__init__`` lists its public submodules and re-exports their main names lazily
(PEP 562 ``__getattr__``). Importing a package must not import its submodules or any other
layer (``lifepredict --help`` start-up; ``lifepredict.physics`` must not pull in upper layers).
"""
import importlib
import json
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("lifepredict.physics", "lifepredict.calibration", "fem", "surrogate", "lifepredict.gears",
            "lifepredict.report")


@pytest.mark.parametrize("name", PACKAGES)
def test_all_lists_existing_public_modules(name):
    pkg = importlib.import_module(name)
    modules = {m.name for m in pkgutil.iter_modules(pkg.__path__) if not m.name.startswith("_")}
    listed = set(pkg._SUBMODULES)
    # No stale entry (a listed module that does not exist breaks ``from pkg import *``). A new
    # module should be added to _SUBMODULES too; that direction is not enforced while several
    # people add modules at once (a missing entry only hides it from ``import *``).
    assert listed <= modules, f"{name}: drop {sorted(listed - modules)} from _SUBMODULES"
    assert set(pkg.__all__) == listed | set(pkg._EXPORTS)


@pytest.mark.parametrize("name", PACKAGES)
def test_every_exported_name_is_the_submodules_object(name):
    pkg = importlib.import_module(name)
    for export, module in pkg._EXPORTS.items():
        sub = importlib.import_module(f"{name}.{module}")
        assert getattr(pkg, export) is getattr(sub, export), f"{name}.{export}"
    for module in pkg._SUBMODULES:
        assert getattr(pkg, module) is importlib.import_module(f"{name}.{module}")
    with pytest.raises(AttributeError):
        getattr(pkg, "no_such_name")


def test_package_imports_load_nothing_else():
    # A fresh interpreter: after importing each package, which of our modules are loaded?
    code = (
        "import json, sys\n"
        "ours = lambda: sorted(m for m in sys.modules if m.split('.')[0] in ('lifepredict', 'fem', 'surrogate'))\n"
        "out = {}\n"
        "import lifepredict; out['lifepredict'] = ours()\n"
        f"for name in {list(PACKAGES)!r}:\n"
        "    __import__(name); out[name] = ours()\n"
        "heavy = [m for m in ('scipy', 'sklearn', 'skfem', 'matplotlib', 'pandas') if m in sys.modules]\n"
        "print(json.dumps({'loaded': out, 'heavy': heavy}))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert res["loaded"]["lifepredict"] == ["lifepredict"]
    seen = {"lifepredict"}
    for name in PACKAGES:
        new = set(res["loaded"][name]) - seen
        # the package itself, for a subpackage its parent, and the tiny lazy-export helper
        # (lifepredict.lazy, base layer, imports nothing); no submodule, no other layer
        allowed = {name, name.split(".")[0], "lifepredict", "lifepredict.lazy"}
        assert new <= allowed, f"import {name} also loaded {sorted(new - allowed)}"
        seen |= new
    assert res["heavy"] == [], f"package imports loaded {res['heavy']}"


def test_readme_style_imports_work():
    from lifepredict.calibration import WearTest, fit_kd  # noqa: F401
    from lifepredict.gears import load_scene, predict_life  # noqa: F401
    from lifepredict.physics import decide, effective_modulus_mpa, get_material, pin_wear  # noqa: F401

    assert decide.__module__ == "lifepredict.physics.criterion"
    assert predict_life.__module__ == "lifepredict.gears.life"
