"""Rebuild the shipped Si3N4 campaign records and calibration (not a test; run from the project root).

theory §3.4 (Herz et al. 2004): Si3N4 pin (RP = 0.794 mm) on Si3N4, 400 mm/s, 500 m, 200/400/800 mN,
summed linear wear measured to +-1 um; kD = 13.5e-9 mm^3/(N mm) fitted on 200 mN predicts 400 mN well
and overestimates 800 mN. The measured records are not published with the text, so the campaign's
records are RECONSTRUCTIONS of that published result, said so in each file's header:

* 200 mN and 400 mN: the GIWM (theory §3.1) at kD = 13.5e-9, every 5 m, rounded to the rig's 1 um
  resolution (what a 1 um sensor logs of such a curve);
* 800 mN: not reconstructed (the constant kD overestimates it and its curve is not published), so
  it is not part of the campaign and its pressures above the 400 mN Hertz peak are not in the window.

Then ``lifepredict fit lifepredict/data/si3n4_campaign.toml --out lifepredict/data/si3n4_calibration.json``,
the same ``fit`` every user runs (tests/test_campaign_shipped.py checks that both steps reproduce the
shipped files).
"""
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "lifepredict" / "data"
KD = 13.5e-9
LOADS_N = (0.2, 0.4)
HEADER = ("# Si3N4 pin (RP = 0.794 mm) on Si3N4 disc, {mN:g} mN, 400 mm/s, 500 m (theory §3.4, Herz et al. 2004).\n"
          "# RECONSTRUCTION, not the measured record (which is not published with the text): the GIWM (theory §3.1)\n"
          "# at the published kD = 13.5e-9 mm^3/(N mm), every 5 m, rounded to the rig's 1 um resolution.\n"
          "# Written by benchmarks/build_si3n4_campaign.py.\n")


def record(load_n: float) -> str:
    """The CSV text of one reconstructed record."""
    from lifepredict.physics import giwm
    from lifepredict.physics.materials import effective_modulus_mpa, get_material

    si = get_material("si3n4")
    ec = effective_modulus_mpa(si, si)
    s = np.linspace(0.0, 500e3, 101)
    c = giwm.pin_wear(load_n, 0.794, ec, KD, 500e3, step_mm=100.0)
    wear_um = np.round(np.interp(s, c.distance_mm, c.wear_depth_mm) * 1e3)
    rows = "".join(f"{si_ / 1e3:g},{w:.0f},{load_n:g},400\n" for si_, w in zip(s, wear_um))
    return HEADER.format(mN=load_n * 1e3) + "distance_m,wear_um,load_n,velocity_mm_s\n" + rows


def main():
    import os

    from lifepredict.cli import main as cli

    os.chdir(ROOT)   # relative paths: the JSON names its records as the repository does
    for load in LOADS_N:
        (DATA / f"si3n4_test_{load * 1e3:g}mN.csv").write_text(record(load), encoding="utf-8")
    code = cli(["fit", "lifepredict/data/si3n4_campaign.toml", "--out", "lifepredict/data/si3n4_calibration.json"])
    raise SystemExit(code)


if __name__ == "__main__":
    main()
