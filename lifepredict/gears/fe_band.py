"""The worn contact pressure of the FE flank wear for the window check and the report: the band pressure.

The FE solves each position on the worn flanks, and its per-node maximum pressure on a worn, nearly
conformal flank is not a converged quantity: the Hertz approach of a micro-gear is nanometres, so the
sub-micron features of a discretised worn profile (flank grid, position spacing) swing the local peak
by factors (issue 21: 1466 MPa on a ZrO2 planetary whose direct-simulation band pressure was 208 MPa).
The direct simulation (``lifepredict.gears.wear``) solved this with the band pressure (theory §8.8.1,
eqs. 8.27b-8.27c: the wear profile filtered with the Hertz band, the load inside the most loaded band
of width 2 b relative to the unworn contact solved the same way). The FE path uses that same function,
``wear.band_pressure``, on its own state: the FE pair loads along the traverse and the FE worn flanks.
The per-node FE maximum stays in the pass as ``p_max_raw_mpa`` (a diagnostic, as the direct path's).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from lifepredict.gears.wear import MeshPass, band_pressure


def with_band_pressure(fw, mp: MeshPass, h1: np.ndarray, h2: np.ndarray) -> MeshPass:
    """``mp`` (an FE mesh pass of ``fw``, a ``fe_wear.FEMeshWear``, on the worn flanks h1, h2 [mm]) with
    ``p_max_mpa`` the band pressure at its pair loads, ``p_max_raw_mpa`` the FE per-node maximum and
    ``window_clipped`` the band solve's."""
    p, clipped = band_pressure(fw.geom, fw.stage.ec_mpa, mp.load_n_mm, mp.rho1_mm, h1, h2, fw.grids)
    return dataclasses.replace(mp, p_max_mpa=p, p_max_raw_mpa=np.asarray(mp.p_max_mpa, dtype=float).copy(),
                               window_clipped=bool(clipped))
