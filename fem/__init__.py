"""FE contact and wear on scikit-fem (docs/theory.md §5, §6).

Contact: graded meshes (``meshes``), elasticity (plane strain, axisymmetric, 3D:
``elasticity``), frictional deformable-deformable contact on condensed compliance
(``contact.ContactModel``: build once per mesh, ``solve`` many times; ``results.ContactResult``;
its bodies condensed in ``compliance``, factorised per the ``factor.Factor`` protocol, reused
through ``condensation_cache``),
pressure on both surfaces from the stress (``pressure``), the built-in contact scenes
(``scenes``: one ``build_*`` function per scene). Wear: the local Archard wear processor
(``wear.WearProcessor``, its files ``wear_outputs``), sliding-distance stepping (``stepping``), streamlines on the disc
(``streamlines``), re-meshing (``remesh``), checkpoints, the wear scenes and their presets
(``wear_scenes``), the worn pin's front/back asymmetry (``asymmetry``).

Layer: imports ``lifepredict.physics``, ``lifepredict.calibration`` and the base modules, never
the application (gears, report, CLI).
"""
from lifepredict.lazy import lazy_exports

_SUBMODULES = ('asymmetry', 'checkpoint', 'compliance', 'condensation_cache', 'contact', 'elasticity', 'factor',
               'halfspace', 'meshes', 'ordering', 'pressure', 'remesh', 'results', 'scenes', 'stepping',
               'streamlines', 'wear', 'wear_outputs', 'wear_scenes')

#: public name -> the submodule that defines it (re-exported lazily)
_EXPORTS = {
    "ContactModel": "contact",
    "ContactResult": "results",
    "build_sphere_axi": "scenes", "build_cylinder_2d": "scenes", "build_pin_on_disc_3d": "scenes",
    "build_ring_on_ring": "scenes",
    "ContactScene": "scenes", "RingGeometry": "scenes",
    "WearProcessor": "wear", "FEWearHistory": "wear",
    "WearScene": "wear_scenes", "build_wear_run": "wear_scenes",
    "simulate_pin_wear": "wear_scenes",
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _SUBMODULES, _EXPORTS, globals())
