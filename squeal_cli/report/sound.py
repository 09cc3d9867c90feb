"""Figures of the sound and the sensor vibration (docs/sound.md): for one simulated point,
spectrograms of the SPL at the microphones (like the paper's Fig. 15) and of the wheel
acceleration at the sensors (Fig. 16) with the one-third-octave spectra; for a sweep, the
A-weighted level at a microphone over the swept parameters and the band spectrum of the
loudest point."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from squeal_cli.analysis.sound import microphone_spectrogram, sensor_spectrogram  # noqa: E402
from squeal_cli.analysis.limitcycle import GROWING  # noqa: E402
from squeal_cli.report.data import axis_label  # noqa: E402
from squeal_cli.report.style import save, style  # noqa: E402

RANGE_DB = 60.0          # colour range of the spectrograms below their maximum


def plot_point_sound(path: str | Path, trace, acoustics, microphones, gauge: float,
                     wheel_radius: float, ground: bool, sound, title: str) -> Path:
    """PNG: SPL spectrogram at each microphone [dB re 2e-5 Pa], acceleration spectrogram at
    each sensor [dB re 1e-6 m/s^2], and the one-third-octave spectra of both (last quarter
    of the run)."""
    t, q = trace.time, trace.wheel_modal_velocity
    n_mic, n_sen = len(microphones), len(acoustics.sensors)
    cols = max(n_mic, n_sen, 1)
    with style():
        fig = plt.figure(figsize=(4.6 * cols + 1.0, 10.5), layout="constrained")
        grid = fig.add_gridspec(3, cols)
        for k, mic in enumerate(microphones):
            ax = fig.add_subplot(grid[0, k])
            f, tt, level = microphone_spectrogram(t, q, acoustics, mic, gauge, wheel_radius, ground)
            _spectrogram(fig, ax, f, tt, level, "dB re 2e-5 Pa")
            ax.set_title(f"SPL, {mic.name} ({mic.distance:g} m, {mic.height:g} m high)")
        for k, sensor in enumerate(acoustics.sensors):
            ax = fig.add_subplot(grid[1, k])
            f, tt, level = sensor_spectrogram(t, q, acoustics.sensor_shapes[k])
            _spectrogram(fig, ax, f, tt, level, "dB re 1e-6 m/s²")
            ax.set_title(f"acceleration, {sensor.name} ({sensor.direction})")
        bands = fig.add_subplot(grid[2, :])
        centres = np.arange(len(sound.band_nominal_hz))
        width = 0.8 / max(n_mic + n_sen, 1)
        for k, m in enumerate(sound.microphones):
            bands.bar(centres + (k - (n_mic + n_sen - 1) / 2) * width, m.band_spl_db, width,
                      label=f"{m.name}: {m.spl_dba:.1f} dB(A)")
        ax2 = bands.twinx()
        for k, s in enumerate(sound.sensors):
            ax2.plot(centres, s.band_acceleration_db, "o-", ms=3, color=f"C{n_mic + k}",
                     label=f"{s.name} [dB re 1e-6 m/s²]")
        bands.set_xticks(centres, [f"{f:g}" for f in sound.band_nominal_hz], rotation=90)
        bands.set_xlabel("one-third-octave band [Hz]")
        bands.set_ylabel("SPL [dB re 2e-5 Pa]")
        ax2.set_ylabel("acceleration [dB re 1e-6 m/s²]")
        _floor(bands, [m.band_spl_db for m in sound.microphones])
        _floor(ax2, [s.band_acceleration_db for s in sound.sensors])
        lines = bands.get_legend_handles_labels()
        more = ax2.get_legend_handles_labels()
        bands.legend(lines[0] + more[0], lines[1] + more[1], fontsize=8, loc="upper left")
        bands.set_title(f"last quarter of the run: L_W {sound.sound_power_db:.1f} dB re 1 pW "
                        f"({sound.sound_power_dba:.1f} dB(A))")
        fig.suptitle(title)
        return save(fig, Path(path))


def _spectrogram(fig, ax, f, tt, level, unit: str) -> None:
    top = float(np.nanmax(level))
    mesh = ax.pcolormesh(tt, f, level, shading="auto", cmap="viridis", vmin=top - RANGE_DB, vmax=top)
    ax.set_ylim(0, min(5000.0, float(f[-1])))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("frequency [Hz]")
    fig.colorbar(mesh, ax=ax, label=unit)


def _floor(ax, series) -> None:
    """Start the axis 60 dB below the highest band (the quiet bands are not informative)."""
    values = np.concatenate([np.asarray(s, float) for s in series]) if series else np.zeros(0)
    values = values[np.isfinite(values)]
    if values.size:
        ax.set_ylim(values.max() - RANGE_DB, values.max() + 5.0)


def microphone_columns(results) -> list[str]:
    """The ``td_spl_dba.<microphone>`` columns of a sweep's points, in file order."""
    return [c for c in results.points.columns if c.startswith("td_spl_dba.")]


def level_map(results, path: Path, column: str) -> Path | None:
    """PNG: the A-weighted SPL at one microphone over the first two numeric sweep axes
    (one panel per value of a third axis), squealing points only; None without sound."""
    pts = results.points
    if column not in pts or not pts[column].notna().any():
        return None
    axes = results.numeric_axes()
    if not axes:
        return None
    x = axes[0]
    y = axes[1] if len(axes) > 1 else None
    panels = axes[2] if len(axes) > 2 else None
    squeal = pts[pts["squeals"].astype(bool)]
    values = sorted(pts[panels].unique()) if panels else [None]
    level = squeal[column].to_numpy(float)
    lo, hi = (np.nanmin(level), np.nanmax(level)) if np.isfinite(level).any() else (0.0, 1.0)
    with style():
        fig, grid = plt.subplots(1, len(values), figsize=(4.6 * len(values) + 1.2, 4.2),
                                 squeeze=False, sharey=True, layout="constrained")
        for ax, value in zip(grid[0], values):
            sel = pts if value is None else pts[pts[panels] == value]
            quiet = sel[~sel["squeals"].astype(bool)]
            loud = sel[sel["squeals"].astype(bool)]
            yq = quiet[y] if y else np.zeros(len(quiet))
            yl = loud[y] if y else np.zeros(len(loud))
            ax.scatter(quiet[x], yq, marker="s", facecolors="none", edgecolors="0.6", s=40)
            mesh = ax.scatter(loud[x], yl, c=loud[column], cmap="magma", vmin=lo, vmax=hi, s=90)
            for xv, yv, lv, verdict in zip(loud[x], yl, loud[column], loud["verdict"]):
                if np.isfinite(lv):
                    mark = "*" if verdict == GROWING else ""
                    ax.annotate(f"{lv:.0f}{mark}", (xv, yv), textcoords="offset points",
                                xytext=(0, 7), ha="center", fontsize=7)
            ax.set_xlabel(axis_label(x))
            ax.set_xticks(sorted(pts[x].unique()))
            if y:
                ax.set_yticks(sorted(pts[y].unique()))
            if value is not None:
                ax.set_title(f"{axis_label(panels).split(' [')[0]} = {value:g}")
        grid[0, 0].set_ylabel(axis_label(y) if y else "")
        fig.colorbar(mesh, ax=grid, label="dB(A) re 2e-5 Pa")
        name = column.removeprefix("td_spl_dba.")
        growing = "\n*: still growing at the end of the run" \
            if squeal["verdict"].eq(GROWING).any() else ""
        fig.suptitle(f"{results.name}: A-weighted SPL at the microphone '{name}'\n"
                     f"squealing points; open squares: stable{growing}")   # fits one panel
        return save(fig, path)


def band_chart(results, path: Path) -> Path | None:
    """PNG: one-third-octave spectra of the loudest squealing point (sound power and every
    microphone); None without band levels."""
    bands = getattr(results, "bands", pd.DataFrame())
    pts = results.points
    if bands.empty or "td_sound_power_dba" not in pts:
        return None
    squeal = pts[pts["squeals"].astype(bool) & pts["td_sound_power_dba"].notna()]
    if squeal.empty:
        return None
    loudest = squeal.loc[squeal["td_sound_power_dba"].idxmax()]
    sel = bands[bands["point_id"] == loudest["point_id"]]
    series = [(name, g) for (source, name), g in sel.groupby(["source", "name"], sort=False)
              if source in ("sound power", "microphone")]
    if not series:
        return None
    with style():
        fig, ax = plt.subplots(figsize=(9.0, 4.2), layout="constrained")
        nominal = sorted(sel["nominal_hz"].unique())
        centres = np.arange(len(nominal))
        width = 0.8 / len(series)
        for k, (name, g) in enumerate(series):
            level = g.set_index("nominal_hz")["level_db"].reindex(nominal).to_numpy(float)
            unit = g["reference"].iloc[0]
            ax.bar(centres + (k - (len(series) - 1) / 2) * width, level, width,
                   label=f"{name} [{unit}]")
        ax.set_xticks(centres, [f"{f:g}" for f in nominal], rotation=90)
        ax.set_xlabel("one-third-octave band [Hz]")
        ax.set_ylabel("level [dB]")
        _floor(ax, [g["level_db"].to_numpy(float) for _, g in series])
        ax.legend(fontsize=8)
        growing = ", still growing at the end of the run" if loudest["verdict"] == GROWING else ""
        ax.set_title(f"{results.name}: the loudest point (index {int(loudest['index'])}, "
                     f"L_WA {loudest['td_sound_power_dba']:.1f} dB(A) re 1 pW{growing})")
        return save(fig, path)
