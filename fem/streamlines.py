"""Disc wear in a pin-on-disc test by integration along circular streamlines (theory §5, eq. 4.10).

Each disc point at radius r passes under the pin once per revolution, so per revolution
    dh_disc(r) = kD_disc * integral_0^{2 pi} p(r, phi) r dphi .
The pin's contact patch is tiny against the track radius (a/R_wt ~ 1e-2), so in the pin's local
frame (x along sliding, y radial outward, r = R_wt + y) the streamline through the patch is the
circle of radius r and r dphi is the arc length along it. We sample the pressure on a grid of
streamline points (eqs. 4.11-4.13: interpolation from the surface nodes, so the mesh need not
follow the streamlines) and integrate with the trapezoidal rule along each circle.

For a sliding increment ds (measured at R_wt) the disc makes ds/(2 pi R_wt) revolutions, hence
    dh_disc/ds (r) = kD_disc / (2 pi R_wt) * integral p r dphi .
The result lives on the streamline radii (the disc's own state: it is a track, not a field on the
pin's nodes); ``to_nodes`` maps it back onto the contact nodes as a gap offset.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import LinearNDInterpolator


@dataclass
class StreamlineTrack:
    """Streamline grid for the disc wear track of a pin-on-disc test.

    ``y_mm``: streamline offsets from the track radius (radial coordinate in the pin frame);
    ``track_radius_mm``: R_wt; ``node_xy_mm``: (n, 2) contact-node positions (x sliding, y radial);
    ``n_phi``: points per streamline across the patch; ``half_model``: nodes cover y >= 0 only
    (model cut on the sliding plane), the pressure is mirrored.
    """

    y_mm: np.ndarray
    track_radius_mm: float
    node_xy_mm: np.ndarray
    x_extent_mm: float
    n_phi: int = 81
    half_model: bool = False

    def __post_init__(self):
        self.y_mm = np.asarray(self.y_mm, dtype=float)
        xy = np.asarray(self.node_xy_mm, dtype=float)
        if self.half_model:
            mirrored = xy[xy[:, 1] > 0] * np.array([1.0, -1.0])
            self._mirror_index = np.flatnonzero(xy[:, 1] > 0)
            xy = np.vstack([xy, mirrored])
        else:
            self._mirror_index = np.zeros(0, dtype=int)
        self._points = xy
        r = self.track_radius_mm + self.y_mm
        # Arc-length coordinate along each circle in the pin frame: x = r*sin(phi) ~ arc.
        self._x = np.linspace(-self.x_extent_mm, self.x_extent_mm, self.n_phi)
        gx, gy = np.meshgrid(self._x, self.y_mm, indexing="xy")
        self._grid = np.column_stack([gx.ravel(), gy.ravel()])
        self._r = r
        # Triangulate once; the pressure values change every step, the geometry does not.
        self._interp = LinearNDInterpolator(self._points, np.zeros(len(self._points)), fill_value=0.0)
        node_y = np.asarray(self.node_xy_mm, dtype=float)[:, 1]
        self._node_y = node_y
        self._areas = None

    def _expand(self, p_nodes: np.ndarray) -> np.ndarray:
        p = np.asarray(p_nodes, dtype=float)
        return np.concatenate([p, p[self._mirror_index]]) if self.half_model else p

    def pressure_on_grid(self, p_nodes: np.ndarray) -> np.ndarray:
        """Pressure [MPa] on the streamline grid, shape (len(y), n_phi) (eqs. 4.11-4.13)."""
        self._interp.values = self._expand(p_nodes).reshape(-1, 1)
        return self._interp(self._grid).reshape(len(self.y_mm), self.n_phi)

    def revolution_integral(self, p_nodes: np.ndarray) -> np.ndarray:
        """integral p r dphi along each streamline [N/mm] (eq. 4.10 without kD).

        With nodal areas set (``set_areas``), the field is scaled so that it carries the nodal
        contact force sum(p_i A_i): the linear interpolant on the streamline grid integrates to it
        only up to the interpolation/quadrature error, and equilibrium is what the disc's Archard
        volume kD F s rests on (eq. 2.34).
        """
        pg = self.pressure_on_grid(p_nodes)
        line = np.trapezoid(pg, self._x, axis=1)
        if self._areas is not None:
            full_y, full = self._full(line)
            carried = float(np.trapezoid(full, full_y))
            force = float(np.sum(np.asarray(p_nodes, dtype=float) * self._areas))
            if carried > 0.0:
                line = line * (force / carried)
        return line

    def set_areas(self, area_mm2: np.ndarray) -> None:
        """Nodal area weights over the WHOLE body (half models: doubled), as ``model.area_mm2``."""
        self._areas = np.asarray(area_mm2, dtype=float)

    def _full(self, values: np.ndarray):
        """(y, values) over the whole track width (mirrored for a half model)."""
        y = self.y_mm
        if not self.half_model:
            return y, values
        tail = slice(1, None) if y[0] == 0 else slice(None)
        return np.concatenate([-y[::-1], y[tail]]), np.concatenate([values[::-1], values[tail]])

    def wear_rate(self, p_nodes: np.ndarray, kd: float) -> np.ndarray:
        """dh_disc/ds at the streamline radii, per unit pin sliding distance measured at R_wt."""
        return kd * self.revolution_integral(p_nodes) / (2.0 * np.pi * self.track_radius_mm)

    def to_nodes(self, track_values: np.ndarray) -> np.ndarray:
        """A track field (function of radius only) at the contact nodes."""
        return np.interp(np.abs(self._node_y) if self.half_model else self._node_y,
                         self.y_mm, track_values)

    def volume_mm3(self, track_depth_mm: np.ndarray) -> float:
        """Worn volume of the whole track: integral h(r) 2 pi r dr."""
        # Half model: track values are defined for y >= 0; the track is symmetric about R_wt in
        # this local model, so integrate over +-y with r = R_wt +- y.
        full_y, full_h = StreamlineTrack._full(self, np.asarray(track_depth_mm, dtype=float))
        return float(np.trapezoid(full_h * 2.0 * np.pi * (self.track_radius_mm + full_y), full_y))


@dataclass
class AxisymmetricStreamlineTrack:
    """The same track for an axisymmetric pin model: nodal pressure p(rho) on radii ``node_rho_mm``.

    Streamline integral at offset y: integral p(sqrt(x^2 + y^2)) dx; ``to_nodes`` returns the
    track depth averaged around the pin axis (the axisymmetric model can only take that part).
    """

    y_mm: np.ndarray
    track_radius_mm: float
    node_rho_mm: np.ndarray
    x_extent_mm: float
    n_phi: int = 161
    half_model: bool = True

    def __post_init__(self):
        self.y_mm = np.asarray(self.y_mm, dtype=float)
        self._rho = np.asarray(self.node_rho_mm, dtype=float).reshape(-1)
        self._order = np.argsort(self._rho)
        self._x = np.linspace(-self.x_extent_mm, self.x_extent_mm, self.n_phi)
        self._grid_rho = np.hypot(self._x[None, :], self.y_mm[:, None])
        theta = np.linspace(0.0, 0.5 * np.pi, 33)
        self._avg_y = self._rho[:, None] * np.sin(theta)[None, :]
        self._avg_w = np.full(theta.size, 1.0)
        self._avg_w[[0, -1]] = 0.5
        self._avg_w /= self._avg_w.sum()

    def pressure_on_grid(self, p_nodes):
        p = np.asarray(p_nodes, dtype=float)[self._order]
        return np.interp(self._grid_rho, self._rho[self._order], p, right=0.0)

    def revolution_integral(self, p_nodes):
        """integral p r dphi per streamline, with the interpolated field scaled to carry the
        nodal contact force sum(p_i A_i) (set by ``set_areas``): the piecewise-linear interpolant
        of nodal pressures from a quadratic mesh does not integrate exactly to the nodal forces
        (~1 % here), and equilibrium is what the disc's Archard volume rests on."""
        line = np.trapezoid(self.pressure_on_grid(p_nodes), self._x, axis=1)
        if getattr(self, "_areas", None) is not None:
            full_y = np.concatenate([-self.y_mm[:0:-1], self.y_mm])
            full = np.concatenate([line[:0:-1], line])
            carried = np.trapezoid(full, full_y)
            force = float(np.sum(np.asarray(p_nodes) * self._areas))
            if carried > 0:
                line = line * force / carried
        return line

    def set_areas(self, area_mm2):
        self._areas = np.asarray(area_mm2, dtype=float)

    def wear_rate(self, p_nodes, kd):
        return kd * self.revolution_integral(p_nodes) / (2.0 * np.pi * self.track_radius_mm)

    def to_nodes(self, track_values):
        vals = np.interp(self._avg_y, self.y_mm, track_values, right=0.0)
        return vals @ self._avg_w

    def volume_mm3(self, track_depth_mm):
        return StreamlineTrack.volume_mm3(self, track_depth_mm)
