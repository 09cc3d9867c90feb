"""Per-point figures: the time history with a zoom window and the spectrograms of the
wheel's axial and radial velocity (the paper's Figs. 9, 11-13), from the traces stored in
the results file or, when none is stored, by simulating the point again from its case
file; and the microphone and sensor spectrograms of each point (Figs. 15, 16;
``report.sound``), from the point simulated again (they need the modal velocities, which
stored traces do not keep)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from squeal_cli.analysis.model import build_point_model
from squeal_cli.analysis.sound import microphones_of, point_acoustics, point_sound
from squeal_cli.analysis.timedomain import simulate
from squeal_cli.config import load_case, parse_set_overrides
from squeal_cli.errors import CaseError
from squeal_cli.plan import build_plan
from squeal_cli.report.data import Results, axis_value
from squeal_cli.report.sound import plot_point_sound
from squeal_cli.report.timehistory import plot_time_history
from squeal_cli.sweep.store import read_trace


SHORT_ID = 12                # digits of a point id in titles and messages, as squeal plan shows


class PointError(ValueError):
    """A requested point cannot be shown (unknown id, no trace and no case file)."""


@dataclass(frozen=True)
class PointFigure:
    point_id: str
    path: Path
    source: str            # "stored trace" or "re-simulated"
    title: str


def loudest(results: Results, n: int) -> list[str]:
    """Ids of the ``n`` squealing points with the highest limit-cycle level (the larger of
    axial and radial dB), loudest first."""
    points = results.points
    if n <= 0 or "td_axial_db" not in points:
        return []
    squeal = points[points["td_status"].eq("squeal")].copy()
    squeal["level"] = np.fmax(squeal["td_axial_db"], squeal["td_radial_db"])
    return list(squeal.sort_values("level", ascending=False)["point_id"][:n])


def resolve_ids(results: Results, refs: list[str]) -> list[str]:
    """Point ids from references (an index in the plan or a prefix of at least 4 hex
    digits of the id); PointError for one that matches no point or several."""
    ids = list(results.points["point_id"])
    index = dict(zip(results.points["index"], ids)) if "index" in results.points else {}
    out = []
    for ref in refs:
        if ref.isdigit() and len(ref) < 4 and int(ref) in index:
            out.append(index[int(ref)])
            continue
        matches = [pid for pid in ids if pid.startswith(ref.lower())]
        if len(matches) != 1 or len(ref) < 4:
            what = "matches several points" if len(matches) > 1 else "matches no point"
            raise PointError(f"--point {ref}: {what} of the {len(ids)} in {results.path} "
                             f"(give an index or at least 4 hex digits of its id)")
        out.append(matches[0])
    return out


def point_title(results: Results, point_id: str) -> str:
    """'case, point 16 (id): μ0 = 0.45, gauge = 1445 mm, ...' and 'squeal: limit cycle at
    535 Hz, axial 98 dB, ...' (or 'squeal: growing at ...': its levels are not settled)."""
    row = results.points.set_index("point_id").loc[point_id]
    params = ", ".join(axis_value(a, row[a]) for a in results.axes)
    verdict = row["verdict"]            # squeal: limit cycle / squeal: growing / stable ...
    if row.get("td_status") == "squeal":
        verdict += (f" at {row['td_freq_hz']:.0f} Hz, axial {row['td_axial_db']:.0f} dB, "
                    f"radial {row['td_radial_db']:.0f} dB re 1e-6 m/s")
    return f"{results.name}, point {row.get('index', '?')} ({point_id[:SHORT_ID]}): {params}\n{verdict}"


def point_figures(results: Results, out_dir: Path, ids: list[str],
                  resimulate: bool = True) -> tuple[list[PointFigure], list[str]]:
    """Write the Fig. 9-style figure of each point; returns the figures and, for the points
    that could not be shown, one message each."""
    figures, problems = [], []
    rows = results.points.set_index("point_id")
    for pid in ids:
        stored = read_trace(results.path, pid)
        source = "stored trace"
        if stored is not None:
            trace = SimpleNamespace(**stored)
        elif resimulate:
            try:
                again = resimulated_point(results, pid)
            except PointError as exc:
                problems.append(str(exc))
                continue
            trace = again[-1]
            source = "re-simulated"
        else:
            problems.append(f"point {pid[:SHORT_ID]}: no stored trace (re-simulation is off)")
            continue
        row = rows.loc[pid]
        V0 = _speed(results, row)
        title = point_title(results, pid)
        path = out_dir / f"point_{pid[:SHORT_ID]}.png"
        plot_time_history(path, trace, V0, f"{title} ({source})")
        figures.append(PointFigure(pid, path, source, title))
        if source == "stored trace" and resimulate:   # stored traces keep no modal velocities
            try:
                again = resimulated_point(results, pid, "the stored trace has no modal "
                                                        "velocities for its sound")
            except PointError as exc:
                problems.append(str(exc))
                continue
        if resimulate:
            sound_path = _sound_figure(out_dir, pid, title, *again)
            if sound_path is not None:
                figures.append(PointFigure(pid, sound_path, "re-simulated",
                                           f"{title}: microphones and sensors"))
    return figures, problems


def _sound_figure(out_dir: Path, pid: str, title: str, loaded, point, model, trace):
    """The microphone and sensor spectrograms of a re-simulated point (None without an FE
    wheel: an imported modal-data file)."""
    sound, _ = point_sound(loaded, point.case, model, trace)
    if sound is None:
        return None
    acoustics, _ = point_acoustics(loaded, point.case, model.wheel)
    return plot_point_sound(out_dir / f"point_{pid[:SHORT_ID]}_sound.png", trace, acoustics,
                            microphones_of(point.case), point.case.track.gauge_mm * 1e-3,
                            model.wheel.rolling_radius, point.case.output.ground == "rigid",
                            sound, title)


def _speed(results: Results, row) -> float:
    """V0 [m/s] of a point: from its stored levels (rms / (rms/V0)), else the case."""
    rms, ratio = row.get("td_axial_rms_m_s"), row.get("td_axial_over_V0")
    if rms is not None and ratio and np.isfinite(ratio) and ratio > 0:
        return float(rms / ratio)
    speed = row.get("vehicle.speed_kmh")
    if speed is None or not np.isfinite(speed):
        speed = (results.case.get("vehicle") or {}).get("speed_kmh", 10.0)
    return float(speed) / 3.6


def simulate_again(results: Results, point_id: str):
    """The trace of a point simulated again from the case file the sweep ran (which must
    still exist, unchanged, and give the same point id)."""
    return resimulated_point(results, point_id)[-1]


def resimulated_point(results: Results, point_id: str, why: str = "no stored trace"):
    """(loaded case, point, point model, trace) of a point simulated again (see
    ``simulate_again``); ``why`` says in an error message why it had to be."""
    stored = results.attrs.get("case_file", "")
    short = point_id[:SHORT_ID]
    case_file = _case_file(results)
    if case_file is None:
        raise PointError(f"point {short}: {why}, and the case file '{stored}' "
                         f"is gone, so it cannot be simulated again")
    if Path(case_file).read_text(encoding="utf-8") != results.attrs.get("case_text"):
        raise PointError(f"point {short}: {why}, and {case_file} has changed since "
                         f"the sweep, so it cannot be simulated again")
    sets = {**_stored_sets(results), "analysis.time_domain.enabled": (True, "true")}
    try:                    # (enabling the time domain does not change a point's id)
        plan = build_plan(load_case(case_file, sets))
    except CaseError as exc:
        raise PointError(f"point {short}: {case_file} no longer loads: {exc}") from None
    match = [p for p in plan.points if p.point_id == point_id]
    if not match:
        raise PointError(f"point {short}: not in the plan of {case_file} any more")
    point = match[0]
    model = build_point_model(plan.loaded, point.case)
    return plan.loaded, point, model, simulate(model, point.case)


def _case_file(results: Results) -> str | None:
    """The case file the sweep ran: as stored (absolute since the case name is stored;
    older files kept the name as typed, relative to the directory the sweep ran in), else
    relative to the results file's directory; None when neither exists."""
    stored = results.attrs.get("case_file", "")
    if not stored:
        return None
    for candidate in (Path(stored), results.path.parent / stored):
        if candidate.is_file():
            return str(candidate)
    return None


def _stored_sets(results: Results) -> dict:
    """The --set overrides the sweep ran with, as load_case takes them."""
    raw = results.attrs.get("set_overrides")
    return parse_set_overrides(tuple(json.loads(raw))) if raw else {}
