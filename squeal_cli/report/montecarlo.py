"""Monte-Carlo sweeps (planner mode ``random``): the probability of squeal with its
confidence interval, overall and per frequency band, and the inputs it is most sensitive to.

* Probability: k squealing points out of n that ran (failed points excluded), with the
  Wilson score interval (``scipy.stats.binomtest(...).proportion_ci(method="wilson")``),
  which keeps its coverage for small n and for p near 0 or 1. Per band, k counts the points
  whose squeal frequency lies in the band.
* Sensitivity: for each numeric input, the probability that a squealing point has a larger
  value than a stable one (the Mann-Whitney U statistic over n1 n2, i.e. the ROC area; 0.5:
  no influence, 1 or 0: squeal only above or below some value), with the test's two-sided
  p-value, and the squeal probability in quantile bins of the input.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from scipy import stats

from squeal_cli.analysis.limitcycle import GROWING
from squeal_cli.report.data import Results, axis_label
from squeal_cli.report.style import save, style

CONFIDENCE = 0.95


@dataclass(frozen=True)
class Probability:
    k: int
    n: int
    p: float
    low: float
    high: float

    def text(self) -> str:
        return f"{self.p:.2f} [{self.low:.2f}, {self.high:.2f}] ({self.k}/{self.n})"


def probability(k: int, n: int, confidence: float = CONFIDENCE) -> Probability:
    """k of n with the Wilson score interval."""
    if n == 0:
        return Probability(0, 0, float("nan"), float("nan"), float("nan"))
    ci = stats.binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence,
                                                        method="wilson")
    return Probability(int(k), int(n), k / n, float(ci.low), float(ci.high))


def ran(results: Results) -> pd.DataFrame:
    """The points that ran (not failed), each counted once per draw that gave it."""
    points = results.points[results.points["status"] != "failed"]
    if "count" in points:
        points = points.loc[points.index.repeat(points["count"].clip(lower=1).astype(int))]
    return points


def default_bands(results: Results) -> list[float]:
    """1 kHz bands up to the highest squeal frequency."""
    top = np.nanmax(results.points["squeal_freq_hz"].to_numpy(float), initial=0.0)
    return list(np.arange(0.0, max(1000.0, np.ceil(top / 1000.0) * 1000.0) + 1.0, 1000.0))


def band_probabilities(results: Results, edges: list[float]) -> list[tuple[str, Probability, int]]:
    """(band label, probability of squeal in that band, how many of its squealing draws
    are still growing at the end of the run) for each band of ``edges`` [Hz]."""
    points = ran(results)
    n = len(points)
    freq = points["squeal_freq_hz"].where(points["squeals"].astype(bool))
    growing = points["verdict"].eq(GROWING)
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (freq >= lo) & (freq < hi)
        out.append((f"{lo:g}-{hi:g} Hz", probability(int(inside.sum()), n),
                    int((inside & growing).sum())))
    return out


@dataclass(frozen=True)
class Sensitivity:
    axis: str
    auc: float              # P(x of a squealing point > x of a stable point)
    p_value: float
    bins: list              # (low, high, Probability) per quantile bin


def sensitivities(results: Results, n_bins: int = 5) -> list[Sensitivity]:
    """Per numeric input, most influential first (see the module docstring)."""
    points = ran(results)
    squeal = points["squeals"].astype(bool).to_numpy()
    out = []
    for axis in results.numeric_axes():
        x = points[axis].to_numpy(float)
        a, b = x[squeal], x[~squeal]
        if len(a) and len(b):
            test = stats.mannwhitneyu(a, b, alternative="two-sided")
            auc, p_value = float(test.statistic) / (len(a) * len(b)), float(test.pvalue)
        else:
            auc, p_value = float("nan"), float("nan")
        out.append(Sensitivity(axis, auc, p_value, _bins(x, squeal, n_bins)))
    return sorted(out, key=lambda s: -abs(s.auc - 0.5) if np.isfinite(s.auc) else 0.0)


def _bins(x: np.ndarray, squeal: np.ndarray, n_bins: int) -> list:
    values = np.unique(x)
    if len(values) <= n_bins:                      # discrete input: one bin per value
        return [(v, v, probability(int(squeal[x == v].sum()), int((x == v).sum())))
                for v in values]
    edges = np.unique(np.quantile(x, np.linspace(0, 1, n_bins + 1)))
    out = []
    for k, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
        sel = (x >= lo) & ((x <= hi) if k == len(edges) - 2 else (x < hi))
        out.append((lo, hi, probability(int(squeal[sel].sum()), int(sel.sum()))))
    return out


def sensitivity_figure(results: Results, path: Path, found: list[Sensitivity]) -> Path | None:
    """Squeal probability with its confidence interval per bin of each input."""
    if not found:
        return None
    n = len(found)
    with style():
        fig, axes = plt.subplots(1, n, figsize=(4.0 * n + 0.8, 3.8), sharey=True,
                                 layout="constrained", squeeze=False)
        for ax, s in zip(axes[0], found):
            centre = np.array([(lo + hi) / 2 for lo, hi, _ in s.bins])
            p = np.array([b.p for _, _, b in s.bins])
            err = np.array([[b.p - b.low, b.high - b.p] for _, _, b in s.bins]).T
            widths = np.array([hi - lo for lo, hi, _ in s.bins])
            ax.errorbar(centre, p, yerr=err, fmt="o", color="C3", capsize=4,
                        label=f"{CONFIDENCE:.0%} interval")
            if np.any(widths > 0):
                ax.hlines(p, centre - widths / 2, centre + widths / 2, color="C3", lw=2)
            ax.set_xlabel(axis_label(s.axis))
            ax.set_title(f"AUC {s.auc:.2f}, p = {s.p_value:.2g}", fontsize=9)
            ax.set_ylim(-0.03, 1.03)
        axes[0, 0].set_ylabel("probability of squeal [-]")
        axes[0, 0].legend(loc="upper left")
        total = probability(int(ran(results)["squeals"].astype(bool).sum()), len(ran(results)))
        fig.suptitle(f"{results.name}: probability of squeal {total.text()} "
                     f"by input (most influential first)")
        return save(fig, path)
