"""``squeal report``: a results file -> figures, CSV tables and one page.

The page has, in order: what was run; a summary (status counts, squeal frequencies, CEA
against the time domain); the squeal-frequency maps (Fig. 10); the eigenvalue loci; the
limit-cycle levels (Fig. 20); the Monte-Carlo probabilities (random sweeps only); the
figures of single points (Fig. 9: those asked for, else the loudest few); the table of all
points; failed points with their reasons.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from squeal_cli.analysis.limitcycle import GROWING, LIMIT_CYCLE
from squeal_cli.errors import CaseError
from squeal_cli.report import levels, loci, maps, montecarlo, points as point_figs, sound
from squeal_cli.report.data import AGREEMENT, Results, load_results
from squeal_cli.report.page import Section, write_html, write_markdown
from squeal_cli.storage import write_atomically, write_error

MAX_TABLE_ROWS = 300


@dataclass
class ReportOptions:
    point_refs: list[str] = field(default_factory=list)
    loudest: int = 3                  # points shown when none is asked for
    resimulate: bool = True           # simulate a point again when no trace is stored
    fmt: str = "html"
    csv: bool = False
    map_x: str | None = None
    map_y: str | None = None
    map_panels: str | None = None
    bands_hz: list[float] | None = None


@dataclass
class Report:
    page: Path
    figures: list[Path]
    csv: list[Path]
    problems: list[str]
    results: Results


def build_report(results_path: str | Path, out_dir: str | Path, options: ReportOptions) -> Report:
    """Write the report of a results file into ``out_dir`` (see the module docstring).
    Raises ValueError (bad option), point_figs.PointError (unknown point), OSError (the
    results file cannot be read) or CaseError (the folder cannot be written, or holds a
    file of the report's names that squeal did not write)."""
    results = load_results(results_path)
    if results.points.empty:
        raise ValueError(f"{results_path}: the results file holds no point yet")
    ids = point_figs.resolve_ids(results, options.point_refs) if options.point_refs \
        else point_figs.loudest(results, options.loudest)
    out = Path(out_dir)
    _prepare_folder(out)
    try:
        report = _write_report(results, out, ids, options)
    except OSError as exc:
        raise write_error(out, exc, "writing the report") from None
    written = [report.page, *report.figures, *report.csv]
    try:
        write_atomically(out / MANIFEST, json.dumps(sorted({p.name for p in written})).encode())
    except CaseError:
        pass            # the report is complete; a later one then treats its files as foreign
    return report


MANIFEST = ".squeal-report.json"        # the files the last report wrote into its folder
_OURS = ("index.html", "report.md", "*.png", "points.csv", "cea.csv", "td.csv")


def _prepare_folder(out: Path) -> None:
    """Make ``out`` ready for a report: created if needed; the files of the previous report
    squeal wrote there (its manifest) removed; refused if it holds a file of a report's
    names that squeal did not write. Other files are left alone."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise write_error(out, exc, "creating the report folder") from None
    if not out.is_dir():
        raise CaseError.single(str(out), "is not a folder")
    try:
        previous = set(json.loads((out / MANIFEST).read_text(encoding="utf-8")))
    except (OSError, ValueError, TypeError):
        previous = set()
        if _old_report(out):            # written before reports kept a manifest
            previous = {p.name for pattern in _OURS for p in out.glob(pattern)}
    foreign = sorted(p for pattern in _OURS for p in out.glob(pattern) if p.name not in previous)
    if foreign:
        raise CaseError.single(str(foreign[0]), "exists and was not written by squeal report: "
                                                "choose another -o folder (or move the file)")
    try:
        for name in previous:
            path = out / name
            if path.parent == out and path.is_file():
                path.unlink()
        write_atomically(out / MANIFEST, b"[]", blame=out)
    except OSError as exc:
        raise write_error(out, exc, "removing the previous report") from None


def _old_report(out: Path) -> bool:
    """Whether ``out`` holds the page of a squeal report written without a manifest."""
    for name, start in (("index.html", "<title>squeal report:"), ("report.md", "# squeal report:")):
        try:
            head = (out / name).read_text(encoding="utf-8", errors="replace")[:400]
        except OSError:
            continue
        if start in head:
            return True
    return False


def _write_report(results: Results, out: Path, ids: list[str], options: ReportOptions) -> Report:
    """The figures, tables and page of the report (see build_report)."""
    sections = [_run_section(results), _summary_section(results, out)]
    problems: list[str] = []
    figures = [p for s in sections for p, _ in s.figures]
    for make in (_maps_section, _loci_section, _levels_section, _sound_section,
                 _montecarlo_section):
        section = make(results, out, options)
        if section is not None:
            sections.append(section)
            figures += [p for p, _ in section.figures]
    shown, missing = point_figs.point_figures(results, out, ids, options.resimulate)
    chosen = ("the points asked for" if options.point_refs else
              f"the {len(ids)} loudest squealing point(s) (choose others with --point)")
    problems += missing
    if shown or missing:
        sections.append(Section(
            "Single points (Fig. 9 style)",
            [f"Shown: {chosen}. "
             "Wheel (solid) and rail (dashed) velocity at the tread contact, axial and radial, "
             "normalised by the rolling speed V0, with the last 5 ms zoomed, and the spectrograms "
             "of the wheel velocity in dB re 1e-6 m/s; for re-simulated points also the "
             "spectrograms of the SPL at the microphones (Fig. 15 style) and of the "
             "acceleration at the sensors (Fig. 16 style) with their one-third-octave "
             "spectra."] + [f"Not shown: {m}" for m in missing],
            figures=[(f.path, f"{f.title.replace(chr(10), ': ')} ({f.source})") for f in shown]))
        figures += [f.path for f in shown]
    sections.append(_points_section(results))
    failed = results.points[results.points["status"] == "failed"]
    if not failed.empty:
        sections.append(Section("Failed points", [f"{len(failed)} point(s) failed; rerun them "
                                                  f"with squeal sweep --rerun-failed."],
                                tables=[("", failed[["index", "point_id", "reason"]])]))
    csv = _write_csv(results, out) if options.csv else []
    title = f"squeal report: {results.name}"
    writer = write_markdown if options.fmt == "md" else write_html
    page = writer(out / ("report.md" if options.fmt == "md" else "index.html"), title, sections)
    return Report(page, figures, csv, problems, results)


def _run_section(results: Results) -> Section:
    a = results.attrs
    case = results.case
    paragraphs = [case.get("description", ""),
                  f"Results file {results.path}, case file {a.get('case_file', '?')}: "
                  f"{a.get('points_stored', len(results.points))} of "
                  f"{a.get('points_planned', len(results.points))} planned points stored "
                  f"({results.mode} sweep over {', '.join(results.axes) or 'no axis'}).",
                  "Software: " + ", ".join(f"{k[8:]} {v}" for k, v in sorted(a.items())
                                           if k.startswith("version_"))]
    return Section("What was run", [p for p in paragraphs if p])


def _summary_section(results: Results, out: Path) -> Section:
    pts = results.points
    status = pts["verdict"].value_counts()
    counts = pd.DataFrame({"status": status.index, "points": status.to_numpy()})
    squeal = pts[pts["squeals"].astype(bool)]
    clusters = _frequency_clusters(squeal)
    agreement = levels.agreement_counts(results)
    still = pts[pts["verdict"].eq(GROWING)]["agreement"].value_counts()
    agree = pd.DataFrame({"CEA against time domain": agreement.index,
                          "points": agreement.to_numpy(),
                          "of them still growing": [int(still.get(k, 0)) for k in agreement.index],
                          "meaning": [AGREEMENT[k] for k in agreement.index]})
    n_ran = int((pts["status"] != "failed").sum())
    settled, growing = int(pts["verdict"].eq(LIMIT_CYCLE).sum()), int(pts["verdict"].eq(GROWING).sum())
    if settled or growing:
        how = (f": {settled} reach a limit cycle, {growing} {'is' if growing == 1 else 'are'} still "
               f"growing at the end of the run (their levels are no limit-cycle levels)")
    else:
        how = " (CEA: an unstable eigenvalue)" if len(squeal) else ""
    paragraphs = [f"{len(squeal)} of {n_ran} points that ran squeal{how}."]
    if "mu0_substituted" in pts and pts["mu0_substituted"].astype(bool).any():
        n = int(pts["mu0_substituted"].astype(bool).sum())
        paragraphs.append(f"{n} point(s) use the steady state of another μ0 (missing_mu0: nearest); "
                          f"see the column table_mu0.")
    fig = levels.summary_figure(results, out / "summary.png")
    return Section("Summary", paragraphs,
                   tables=[("Points by status", counts),
                           ("Squeal frequencies (points within 3 % grouped)", clusters),
                           ("CEA and time domain per point", agree)],
                   figures=[(fig, "Squeal frequencies (left) and the agreement of CEA with the "
                                  "time domain (right)")])


def _frequency_clusters(squeal: pd.DataFrame) -> pd.DataFrame:
    """Squeal frequencies grouped where they lie within 3 % of each other."""
    freq = np.sort(squeal["squeal_freq_hz"].dropna().to_numpy(float))
    groups: list[list[float]] = []
    for f in freq:
        if groups and f <= groups[-1][0] * 1.03:
            groups[-1].append(f)
        else:
            groups.append([f])
    rows = []
    for g in groups:
        sel = squeal[squeal["squeal_freq_hz"].between(g[0], g[-1])]
        labels = sel["cea_label"].dropna().astype(str)
        span = f"{g[0]:.0f}" if round(g[0]) == round(g[-1]) else f"{g[0]:.0f}-{g[-1]:.0f}"
        rows.append({"frequency [Hz]": span, "points": len(g),
                     "limit cycle": int(sel["verdict"].eq(LIMIT_CYCLE).sum()),
                     "growing": int(sel["verdict"].eq(GROWING).sum()),
                     "least stable wheel mode (CEA)": labels.mode().iloc[0] if len(labels) else "–"})
    return pd.DataFrame(rows, columns=["frequency [Hz]", "points", "limit cycle", "growing",
                                       "least stable wheel mode (CEA)"])


def _maps_section(results: Results, out: Path, options: ReportOptions) -> Section | None:
    paths = maps.frequency_maps(results, out, options.map_x, options.map_y, options.map_panels)
    if not paths:
        return None
    return Section("Squeal-frequency maps (Fig. 10 style)",
                   ["Filled circles: the point squeals, coloured and labelled by its squeal "
                    "frequency (limit cycle; the CEA frequency where no time domain ran). Open "
                    "squares: stable. Open circles: CEA finds an unstable eigenvalue but the "
                    "vibration decays in the time domain. * : the limit cycle was still growing "
                    "at the end of the run."],
                   figures=paths)


def _loci_section(results: Results, out: Path, options: ReportOptions) -> Section | None:
    path = loci.eigenvalue_loci(results, out / "loci.png")
    if path is None:
        return None
    return Section("Eigenvalue loci (CEA)",
                   ["Real part of the least stable eigenvalues against each swept parameter, "
                    "coloured by the wheel mode that dominates them; a positive real part means "
                    "the point can squeal at that frequency. Right: the same eigenvalues over "
                    "frequency."], figures=[(path, "Eigenvalue loci")])


def _levels_section(results: Results, out: Path, options: ReportOptions) -> Section | None:
    bars = levels.level_bars(results, out / "levels_bars.png")
    scatter = levels.level_scatter(results, out / "levels.png")
    figs = [(p, c) for p, c in ((bars, "Limit-cycle levels per squealing point (Fig. 20 style)"),
                                (scatter, "Limit-cycle levels against the swept parameters"))
            if p is not None]
    if not figs:
        return None
    sel = levels.limit_cycles(results)
    growing = len(levels.squealing(results)) - len(sel)
    text = [f"Axial and radial wheel vibration of the {len(sel)} points that reach a limit cycle, "
            f"RMS over the last quarter of the run, in dB re 1e-6 m/s."]
    if "angle_of_attack_deg" in sel and sel["angle_of_attack_deg"].notna().any():
        ref = levels.psi_v0_db(sel, levels.point_speeds(sel))
        diff = sel["td_axial_db"] - ref
        text.append(f"The paper's rough estimate v_max ≈ ψ V0 (ψ: angle of attack) as the RMS of a "
                    f"sine is {ref.median():.1f} dB; the axial limit-cycle levels lie "
                    f"{diff.min():+.1f} to {diff.max():+.1f} dB from it (median "
                    f"{diff.median():+.1f} dB).")
    if growing:
        text.append(f"{growing} point{' still growing' if growing == 1 else 's still growing'} at "
                    f"the end of the run {'is' if growing == 1 else 'are'} left out of these "
                    f"statistics (hatched in the bars): a longer run gives their limit cycle.")
    return Section("Limit-cycle levels", text, figures=figs)


def _sound_section(results: Results, out: Path, options: ReportOptions) -> Section | None:
    columns = sound.microphone_columns(results)
    if not columns:
        return None
    figures = []
    for k, column in enumerate(columns):
        path = sound.level_map(results, out / f"sound_map_{k + 1}.png", column)
        if path is not None:
            figures.append((path, f"A-weighted SPL at '{column.removeprefix('td_spl_dba.')}'"))
    chart = sound.band_chart(results, out / "sound_bands.png")
    if chart is not None:
        figures.append((chart, "One-third-octave spectra of the loudest point"))
    table = sound_table(results)
    if not figures and table.empty:
        return None
    text = ["Sound power of the simulated wheel and the sound pressure level at each "
            "microphone, from its limit cycle (last quarter of the run): radiation "
            "efficiency of each mode, monopole (radial) and dipole (axial) directivity, "
            "rigid-ground reflection unless the case says none; no rolling or flange "
            "noise, no shielding, no other wheels."]
    growing = int(table["status"].eq(GROWING).sum()) if "status" in table else 0
    if growing:
        text.append(f"{growing} of these point(s) are still growing at the end of the run "
                    f"(status '{GROWING}', * in the maps): their levels are those of the last "
                    f"quarter of the run, not of a limit cycle.")
    return Section("Sound (docs/sound.md)", text,
                   tables=[("Squealing points, loudest first", table.head(MAX_TABLE_ROWS))],
                   figures=figures)


def sound_table(results: Results) -> pd.DataFrame:
    """Squealing points, loudest first: the sweep axes, status (limit cycle or still
    growing), frequency, L_W, L_WA and the SPL (dB and dB(A)) at each microphone."""
    pts = results.points
    if "td_sound_power_db" not in pts:
        return pd.DataFrame()
    sel = pts[pts["squeals"].astype(bool) & pts["td_sound_power_db"].notna()]
    names = {"index": "index", **{a: a for a in results.axes}, "verdict": "status",
             "td_freq_hz": "f [Hz]",
             "td_sound_power_db": "L_W [dB re 1 pW]", "td_sound_power_dba": "L_WA [dB(A)]"}
    for column in sound.microphone_columns(results):
        mic = column.removeprefix("td_spl_dba.")
        names[f"td_spl_db.{mic}"] = f"{mic} [dB]"
        names[column] = f"{mic} [dB(A)]"
    table = sel.sort_values("td_sound_power_dba", ascending=False)[[c for c in names if c in sel]]
    return table.rename(columns=names).round(1)


def _montecarlo_section(results: Results, out: Path, options: ReportOptions) -> Section | None:
    if results.mode != "random":
        return None
    ran = montecarlo.ran(results)
    total = montecarlo.probability(int(ran["squeals"].astype(bool).sum()), len(ran))
    n_growing = int(ran["verdict"].eq(GROWING).sum())
    bands = montecarlo.band_probabilities(results, options.bands_hz or
                                          montecarlo.default_bands(results))
    band_table = pd.DataFrame([{"band": b, "squeal points": p.k, "of them still growing": g,
                                "of": p.n, "probability [95 % interval]": p.text().split(" (")[0]}
                               for b, p, g in bands])
    found = montecarlo.sensitivities(results)
    sens_table = pd.DataFrame([{"input": s.axis, "AUC": f"{s.auc:.2f}",
                                "p-value": f"{s.p_value:.2g}"} for s in found])
    fig = montecarlo.sensitivity_figure(results, out / "montecarlo.png", found)
    return Section(
        "Monte Carlo: probability of squeal",
        [f"Probability of squeal {total.text()}, {montecarlo.CONFIDENCE:.0%} Wilson interval, over "
         f"the {total.n} draws that ran" + (f"; {n_growing} of the {total.k} squealing draws are "
                                            f"still growing at the end of the run"
                                            if n_growing else "") + ".",
         "AUC: the probability that a squealing draw has a larger value of the input than a stable "
         "one (0.5: no influence; near 1 or 0: squeal mostly above or below some value); p-value "
         "of the Mann-Whitney test that it is 0.5."],
        tables=[("By frequency band", band_table), ("Sensitivity, most influential first",
                                                    sens_table)],
        figures=[(fig, "Probability of squeal per bin of each input")] if fig else [])


def points_table(results: Results) -> pd.DataFrame:
    """One row per point: the sweep axes, status (squeal split into limit cycle and still
    growing: limitcycle.GROWING), CEA and time-domain figures."""
    pts = results.points
    columns = {"index": "index", "point_id": "point id", **{a: a for a in results.axes},
               "contact_points": "contacts", "verdict": "status", "cea_freq_hz": "CEA f [Hz]",
               "cea_real_per_s": "CEA Re λ [1/s]", "cea_label": "CEA mode",
               "td_freq_hz": "TD f [Hz]", "td_axial_db": "axial [dB]",
               "td_radial_db": "radial [dB]", "agreement": "CEA vs TD"}
    table = pts[[c for c in columns if c in pts]].copy()
    if "td_status" in pts:          # a stable point's residual has no squeal frequency or level
        quiet = ~pts["td_status"].eq("squeal")
        for column in ("td_freq_hz", "td_axial_db", "td_radial_db"):
            table.loc[quiet, column] = np.nan
    table = table.rename(columns=columns)
    return table.assign(**{"point id": table["point id"].str[:point_figs.SHORT_ID]})


def _points_section(results: Results) -> Section:
    table = points_table(results)
    note = [] if len(table) <= MAX_TABLE_ROWS else [
        f"The first {MAX_TABLE_ROWS} of {len(table)} points; squeal report --csv writes them all."]
    return Section("All points", note, tables=[("", table.head(MAX_TABLE_ROWS))])


def _write_csv(results: Results, out: Path) -> list[Path]:
    """points.csv (the joined per-point table), cea.csv, td.csv."""
    paths = []
    for name, frame in (("points", results.points), ("cea", results.cea), ("td", results.td)):
        if frame.empty:
            continue
        path = out / f"{name}.csv"
        frame.to_csv(path, index=False)
        paths.append(path)
    return paths

