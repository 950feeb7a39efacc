"""Design exploration: life maps of a gear scene over a sweep of its keys (``lifepredict design``).

``spec``: the ``--vary`` axes, grid / seeded LHS designs, per-design scene dicts and their
content hashes. ``model``: the ``LifeModel`` interface with the direct simulation
(``DirectLifeModel``); ``scaled_model``: the exact-scaling fast path (``ScaledLifeModel``);
``runner``: the result cache and the parallel map of design evaluations.
``surrogate_model``: the gear wear surrogate as report runs it (``SurrogateLifeModel``, the
default; scaled fallback outside its envelope). ``sweep``: a
whole design run (evaluate, feasible set, recommended design, sensitivities,
verification, files). ``page``: design.html. See docs/design.md.
"""
