"""Fields of a solved tooth-pair model (fem/tooth_contact.py): plane-strain stresses, the in-plane
maximum principal stress and the VTU export of both deformed bodies (``lifepredict fe-contact --vtu``)."""
from __future__ import annotations

import math

import numpy as np

from fem.elasticity import lame_mpa


def plane_stress_mpa(grad, material):
    """(sxx, syy, sxy) [MPa] from the displacement gradient (plane strain, isotropic ``material``)."""
    lam, mu_l = lame_mpa(material)
    exx, eyy = grad[0, 0], grad[1, 1]
    exy = 0.5 * (grad[0, 1] + grad[1, 0])
    sxx = lam * (exx + eyy) + 2 * mu_l * exx
    syy = lam * (exx + eyy) + 2 * mu_l * eyy
    return sxx, syy, 2 * mu_l * exy


def max_principal_mpa(sxx, syy, sxy):
    """In-plane maximum principal stress s1 = (sxx + syy)/2 + sqrt(((sxx - syy)/2)^2 + sxy^2)."""
    return 0.5 * (sxx + syy) + np.sqrt(0.25 * (sxx - syy) ** 2 + sxy ** 2)


def export_vtu(model, result, directory, names=None, fmt: str = "vtu"):
    """Write both bodies of a solved ``fem.tooth_contact.ToothContactModel`` (``result``: its
    ``ToothContactResult``), deformed, in the mesh frame of fem/tooth_contact (global axes), with the elastic
    displacement, the in-plane max principal stress (element means at the vertices) and the contact pressure.
    ``names``: file stems for (pinion, gear). Returns the written paths."""
    from pathlib import Path

    import meshio

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    names = names or ("pinion", "gear")
    f = result.bodies["forces"]
    paths = []
    for stem, (name, body) in zip(names, model.bodies.items()):
        mesh = body.sector.mesh
        nv = mesh.p.shape[1]
        u = model.displacement(name, f, result.friction)
        ux, uy = u[0::2][:nv], u[1::2][:nv]
        c, s = math.cos(body.rotation), math.sin(body.rotation)
        rot = np.array([[c, -s], [s, c]])
        xy = rot @ mesh.p + body.center[:, None]
        disp = rot @ np.array([ux, uy])
        # element-mean stress, averaged onto the vertices
        stress = plane_stress_mpa(body.basis.interpolate(u).grad, body.material)
        s1 = max_principal_mpa(*(comp.mean(axis=1) for comp in stress))
        acc, cnt = np.zeros(nv), np.zeros(nv)
        for i in range(3):
            np.add.at(acc, mesh.t[i], s1)
            np.add.at(cnt, mesh.t[i], 1)
        pressure = np.zeros(nv)
        if name == "pinion":
            v = model.bodies["pinion"].cand[model.vertex]
            keep = v < nv
            pressure[v[keep]] = (np.asarray(result.bodies["pressure"]))[keep]
        pts = np.column_stack([(xy + disp).T, np.zeros(nv)])
        m = meshio.Mesh(pts, [("triangle", mesh.t.T)], point_data={
            "displacement_mm": np.column_stack([disp.T, np.zeros(nv)]),
            "max_principal_stress_mpa": acc / np.maximum(cnt, 1),
            "contact_pressure_mpa": pressure})
        path = out / f"{stem}.{fmt}"
        m.write(path)
        paths.append(path)
    return paths
