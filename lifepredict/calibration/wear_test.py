"""The pin-on-disc wear curve every reader returns (:class:`WearTest`) and the checks both
readers share: distance monotone, one load, negative wear, noise and drift (stated in
``WearTest.warnings``, never silently changed). numpy only at import (scipy inside the noise check).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from lifepredict.errors import InputError

# Fraction of points with negative wear above which the reader warns (a few isolated
# points at the LVDT's 1 um resolution are normal noise at the start of a test).
NEGATIVE_WEAR_WARN_FRACTION = 0.01
# A rise of the pin (wear going back) larger than this many noise standard deviations and
# at least 3 um (3 LVDT counts) is reported as drift.
DRIFT_SIGMAS = 4.0
DRIFT_MIN_UM = 3.0


@dataclass
class WearTest:
    """One pin-on-disc wear curve.

    ``distance_mm`` sliding distance [mm] (non-decreasing), ``wear_mm`` linear wear [mm];
    ``load_n`` normal load [N] if the file records it; ``velocity_mm_s`` sliding velocity
    [mm/s], an array per point, a float, or None; ``friction`` coefficient of friction per
    point or None; ``track_radius_mm`` wear-track radius (TE67 records it; it is NOT the pin
    radius); ``warnings`` what the reader noticed; ``meta`` free-form facts (header, noise).
    """

    distance_mm: np.ndarray
    wear_mm: np.ndarray
    load_n: float | None = None
    velocity_mm_s: np.ndarray | float | None = None
    friction: np.ndarray | None = None
    source: str = ""
    format: str = "csv"
    track_radius_mm: float | None = None
    warnings: list[str] = field(default_factory=list)
    meta: dict = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        return int(self.distance_mm.size)

    def velocity_range_mm_s(self) -> tuple[float, float] | None:
        """(lo, hi) sliding velocity while sliding [mm/s], or None if not recorded.

        For per-point velocities the 1st..99th percentile of the moving points is used, so
        the few spin-up seconds at the start do not stretch the window down to ~0 mm/s.
        """
        v = self.velocity_mm_s
        if v is None:
            return None
        arr = np.atleast_1d(np.asarray(v, dtype=float))
        arr = arr[np.isfinite(arr) & (arr > 0)]
        if arr.size == 0:
            return None
        if arr.size == 1:
            return float(arr[0]), float(arr[0])
        return float(np.percentile(arr, 1)), float(np.percentile(arr, 99))

    def subset(self, mask: np.ndarray) -> "WearTest":
        """A copy keeping only the points where ``mask`` is true (arrays sliced alike)."""
        v = self.velocity_mm_s
        if isinstance(v, np.ndarray) and v.shape == self.distance_mm.shape:
            v = v[mask]
        fr = self.friction[mask] if self.friction is not None else None
        return replace(self, distance_mm=self.distance_mm[mask], wear_mm=self.wear_mm[mask],
                       velocity_mm_s=v, friction=fr, warnings=list(self.warnings), meta=dict(self.meta))


# --------------------------------------------------------------------------- checks shared by both readers
def _check_distance(p, s: np.ndarray) -> None:
    if np.any(s < 0):
        raise InputError(f"{p}: distance is negative in row {np.flatnonzero(s < 0)[0] + 2}")
    dec = np.flatnonzero(np.diff(s) < 0)
    if dec.size:
        i = dec[0]
        raise InputError(f"{p}: distance is not monotone: it decreases from {s[i]:g} to {s[i + 1]:g} mm at "
                         f"data row {i + 2}; are the distance and wear columns swapped, or the distance reset?")
    if s[-1] <= s[0]:
        raise InputError(f"{p}: distance does not increase (all {s[0]:g} mm)")


def _single_load(p, load: np.ndarray, warnings: list[str]) -> float:
    vals = load[np.isfinite(load)] if np.any(np.isfinite(load)) else load
    if np.any(~np.isfinite(load)):
        bad = np.flatnonzero(~np.isfinite(load))[0]
        raise InputError(f"{p}: load_n is empty, NaN or infinite in row {bad + 2}")
    if np.any(vals <= 0):
        raise InputError(f"{p}: load_n must be > 0 N, got {vals[vals <= 0][0]:g} N")
    med = float(np.median(vals))
    spread = float(np.ptp(vals)) / med
    if spread > 0.02:
        warnings.append(f"load varies by {100 * spread:.1f} % over the test ({vals.min():.4g}..{vals.max():.4g} N); "
                        f"the median {med:.4g} N is used")
    return med


def _moving_median(x: np.ndarray, half: int) -> np.ndarray:
    from scipy.ndimage import median_filter

    return median_filter(x, size=2 * half + 1, mode="nearest")


def _noise_and_drift_warnings(test: WearTest) -> None:
    """Negative wear, noise level and pin rises (drift), stated in test.warnings and test.meta."""
    w, s = test.wear_mm, test.distance_mm
    n = w.size
    neg = w < 0
    frac = float(neg.mean())
    if frac > NEGATIVE_WEAR_WARN_FRACTION:
        i = int(np.argmin(w))
        test.warnings.append(f"wear is negative in {100 * frac:.0f} % of points (min {w[i] * 1e3:.3g} um at "
                             f"s = {s[i] / 1e3:.4g} m): thermal expansion or sensor drift?")
    if n < 15:
        return
    half = max(3, min(25, n // 50))
    smooth = _moving_median(w, half)
    resid = w - smooth
    # Robust noise scale: 1.4826 * MAD of the residual about the running median.
    sigma = float(1.4826 * np.median(np.abs(resid - np.median(resid))))
    test.meta["noise_um"] = sigma * 1e3
    runmax = np.maximum.accumulate(smooth)
    drop = runmax - smooth
    j = int(np.argmax(drop))
    if drop[j] > max(DRIFT_SIGMAS * sigma, DRIFT_MIN_UM * 1e-3):
        i = int(np.flatnonzero(smooth[: j + 1] == runmax[j])[0])
        test.warnings.append(f"the pin rises by {drop[j] * 1e3:.3g} um between s = {s[i] / 1e3:.4g} m and "
                             f"s = {s[j] / 1e3:.4g} m (wear going back: thermal expansion, debris or drift)")
        test.meta["max_rise_um"] = float(drop[j] * 1e3)
    if smooth[-1] > 0 and sigma > 0.25 * smooth[-1]:
        test.warnings.append(f"noise ({sigma * 1e3:.3g} um) is more than 25 % of the final wear "
                             f"({smooth[-1] * 1e3:.3g} um); kD will be poorly determined")
    if smooth[-1] <= 0:
        test.warnings.append(f"the final wear is not positive ({smooth[-1] * 1e3:.3g} um, smoothed): the pin "
                             "did not measurably wear or the drift dominates")
