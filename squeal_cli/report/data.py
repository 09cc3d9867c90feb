"""The tables of a results file as pandas frames, joined per point for the report.

``load_results(path)`` reads ``/points``, ``/cea`` and ``/td`` (through ``sweep.store``,
the one module that knows the HDF5 layout) and adds, per point:

* ``cea_freq_hz``, ``cea_real_per_s``, ``cea_label``: the least stable eigenvalue;
* ``cea_unstable``: True when the least stable eigenvalue has Re λ > 0;
* ``td_*``: the time-domain figures (``td_status``, ``td_freq_hz``, ``td_axial_db``, ...);
* ``squeal_freq_hz``: the squeal frequency the report shows: the limit-cycle frequency
  when the time domain ran, else the CEA frequency of the least stable unstable eigenvalue;
* ``agreement``: how CEA and the time domain compare (see ``AGREEMENT``);
* ``verdict``: the status with squeal split into ``squeal: limit cycle`` (settled by the
  end of the run) and ``squeal: growing`` (still growing: its levels are no limit-cycle
  levels), the one the report counts and the statistics keep apart;

and ``bands`` holds ``/bands``, the one-third-octave levels (docs/sound.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from squeal_cli.analysis.limitcycle import GROWING, LIMIT_CYCLE
from squeal_cli.sweep.store import read_tables
from squeal_cli.units import split_unit

# CEA vs time domain, per point (order = order shown in the report)
AGREEMENT = {
    "same frequency": "both unstable / squeal; the limit cycle is at the least stable eigenvalue",
    "other unstable mode": "both squeal; the limit cycle is at another unstable eigenvalue",
    "not an unstable mode": "both squeal; the limit-cycle frequency is no unstable eigenvalue",
    "CEA unstable, TD stable": "an unstable eigenvalue, but the vibration decays in time",
    "CEA stable, TD squeal": "no unstable eigenvalue, but a limit cycle in time",
    "both stable": "no unstable eigenvalue and the vibration decays",
    "TD diverged": "the simulation stopped (NaN, runaway or loss of contact)",
    "CEA only": "no time-domain run",
    "TD only": "no CEA",
    "failed": "the point failed (see its reason)",
}
FREQ_TOLERANCE = 0.02          # relative: a limit cycle 'at' an eigenvalue


@dataclass
class Results:
    """A results file read for reporting."""

    path: Path
    points: pd.DataFrame            # one row per point, joined with CEA and TD summaries
    cea: pd.DataFrame               # every stored eigenvalue (point_id, rank, ...)
    td: pd.DataFrame
    attrs: dict
    axes: list[str]                 # sweep axes, in case-file order
    mode: str                       # product / zip / random
    trace_ids: list[str] = field(default_factory=list)
    units: dict = field(default_factory=dict)     # column -> units
    bands: pd.DataFrame = field(default_factory=pd.DataFrame)   # one-third-octave levels

    @property
    def name(self) -> str:
        return self.case.get("name") or self.path.stem

    @property
    def case(self) -> dict:
        try:
            data = yaml.safe_load(self.attrs.get("case_text", "")) or {}
        except yaml.YAMLError:
            data = {}
        return data if isinstance(data, dict) else {}

    def numeric_axes(self) -> list[str]:
        """Sweep axes with numbers and at least two distinct values."""
        out = []
        for axis in self.axes:
            column = self.points.get(axis)
            if column is not None and pd.api.types.is_numeric_dtype(column) \
                    and column.nunique() > 1:
                out.append(axis)
        return out


def load_results(path: str | Path) -> Results:
    """Read a results file written by ``squeal sweep`` (see the module docstring)."""
    path = Path(path)
    tables, units, attrs, trace_ids = read_tables(path)
    points = pd.DataFrame(tables.get("points", {}))
    cea = pd.DataFrame(tables.get("cea", {}))
    td = pd.DataFrame(tables.get("td", {}))
    case = yaml.safe_load(attrs.get("case_text", "")) if attrs.get("case_text") else {}
    sweep = (case or {}).get("sweep") or {}
    axes = [a for a in (sweep.get("axes") or {}) if a in points.columns]
    results = Results(path, _joined(points, cea, td), cea, td, attrs, axes,
                      str(sweep.get("mode", "product")), trace_ids, units,
                      pd.DataFrame(tables.get("bands", {})))
    return results


def _joined(points: pd.DataFrame, cea: pd.DataFrame, td: pd.DataFrame) -> pd.DataFrame:
    if points.empty:
        return points
    out = points.copy()
    if not cea.empty:
        least = cea[cea["rank"] == 0].set_index("point_id")
        out["cea_freq_hz"] = out["point_id"].map(least["freq_hz"])
        out["cea_real_per_s"] = out["point_id"].map(least["real_per_s"])
        out["cea_label"] = out["point_id"].map(least["label"])
        out["cea_unstable"] = out["cea_real_per_s"] > 0
    else:
        out["cea_freq_hz"] = out["cea_real_per_s"] = np.nan
        out["cea_label"] = ""
        out["cea_unstable"] = pd.NA
    if not td.empty:
        tdi = td.set_index("point_id")
        for column in tdi.columns:
            out[f"td_{column}"] = out["point_id"].map(tdi[column])
    unstable = _unstable_frequencies(cea)
    out["agreement"] = [_agreement(row, unstable.get(row.point_id, []))
                        for row in out.itertuples(index=False)]
    td_freq = out["td_freq_hz"] if "td_freq_hz" in out else pd.Series(np.nan, index=out.index)
    td_squeal = out["td_status"].eq("squeal") if "td_status" in out else \
        pd.Series(False, index=out.index)
    has_td = out["td_status"].notna() if "td_status" in out else td_squeal
    cea_freq = out["cea_freq_hz"].where(out["cea_unstable"].fillna(False).astype(bool))
    out["squeal_freq_hz"] = np.where(has_td, td_freq.where(td_squeal), cea_freq)
    out["squeals"] = np.where(has_td, td_squeal, out["cea_unstable"].fillna(False).astype(bool))
    out.loc[out["status"].eq("failed"), "squeals"] = False
    reason = out["td_reason"] if "td_reason" in out else out.get("reason", pd.Series("", index=out.index))
    reason = reason.astype(str)
    out["verdict"] = np.where(has_td & td_squeal,
                              np.where(reason.eq("limit cycle"), LIMIT_CYCLE, GROWING),
                              out["status"].astype(str))
    return out


def _unstable_frequencies(cea: pd.DataFrame) -> dict[str, list[float]]:
    if cea.empty:
        return {}
    unstable = cea[cea["real_per_s"] > 0]
    return {pid: list(group["freq_hz"]) for pid, group in unstable.groupby("point_id")}


def _agreement(row, unstable: list[float]) -> str:
    status = row.status
    td_status = getattr(row, "td_status", None)
    has_td = isinstance(td_status, str) and td_status != ""
    has_cea = isinstance(row.cea_label, str) and np.isfinite(row.cea_real_per_s)
    if status == "failed":
        return "failed"
    if not has_td:
        return "CEA only"
    if td_status == "diverged":
        return "TD diverged"
    if not has_cea:
        return "TD only"
    td_squeal = td_status == "squeal"
    if row.cea_real_per_s > 0 and td_squeal:
        f = row.td_freq_hz

        def near(g):
            return abs(f - g) <= FREQ_TOLERANCE * g
        if near(row.cea_freq_hz):
            return "same frequency"
        return "other unstable mode" if any(near(g) for g in unstable) else "not an unstable mode"
    if row.cea_real_per_s > 0:
        return "CEA unstable, TD stable"
    return "CEA stable, TD squeal" if td_squeal else "both stable"


def axis_value(name: str, value) -> str:
    """'track.gauge_mm', 1447 -> 'gauge 1447 mm' (short, for titles and tick labels)."""
    short = {"friction.mu0": "μ0", "track.gauge_mm": "gauge",
             "contact.I.lateral_position_mm": "Y_w(I)", "contact.II.lateral_position_mm": "Y_w(II)",
             "vehicle.speed_kmh": "V0", "wheel.side": "wheel"}
    label = axis_label(name)
    unit = label.rsplit("[", 1)[-1].rstrip("]") if "[" in label else "-"
    text = f"{value:g}" if isinstance(value, (int, float, np.number)) else str(value)
    return f"{short.get(name, label.split(' [')[0])} {text}{'' if unit == '-' else ' ' + unit}"


def axis_label(name: str) -> str:
    """'friction.mu0' -> 'μ0 [-]', 'track.gauge_mm' -> 'track gauge [mm]', ..."""
    known = {"friction.mu0": "friction coefficient μ0 [-]", "track.gauge_mm": "track gauge [mm]",
             "contact.I.lateral_position_mm": "tread contact position Y_w(I) [mm]",
             "contact.II.lateral_position_mm": "flange contact position Y_w(II) [mm]",
             "vehicle.speed_kmh": "speed [km/h]", "track.curve_radius_m": "curve radius [m]"}
    if name in known:
        return known[name]
    leaf = name.split(".")[-1]
    base, unit = split_unit(leaf)
    words = name.rsplit(".", 1)[0].replace(".", " ") + " " + base.replace("_", " ")
    return f"{words.strip()} [{unit or '-'}]"
