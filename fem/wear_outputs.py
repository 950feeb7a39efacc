"""The FE wear run's files: time series, profiles and one VTU per output (``write_outputs``)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def write_outputs(hist, directory: str | Path, model_kind: str = "") -> list[Path]:
    """Time series (CSV + Parquet), wear/pressure profiles (long CSV + Parquet) and one VTU per
    output (surface nodes as a polyline/point cloud with pressure, wear per body and the worn
    profile u_wear) for ParaView. ``hist``: a ``fem.wear.FEWearHistory``. Returns the written paths."""
    import meshio
    import pandas as pd

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    ts = hist.to_frame()
    for path, writer in ((out / "wear_history.csv", lambda p: ts.to_csv(p, index=False)),
                         (out / "wear_history.parquet", lambda p: ts.to_parquet(p, index=False))):
        writer(path)
        written.append(path)
    rows = []
    for k, prof in enumerate(hist.profiles):
        c = np.asarray(prof["coords_mm"], dtype=float)
        c = c.reshape(len(c), -1)
        frame = {"output": k, "distance_mm": prof["distance_mm"], "x_mm": c[:, 0],
                 "y_mm": c[:, 1] if c.shape[1] > 1 else 0.0, "pressure_mpa": prof["pressure_mpa"],
                 "initial_gap_mm": prof["initial_gap_mm"]}
        for name, w in prof["wear_mm"].items():
            frame[f"{name}_wear_mm"] = w
        df = pd.DataFrame(frame)
        rows.append(df)
        pts = np.column_stack([c[:, 0], c[:, 1] if c.shape[1] > 1 else np.zeros(len(c)), np.zeros(len(c))])
        order = np.argsort(c[:, 0]) if c.shape[1] == 1 else np.arange(len(c))
        cells = [("line", np.column_stack([order[:-1], order[1:]]))] if c.shape[1] == 1 else [
            ("vertex", np.arange(len(c)).reshape(-1, 1))]
        data = {"pressure_mpa": np.asarray(prof["pressure_mpa"], float),
                "initial_gap_mm": np.asarray(prof["initial_gap_mm"], float)}
        for name, w in prof["wear_mm"].items():
            data[f"{name}_wear_mm"] = np.asarray(w, float)
        path = out / f"wear_profile_{k:04d}.vtu"
        meshio.Mesh(pts, cells, point_data=data).write(path)
        written.append(path)
    if rows:
        allp = pd.concat(rows, ignore_index=True)
        for path, writer in ((out / "wear_profiles.csv", lambda p: allp.to_csv(p, index=False)),
                             (out / "wear_profiles.parquet", lambda p: allp.to_parquet(p, index=False))):
            writer(path)
            written.append(path)
    (out / "wear_log.txt").write_text("\n".join([f"model: {model_kind}"] + list(hist.log)) + "\n", encoding="utf-8")
    written.append(out / "wear_log.txt")
    return written

