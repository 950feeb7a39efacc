"""Contact results as a dataclass, and export of the deformed meshes with fields (meshio)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class ContactResult:
    """One contact solve. Arrays are per candidate node (paired pin/disc nodes), in model order.

    coords_mm (n_c, dim): reference coordinates of the disc surface nodes (the pin node of a pair has
    the same lateral coordinates). pressure_pin_mpa / pressure_disc_mpa: nodal force over the tributary
    area of each surface (force route, theory §5). shear_mpa: Coulomb shear mu*p in gross sliding (on the
    disc, along +x; the pin sees the opposite). gap_mm: deformed gap. nodal_force_n: contact force per
    node pair [N] (whole ring for axisymmetric, per mm length for plane strain, half model in 3D).
    displacement_*_mm: vertical displacement of the surface nodes (global sign, pin includes the rigid
    approach). contact_radius_mm: Hertz a (axisymmetric, 3D along x) or half width b (plane strain) =
    (right - left)/2; contact_edges_mm: (trailing/left, leading/right) edge along x. approach_mm: rigid
    approach of the pin (half-space far field: of distant points, as in Hertz). total_force_n: full
    contact force (the 3D half model result doubled). profile_*: the line y = 0 along the sliding
    direction (axisymmetric: r >= 0).
    """

    kind: str
    coords_mm: np.ndarray
    pressure_pin_mpa: np.ndarray
    pressure_disc_mpa: np.ndarray
    shear_mpa: np.ndarray
    gap_mm: np.ndarray
    nodal_force_n: np.ndarray
    displacement_pin_mm: np.ndarray
    displacement_disc_mm: np.ndarray
    active: np.ndarray
    contact_radius_mm: float
    contact_edges_mm: tuple
    approach_mm: float
    total_force_n: float
    max_pressure_mpa: float
    friction: float
    load_n: float
    profile_x_mm: np.ndarray
    profile_pressure_mpa: np.ndarray
    iterations: int
    history: list = field(default_factory=list)
    solve_s: float = 0.0

    @property
    def solve_seconds(self) -> float:
        return self.solve_s

    @property
    def n_active(self) -> int:
        return int(np.count_nonzero(self.active))


def check_export_format(fmt: str) -> None:
    """InputError unless ``fmt`` can be written here (call before a long solve)."""
    from lifepredict.errors import InputError

    if fmt not in ("vtu", "xdmf"):
        raise InputError(f"format must be 'vtu' or 'xdmf', got {fmt!r}")
    if fmt == "xdmf":
        try:  # meshio's XDMF writer needs h5py even for inline XML data
            import h5py  # noqa: F401
        except ModuleNotFoundError:
            raise InputError("{param} needs h5py (pip install h5py); use 'vtu'", param="fmt", value="xdmf") from None


def export_deformed(model, result: ContactResult, directory, fmt: str = "vtu", stress: bool = True) -> list[Path]:
    """Write pin and disc (deformed geometry, displacement, von Mises / normal stress) to DIRECTORY.

    fmt: 'vtu' or 'xdmf' (meshio's XDMF writer uses h5py, a dependency). Returns the written paths. Quadratic meshes are written with their
    vertex connectivity (first-order cells) plus all node data; fields are nodal.
    """
    import meshio

    from fem.pressure import nodal_stress

    check_export_format(fmt)

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for which in ("pin", "disc"):
        body = model.pin if which == "pin" else model.disc
        mesh = body.body.mesh
        u = model.displacement_field(result, which)
        dim = body.dim
        disp = u.reshape(-1, dim)
        pts = mesh.doflocs.T + disp
        nverts = mesh.p.shape[1]
        if dim == 2:
            cells = [("quad", mesh.t[:4].T)]
            pts3 = np.column_stack([pts, np.zeros(len(pts))])
        else:
            cells = [("hexahedron", mesh.t[:8].T)]
            pts3 = pts
        point_data = {"displacement_mm": np.column_stack([disp, np.zeros(len(disp))]) if dim == 2 else disp}
        if stress:
            sig = nodal_stress(body.stiffness, u)  # (3, 3, nnodes)
            point_data["sigma_vertical_mpa"] = sig[dim - 1, dim - 1]
            s = sig
            vm = np.sqrt(0.5 * ((s[0, 0] - s[1, 1]) ** 2 + (s[1, 1] - s[2, 2]) ** 2 + (s[2, 2] - s[0, 0]) ** 2)
                         + 3.0 * (s[0, 1] ** 2 + s[1, 2] ** 2 + s[0, 2] ** 2))
            point_data["von_mises_mpa"] = vm
        contact = np.zeros(len(pts))
        p = result.pressure_pin_mpa if which == "pin" else result.pressure_disc_mpa
        contact[body.candidate_nodes] = p
        point_data["contact_pressure_mpa"] = contact
        # meshio wants the points referenced by the cells first: vertices come first in doflocs
        m = meshio.Mesh(pts3, cells, point_data=point_data)
        del nverts
        path = out / f"{which}.{fmt}"
        m.write(path)
        written.append(path)
    return written
