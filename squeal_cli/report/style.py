"""Shared look of the report figures: Agg backend, readable fonts, one way to save."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

RC = {"font.size": 10, "axes.titlesize": 10, "axes.labelsize": 10, "legend.fontsize": 8.5,
      "xtick.labelsize": 9, "ytick.labelsize": 9, "axes.grid": True, "grid.alpha": 0.3,
      "figure.dpi": 110, "savefig.dpi": 110}

# markers of the map and level figures, by outcome
MARKERS = {
    "squeal": dict(marker="o", s=70, edgecolors="k", linewidths=0.6),
    "cea-only": dict(marker="o", s=70, facecolors="none", linewidths=1.6),
    "stable": dict(marker="s", s=55, facecolors="none", edgecolors="k", linewidths=1.0),
    "diverged": dict(marker="X", s=70, color="C3"),
    "failed": dict(marker="x", s=55, color="0.5"),
}
FREQ_CMAP = "turbo"


def figure(*args, **kwargs):
    """A new figure with the report's style."""
    with plt.rc_context(RC):
        return plt.subplots(*args, **kwargs)


def save(fig, path: str | Path) -> Path:
    """Save a figure as PNG and close it."""
    path = Path(path)
    with plt.rc_context(RC):
        fig.savefig(path)
    plt.close(fig)
    return path


def style():
    """Context manager applying the report's rcParams while a figure is built."""
    return plt.rc_context(RC)
