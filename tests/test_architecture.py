"""The layer rule (CONTRIBUTING.md): base (errors; files, progress, schema, lazy, versions) ->
physics -> calibration -> fem -> surrogate -> gears -> report -> design -> cli, imports pointing
down only, CLI commands independent, no cycles anywhere; CONTRIBUTING.md's layer list is the
contract's (parsed and compared).

The contracts live in pyproject.toml ([tool.importlinter]) and are checked by import-linter on
the real import graph (every module, also those no test imports). The contracts are shown to
bite: a reverse import or a cycle planted in a temporary copy of the sources breaks them.
"""
import os
import re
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


def _contributing_layers() -> list:
    """The layers of CONTRIBUTING.md's fenced block under "## The layer rule": one per line that
    does not start with a space (a description's continuation does), the part before the first
    run of two spaces, each layer as its list of modules (``a : b``)."""
    text = (ROOT / "CONTRIBUTING.md").read_text(encoding="utf-8")
    section = text.split("## The layer rule", 1)[1]
    block = section.split("```", 2)[1]
    layers = []
    for line in block.splitlines()[1:]:          # the first line: the fence's language tag (none)
        if not line.strip() or line[0].isspace():
            continue
        layers.append([m.strip() for m in re.split(r"\s{2,}", line.strip(), maxsplit=1)[0].split(":")])
    return layers


def _contract_layers() -> list:
    import tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    contract = next(c for c in config["tool"]["importlinter"]["contracts"] if c["id"] == "layers")
    return [[m.strip() for m in layer.split(":")] for layer in contract["layers"]]


def test_contributing_layer_list_is_the_contract():
    """CONTRIBUTING.md's layer list names the layers of the import-linter contract, in its order."""
    assert _contributing_layers() == _contract_layers()


def test_contributing_layer_parser_sees_a_difference(monkeypatch):
    """The comparison bites: a layer missing from the document's block is a difference."""
    text = (ROOT / "CONTRIBUTING.md").read_text(encoding="utf-8")
    assert "\nlifepredict.design " in text
    changed = text.replace("\nlifepredict.design ", "\n  lifepredict.design ", 1)
    original = Path.read_text
    monkeypatch.setattr(Path, "read_text", lambda self, *a, **k: changed if self.name == "CONTRIBUTING.md"
                        else original(self, *a, **k))
    assert _contributing_layers() != _contract_layers()
