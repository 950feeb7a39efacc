"""lifepredict: dry sliding wear and life prediction for micro-machines.

Subpackages by layer, imports pointing down only (contracts in pyproject.toml, checked by
tests/test_architecture.py; CONTRIBUTING.md, "The layer rule"):

  lifepredict.cli          the ``lifepredict`` command line, one module per command
  lifepredict.report       the lifetime report page
  lifepredict.gears        gear scenes, path of contact, flank wear, life
  surrogate, fem           (top-level packages) GP wear surrogate; scikit-fem contact and wear
  lifepredict.calibration  tribometer readers, kD fit, operating window
  lifepredict.physics      materials, Hertz, Sarkar, GIWM, criterion
  lifepredict.errors, .files, .progress   base modules used by every layer

The equations the code cites are in docs/theory.md. This ``__init__`` imports no subpackage,
so ``import lifepredict.physics`` costs only the physics and ``lifepredict --help`` stays fast.
"""

__version__ = "0.1.0"

__all__ = ["physics", "calibration", "gears", "report", "cli", "errors", "files", "progress",
           "__version__"]
