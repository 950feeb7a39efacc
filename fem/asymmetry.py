"""Front/back asymmetry of a worn pin (theory §6.4, dissertation sec. 5.3 and Fig. 5.14).

The GIWM assumes axisymmetric wear. With friction, a compliant pin on a stiffer disc sees its
pressure shifted toward the leading edge (normal-tangential coupling through the Dundurs
parameter beta, Johnson 1985 sec. 7.2), so it wears more on its front side; as wear conforms
the pin to the disc the worn cap becomes a flat, symmetric one and the asymmetry fades. This
module measures it on the pin's nodal wear depth of the 3D model (x along sliding: the pin's
front is +x).

Index (primary, ``centroid_shift``):  I = x_c / a,  x_c = sum(x_i h_i A_i) / sum(h_i A_i),
the shift of the worn volume's centroid along the sliding direction over the contact radius a
(a = sqrt(A_c/pi) from the contact area A_c, see ``equivalent_contact_radius_mm``).
It is an integral (robust to the node-level ripple that a pointwise front/back difference picks
up at the contact edge), dimensionless, signed (+: more wear at the front), and exactly 0 for a
profile symmetric about x = 0 -- which is what mu = 0, or identical materials (beta = 0) in the
half-space setting, give by symmetry. Also reported:
  * ``front_back``: (V_front - V_back)/(V_front + V_back), worn volume ahead of / behind x = 0;
  * ``centerline``: max over mirror points +-x on the centre line y = 0 (|x| <= a) of
    (h(x) - h(-x)) / h_max, the quantity read off Fig. 5.14.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lifepredict.errors import InputError


@dataclass(frozen=True)
class WearAsymmetry:
    """Front/back asymmetry measures of a worn pin (see module docstring); all dimensionless."""

    centroid_shift: float
    front_back: float
    centerline: float
    contact_radius_mm: float

    @property
    def index(self) -> float:
        """The asymmetry index used by the threshold calibration: ``centroid_shift``."""
        return self.centroid_shift


def wear_asymmetry(coords_mm, wear_mm, area_mm2, contact_radius_mm: float) -> WearAsymmetry:
    """Asymmetry of the nodal pin wear ``wear_mm`` on the 3D contact nodes ``coords_mm`` (n, 2)
    (x along sliding, y across), nodal area weights ``area_mm2``, contact radius [mm]."""
    c = np.asarray(coords_mm, dtype=float)
    h = np.asarray(wear_mm, dtype=float)
    w = np.asarray(area_mm2, dtype=float)
    if c.ndim != 2 or c.shape[1] != 2:
        raise InputError("wear asymmetry needs the 3D contact nodes (n, 2): an axisymmetric model is symmetric "
                         "by construction")
    if not (h.shape == w.shape == (c.shape[0],)):
        raise InputError(f"wear ({h.shape}) and areas ({w.shape}) must have one value per node ({c.shape[0]})")
    a = float(contact_radius_mm)
    if not a > 0:
        raise InputError(f"contact radius must be > 0, got {a:g}")
    x, y = c[:, 0], c[:, 1]
    vol = h * w
    total = float(vol.sum())
    if not total > 0:
        raise InputError("no wear: the asymmetry of an unworn pin is undefined")
    shift = float(np.sum(x * vol) / total) / a
    front, back = float(vol[x > 0].sum()), float(vol[x < 0].sum())
    fb = (front - back) / (front + back)
    # centre line: nodes on y = 0 paired with their mirror image x -> -x (the grids are symmetric)
    scale = max(float(np.ptp(x)), 1e-300)
    line = np.flatnonzero(np.abs(y) <= 1e-9 * scale)
    xl, hl = x[line], h[line]
    key = np.round(xl / (1e-7 * scale)).astype(np.int64)
    lookup = dict(zip(key.tolist(), range(len(line))))
    diffs = [hl[i] - hl[lookup[-k]] for i, k in enumerate(key.tolist())
             if k > 0 and -k in lookup and xl[i] <= a * (1 + 1e-9)]
    hmax = float(np.max(h))
    centre = float(max(diffs, key=abs) / hmax) if diffs else 0.0
    return WearAsymmetry(shift, fb, centre, a)


def equivalent_contact_radius_mm(pressure_mpa, area_mm2) -> float:
    """sqrt(A_c / pi), A_c the area of the nodes in contact (whole-body nodal areas).

    Used to normalise the indices instead of the edge-extrapolated radius along the centre line:
    on a coarse quadratic mesh with a worn, flat-topped pressure an interior node can be open
    (g > 0, p = 0), which stops an edge search short; the contact area is not fooled by it."""
    p = np.asarray(pressure_mpa, dtype=float)
    return float(np.sqrt(np.sum(np.asarray(area_mm2, dtype=float)[p > 0]) / np.pi))


def run_asymmetry(run, hist, body: str = "pin") -> WearAsymmetry:
    """Asymmetry of ``body``'s wear at the last output of a 3D wear run (``fem.wear_scenes.WearRun``
    and its ``FEWearHistory``); the last profile lives on the processor's current model."""
    prof = hist.profiles[-1]
    model = run.processor.model
    if np.asarray(prof["coords_mm"]).ndim != 2 or np.asarray(prof["coords_mm"]).shape[1] != 2:
        raise InputError(f"run model is {run.model_kind!r}: wear asymmetry needs the 3D model")
    a = equivalent_contact_radius_mm(prof["pressure_mpa"], model.area_mm2)
    return wear_asymmetry(prof["coords_mm"], prof["wear_mm"][body], model.area_mm2, a)


def elastic_asymmetry(run) -> WearAsymmetry:
    """The same measures for the pressure of the unworn contact (one extra contact solve on the
    run's first model): the limit of the wear asymmetry for s -> 0 (Pi_s -> infinity), where the
    worn depth is proportional to the pressure. Call before ``run.processor.run``."""
    model = run.processor.model
    n = len(model.area_mm2)
    p = model.solve(np.zeros(n), np.zeros(n))
    return wear_asymmetry(model.coords_mm, p, model.area_mm2, equivalent_contact_radius_mm(p, model.area_mm2))
