"""lifepredict: dry sliding wear and life prediction for micro-machines.

Layering (imports point one way only):
  physics without FE  (lifepredict.physics.materials, .hertz, .giwm, .criterion, .calibrate, .window)
  -> fem              (meshes, elasticity, contact, wear processor)
  -> surrogate        (training data, models)
  -> application      (lifepredict.gears.geometry, .life, .report, .cli)
This package's __init__ imports nothing heavy so that ``fem`` may import the physics
modules without pulling in the application layer.
"""

__version__ = "0.1.0"
