"""Limit-cycle levels and the sweep summary.

* Levels: axial and radial wheel vibration of the squealing points in dB re 1e-6 m/s
  (RMS over the last quarter of the run), as bars per point like the paper's Fig. 20, and
  against each swept parameter; the paper's rough estimate v_max ≈ ψ V0 (Section 5, with
  ψ the angle of attack of the steady state) is drawn as the RMS of a sine of that peak.
* Summary: the squeal frequencies (histogram) and how CEA and the time domain agree.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.colors import Normalize
from matplotlib.ticker import MaxNLocator

from squeal_cli.analysis.limitcycle import GROWING, LIMIT_CYCLE, REFERENCE_VELOCITY
from squeal_cli.report.data import AGREEMENT, Results, axis_label, axis_value
from squeal_cli.report.style import FREQ_CMAP, save, style

MAX_BARS = 40


def squealing(results: Results) -> pd.DataFrame:
    """The points that squeal in the time domain (a limit cycle, or still growing at the
    end of the run), in plan order."""
    points = results.points
    if "td_status" not in points:
        return points.iloc[0:0]
    sel = points[points["td_status"].eq("squeal")]
    return sel.sort_values("index") if "index" in sel else sel


def limit_cycles(results: Results) -> pd.DataFrame:
    """The squealing points that reached their limit cycle by the end of the run: the
    only ones whose levels are limit-cycle levels (the statistics use these)."""
    sel = squealing(results)
    return sel[sel["verdict"].eq(LIMIT_CYCLE)]


def psi_v0_db(points: pd.DataFrame, V0: pd.Series) -> pd.Series:
    """dB re 1e-6 m/s of the RMS of a sine of peak ψ V0 (ψ: the angle of attack)."""
    psi = np.radians(points["angle_of_attack_deg"].astype(float)) \
        if "angle_of_attack_deg" in points else pd.Series(np.nan, index=points.index)
    return 20 * np.log10(np.abs(psi) * V0 / np.sqrt(2) / REFERENCE_VELOCITY)


def point_speeds(points: pd.DataFrame) -> pd.Series:
    """V0 [m/s] per point from its stored levels (RMS / (RMS / V0))."""
    return points["td_axial_rms_m_s"] / points["td_axial_over_V0"]


def level_bars(results: Results, path: Path) -> Path | None:
    """Grouped axial / radial bars per squealing point (Fig. 20 style); None when no point
    squeals or more than MAX_BARS do (the scatter against the parameters shows those)."""
    sel = squealing(results)
    if sel.empty or len(sel) > MAX_BARS:
        return None
    labels = ["\n".join(axis_value(a, row[a]) for a in results.axes) +
              f"\n{row['td_freq_hz']:.0f} Hz" + ("*" if row["verdict"] == GROWING else "")
              for _, row in sel.iterrows()]
    x = np.arange(len(sel))
    width = max(6.0, 1.05 * len(sel) + 2.0)
    with style():
        fig, ax = plt.subplots(figsize=(width, 4.6), layout="constrained")
        growing = sel["verdict"].eq(GROWING).to_numpy()
        for shift, column, colour, name in ((-0.2, "td_axial_db", "C0", "axial"),
                                            (0.2, "td_radial_db", "C1", "radial")):
            bars = ax.bar(x + shift, sel[column], 0.4, label=name, color=colour)
            for bar, still_growing in zip(bars, growing):
                if still_growing:
                    bar.set_hatch("//")
        ref = psi_v0_db(sel, point_speeds(sel))
        if ref.notna().any():
            ax.plot(x, ref, "k_", ms=22, mew=2, label="ψ V0 (as RMS of a sine)")
        ax.set_xticks(x, labels, fontsize=7)
        ax.set_ylabel("wheel velocity [dB re 1e-6 m/s]")
        low = np.nanmin(np.r_[sel["td_axial_db"], sel["td_radial_db"]])
        ax.set_ylim(max(0.0, low - 15), None)
        ax.legend(loc="upper left", ncol=3)
        note = ("\n* hatched: still growing at the end of the run (not a limit-cycle level)"
                if growing.any() else "")
        ax.set_title(f"{results.name}: levels of the squealing points "
                     f"(RMS, last quarter of the run){note}")
        return save(fig, path)


def level_scatter(results: Results, path: Path) -> Path | None:
    """Axial (filled) and radial (open) limit-cycle levels against each swept numeric
    parameter, coloured by squeal frequency; None when no point reaches a limit cycle
    (points still growing at the end of the run have no limit-cycle level)."""
    sel = limit_cycles(results)
    axes = results.numeric_axes()[:3]
    if sel.empty or not axes:
        return None
    norm = Normalize(0, max(500.0, np.ceil(sel["td_freq_hz"].max() / 500) * 500))
    with style():
        fig, ax_list = plt.subplots(1, len(axes), figsize=(4.3 * len(axes) + 1.5, 4.0),
                                    sharey=True, layout="constrained", squeeze=False)
        for ax, axis in zip(ax_list[0], axes):
            values = np.sort(results.points[axis].unique())
            step = np.min(np.diff(values)) if len(values) > 1 else 1.0
            jitter = 0.12 * step
            ax.scatter(sel[axis] - jitter, sel["td_axial_db"], c=sel["td_freq_hz"], cmap=FREQ_CMAP,
                       norm=norm, marker="o", s=40, edgecolors="k", linewidths=0.5)
            ax.scatter(sel[axis] + jitter, sel["td_radial_db"], c="none", marker="^", s=40,
                       edgecolors=plt.get_cmap(FREQ_CMAP)(norm(sel["td_freq_hz"])), linewidths=1.3)
            ax.set_xlabel(axis_label(axis))
            if len(values) <= 8:
                ax.set_xticks(values)
        ax_list[0, 0].set_ylabel("wheel velocity [dB re 1e-6 m/s]")
        handles = [plt.Line2D([], [], ls="", marker="o", mfc="0.6", mec="k", label="axial"),
                   plt.Line2D([], [], ls="", marker="^", mfc="none", mec="0.3", label="radial")]
        fig.legend(handles=handles, loc="outside lower center", ncol=2, frameon=False)
        fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=FREQ_CMAP), ax=ax_list,
                     label="squeal frequency [Hz]")
        fig.suptitle(f"{results.name}: levels of the {len(sel)} limit cycles against the swept "
                     f"parameters")
        return save(fig, path)


def agreement_counts(results: Results) -> pd.Series:
    """Number of points per CEA / time-domain agreement class (see data.AGREEMENT)."""
    counts = results.points["agreement"].value_counts()
    return pd.Series({k: int(counts.get(k, 0)) for k in AGREEMENT if counts.get(k, 0)})


def summary_figure(results: Results, path: Path) -> Path:
    """Left: histogram of the squeal frequencies (limit cycles, and the least stable
    unstable eigenvalue of CEA). Right: CEA vs time-domain agreement per point."""
    points = results.points
    with style():
        fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.2), layout="constrained",
                                          width_ratios=[1.3, 1])
        td_freq = points["td_freq_hz"] if "td_freq_hz" in points else \
            pd.Series(np.nan, index=points.index)
        settled = td_freq.where(points["verdict"].eq(LIMIT_CYCLE)).dropna()
        growing = td_freq.where(points["verdict"].eq(GROWING)).dropna()
        cea = points["cea_freq_hz"].where(points["cea_unstable"].fillna(False).astype(bool)).dropna()
        top = max([500.0, *settled.to_list(), *growing.to_list(), *cea.to_list()])
        bins = np.arange(0.0, np.ceil(top / 100.0) * 100.0 + 100.0, 100.0)
        if len(bins) > 80:
            bins = np.linspace(0.0, bins[-1], 61)
        left.hist([settled, growing, cea], bins=bins,
                  label=[f"limit cycle (time domain), {len(settled)} points",
                         f"still growing at the end of the run, {len(growing)} points",
                         f"least stable unstable eigenvalue (CEA), {len(cea)} points"],
                  color=["C3", "C1", "C0"], alpha=0.85)
        left.set_xlabel("squeal frequency [Hz]")
        left.set_ylabel("points")
        left.yaxis.set_major_locator(MaxNLocator(integer=True))
        left.legend(loc="upper right")
        left.set_title(f"{len(points)} points: {int(points['squeals'].sum())} squeal"
                       + (f" ({len(growing)} still growing)" if len(growing) else ""))
        counts = agreement_counts(results)
        right.barh(np.arange(len(counts)), counts.to_numpy(), color="C2")
        right.set_yticks(np.arange(len(counts)), counts.index)
        right.invert_yaxis()
        for k, v in enumerate(counts.to_numpy()):
            right.annotate(str(v), (v, k), xytext=(3, 0), textcoords="offset points",
                           va="center")
        right.set_xlabel("points")
        right.set_title("CEA against the time domain")
        fig.suptitle(f"{results.name}: summary")
        return save(fig, path)
