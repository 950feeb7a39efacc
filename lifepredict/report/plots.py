"""Figures shared by the report and the commands (matplotlib, Agg backend)."""
from __future__ import annotations

from lifepredict.errors import InputError


def plot_giwm_curves(labelled_curves, path, title: str | None = None) -> None:
    """Wear depth [um] and contact radius [um] against sliding distance [m], one line per curve."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for label, curve in labelled_curves:
        c = curve.thinned(max(1, len(curve) // 2000))     # a plot does not need 5e5 points
        # A Sarkar variant is drawn dashed in the colour of the curve before it (same load).
        variant = "Sarkar" in label and ax1.lines
        kw = dict(linestyle="--", color=ax1.lines[-1].get_color()) if variant else {}
        ax1.plot(c.distance_mm / 1e3, c.wear_depth_mm * 1e3, label=label, **kw)
        ax2.plot(c.distance_mm / 1e3, c.contact_radius_mm * 1e3, label=label, **kw)
    ax1.set_xlabel("sliding distance s [m]")
    ax1.set_ylabel("linear wear hw [um]")
    ax2.set_xlabel("sliding distance s [m]")
    ax2.set_ylabel("contact radius a [um]")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    ax1.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    try:
        fig.savefig(path, dpi=120)
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot write plot {path}: {exc}") from None
    finally:
        plt.close(fig)
