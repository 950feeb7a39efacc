"""The layer rule (CONTRIBUTING.md): physics -> calibration -> fem -> surrogate -> gears ->
report -> cli, imports pointing down only, CLI commands independent, no cycles anywhere.

The contracts live in pyproject.toml ([tool.importlinter]) and are checked by import-linter on
the real import graph (every module, also those no test imports). The contracts are shown to
bite: a reverse import or a cycle planted in a temporary copy of the sources breaks them.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("lifepredict", "fem", "surrogate")


def lint_imports(root: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(root)}
    code = ("import sys; from importlinter.cli import lint_imports_command; "
            "sys.argv = ['lint-imports', 'pyproject.toml', '--no-cache']; lint_imports_command()")
    return subprocess.run([sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True,
                          timeout=300)


def copy_sources(tmp_path: Path) -> Path:
    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__", "data"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    return tmp_path


def test_contracts_are_kept():
    r = lint_imports(ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "3 kept, 0 broken" in r.stdout


@pytest.mark.parametrize("module, planted, contract", [
    # physics reaching up to the CLI: the layers contract breaks
    ("lifepredict/physics/hertz.py", "import lifepredict.cli.common", "imports point down only"),
    # fem reaching up to the gears
    ("fem/contact.py", "from lifepredict.gears import life", "imports point down only"),
    # a command importing another command
    ("lifepredict/cli/fit_cmd.py", "from lifepredict.cli import giwm_cmd", "independent"),
    # a cycle inside one layer (stepping <-> wear)
    ("fem/stepping.py", "from fem import wear", "no import cycles"),
])
def test_planted_violation_breaks_a_contract(tmp_path, module, planted, contract):
    root = copy_sources(tmp_path)
    path = root / module
    path.write_text(path.read_text(encoding="utf-8") + f"\n{planted}  # planted by the test\n", encoding="utf-8")
    r = lint_imports(root)
    assert r.returncode != 0, r.stdout
    broken = [line for line in r.stdout.splitlines() if line.endswith("BROKEN")]
    assert any(contract in line for line in broken), r.stdout
