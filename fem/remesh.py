"""Re-meshing only when needed, and mapping the wear state onto a new mesh (theory §5 sec. 4.4).

With small-strain contact the worn profile enters only through the gap, so wear is carried as
a gap offset on a fixed mesh (factorisation reused) until either
  (i) the wear since the last re-mesh approaches a fraction of the surface element height
      under the contact (the seed's delta criterion: beyond it the linearised gap of a worn
      element is no longer a faithful geometry), or
  (ii) the contact zone outgrows the refined zone of the graded mesh (pressure resolution
      would collapse to the coarse elements).
Then the graded mesh is regenerated (refined zone enlarged to cover the contact) and the
accumulated wear is mapped onto the new surface nodes: linear interpolation of the nodal
wear depth, then rescaled so the worn volume sum(h * area) is unchanged (mapping must not
create or destroy worn material; the Archard volume check depends on it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import LinearNDInterpolator, NearestNDInterpolator, RegularGridInterpolator

from lifepredict.errors import require_positive


class ZoneExceeded(RuntimeError):
    """A contact solve found the contact at the rim of the refined zone: re-mesh and retry."""


@dataclass(frozen=True)
class RemeshPolicy:
    """``height_fraction``: re-mesh when wear since the last re-mesh reaches this fraction of the
    smallest surface element height in contact; ``zone_fraction``: when the contact radius
    exceeds this fraction of the refined-zone radius; ``growth``: new refined radius =
    growth * contact radius."""

    height_fraction: float = 0.5
    zone_fraction: float = 0.8
    growth: float = 1.6
    enabled: bool = True

    def __post_init__(self):
        require_positive("re-mesh height fraction", self.height_fraction)
        require_positive("re-mesh zone fraction", self.zone_fraction)
        if self.growth <= 1.0:
            raise ValueError("re-mesh growth must be > 1")

    def reason(self, model, wear_since_remesh_mm: np.ndarray, contact_radius_mm: float) -> str:
        """Why the model must be rebuilt now ('' if it need not)."""
        if not self.enabled:
            return ""
        if contact_radius_mm > self.zone_fraction * model.refined_radius_mm:
            return (f"contact radius {contact_radius_mm:.4g} mm > {self.zone_fraction:g} x refined zone "
                    f"{model.refined_radius_mm:.4g} mm")
        worst = float(np.max(wear_since_remesh_mm / model.element_height_mm)) if wear_since_remesh_mm.size else 0.0
        if worst >= self.height_fraction:
            return f"wear reached {worst:.2f} of the surface element height (limit {self.height_fraction:g})"
        return ""

    def new_refined_radius(self, model, contact_radius_mm: float) -> float:
        if contact_radius_mm > self.zone_fraction * model.refined_radius_mm:
            return self.growth * contact_radius_mm
        return model.refined_radius_mm


def map_nodal_field(old_coords, old_area, values, new_coords, new_area, fronts_mm=()) -> np.ndarray:
    """Map a nodal wear depth to new nodes: linear interpolation, volume-conserving rescale.

    ``*_coords``: (n,) or (n, 1) radii/lateral positions for 2D/axisymmetric models, (n, 2) for 3D
    surfaces. 3D surface nodes of a tensor grid (the structured contact meshes; grid points missing
    from the node set, outside the candidate disc, hold 0: no contact, no wear) are mapped
    bilinearly on that grid, which keeps the x -> -x mirror symmetry of a sliding contact (a
    Delaunay triangulation of a tensor grid picks its diagonals arbitrarily and left a spurious
    front/back asymmetry of 2e-3 in the worn-centroid index after 5 re-meshes, a third of the
    physical one at Pi_s = 0.005); wear outside the old grid is 0. Scattered nodes: linear on a
    Delaunay triangulation, nearest value outside it. ``fronts_mm`` (2D/axisymmetric): sub-node positions of the wear front (the contact
    edge of a growing contact). Wear starts where the contact first reaches, so it falls to zero
    AT the front, which lies between the last worn node and the first unworn one; plain nodal
    interpolation would spread it out to the unworn node and widen the worn flat by up to a node
    spacing. A front is inserted as a zero of the interpolant only where it lies strictly inside
    such a worn/unworn node interval. Outside the old node cloud the nearest value is used (the
    old mesh covered the whole worn region, so this only matters at the far rim, wear zero).
    """
    old_c = np.asarray(old_coords, dtype=float)
    new_c = np.asarray(new_coords, dtype=float)
    v = np.asarray(values, dtype=float)
    if old_c.ndim == 1 or old_c.shape[1] == 1:
        xs, vs = wear_knots(old_c, v, fronts_mm)
        mapped = np.interp(new_c.reshape(-1), xs, vs)
    else:
        mapped = _map_on_tensor_grid(old_c, v, new_c)
        if mapped is None:
            lin = LinearNDInterpolator(old_c, v, fill_value=np.nan)
            mapped = lin(new_c)
            bad = ~np.isfinite(mapped)
            if np.any(bad):
                mapped[bad] = NearestNDInterpolator(old_c, v)(new_c[bad])
    vol_old = float(np.sum(v * np.asarray(old_area)))
    vol_new = float(np.sum(mapped * np.asarray(new_area)))
    if vol_new > 0 and vol_old > 0:
        mapped *= vol_old / vol_new
    return mapped


def _map_on_tensor_grid(old_c, v, new_c):
    """Bilinear map of a field on (a subset of) a tensor grid of 2D points; None if not a grid."""
    scale = max(float(np.ptp(old_c)), 1e-300)
    xs, ix = np.unique(np.round(old_c[:, 0] / (1e-9 * scale)), return_inverse=True)
    ys, iy = np.unique(np.round(old_c[:, 1] / (1e-9 * scale)), return_inverse=True)
    if xs.size < 2 or ys.size < 2 or np.unique(ix * ys.size + iy).size != len(v):
        return None
    grid = np.zeros((xs.size, ys.size))
    grid[ix, iy] = v
    # the rounded keys only group the nodes into grid lines; each line's coordinate is the mean of
    # its nodes' own coordinates (a rounded coordinate moved the axes by up to 5e-10 of the mesh size,
    # which a few re-meshes amplified into 5.5e-6 of p_max between library builds)
    axes = tuple(np.bincount(k, weights=old_c[:, d]) / np.bincount(k) for d, k in enumerate((ix, iy)))
    interp = RegularGridInterpolator(axes, grid, bounds_error=False, fill_value=0.0)
    return np.clip(interp(new_c), 0.0, None)


def wear_knots(coords, values, fronts_mm=()) -> tuple[np.ndarray, np.ndarray]:
    """(x, h): the piecewise-linear interpolant of a nodal wear depth on a line of nodes
    (2D/axisymmetric), with the sub-node wear fronts inserted as zeros (see ``map_nodal_field``).
    The same interpolant maps the wear onto new nodes and, for a worn-profile re-mesh, shapes
    the new mesh's faces (``fem.wear_scenes``), so geometry and mapped wear agree."""
    xo = np.asarray(coords, dtype=float).reshape(-1)
    v = np.asarray(values, dtype=float)
    order = np.argsort(xo)
    xs, vs = xo[order], v[order]
    for front in fronts_mm:
        k = int(np.searchsorted(xs, front))
        if 0 < k < xs.size and xs[k - 1] < front < xs[k] and (vs[k - 1] > 0) != (vs[k] > 0):
            xs, vs = np.insert(xs, k, front), np.insert(vs, k, 0.0)
    return xs, vs
