"""The numbers behind docs/paper-comparison.md, from the results of `make paper`.

    python scripts/paper_findings.py study/paper/results > study/paper/findings.md

Reads case_a.h5, case_b.h5, case_c.h5 (the paper's Table 1 cases) and, when present,
case_a_constant.h5 / case_b_constant.h5 / case_c_constant.h5 (the same cases with
constant friction), case_a_loss3.h5 and case_c_loss3.h5 (sensitivity sweeps with the
wheel materials' loss factors times 3: rubber 0.3, the upper end of the literature
range), and prints the damping of the wheel modes that decide the findings, then one
Markdown section per finding of the paper's Section 4 and 5 with what this model gives.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from squeal_cli.report.data import load_results

MU = "friction.mu0"
YW = "contact.I.lateral_position_mm"
GAUGE = "track.gauge_mm"


def _load(directory: Path, name: str):
    path = directory / f"{name}.h5"
    return load_results(path) if path.is_file() else None


def _grid(points: pd.DataFrame, rows: str, cols: str, value) -> pd.DataFrame:
    """A rows x cols table of value(group) over the points of each cell."""
    table = {}
    for (r, c), group in points.groupby([rows, cols]):
        table.setdefault(r, {})[c] = value(group)
    return pd.DataFrame(table).T.sort_index()


def _cell(group: pd.DataFrame) -> str:
    """'535' (squeal at 535 Hz), '·' stable, '(535)' CEA-unstable but decays, 'x' failed;
    several points in one cell are joined with '/'."""
    out = []
    for row in group.to_dict("records"):
        if row["status"] == "failed":
            out.append("x")
        elif row["squeals"]:
            out.append(f"{row['squeal_freq_hz']:.0f}")
        elif row.get("cea_unstable") is True:
            out.append(f"({row['cea_freq_hz']:.0f})")
        else:
            out.append("·")
    return "/".join(out)


def _markdown(table: pd.DataFrame, corner: str) -> str:
    head = "| " + corner + " | " + " | ".join(f"{c:g}" for c in table.columns) + " |"
    rule = "|---" * (len(table.columns) + 1) + "|"
    body = ["| " + f"{idx:g}" + " | " + " | ".join(str(v) for v in row) + " |"
            for idx, row in zip(table.index, table.to_numpy())]
    return "\n".join([head, rule, *body])


def _agreement(results) -> str:
    counts = results.points["agreement"].value_counts()
    return ", ".join(f"{k}: {v}" for k, v in counts.items())


def _clusters(points: pd.DataFrame) -> str:
    sq = points[points["squeals"].astype(bool)]
    if sq.empty:
        return "none"
    freq = np.sort(sq["squeal_freq_hz"].to_numpy(float))
    groups: list[list[float]] = []
    for f in freq:
        if groups and f <= groups[-1][0] * 1.05:
            groups[-1].append(f)
        else:
            groups.append([f])
    parts = []
    for g in groups:
        labels = sq[sq["squeal_freq_hz"].between(g[0], g[-1])]["cea_label"].astype(str)
        parts.append(f"{np.median(g):.0f} Hz ({len(g)} points, {g[0]:.0f}-{g[-1]:.0f}; CEA: "
                     f"{labels.mode().iloc[0] if len(labels) else '-'})")
    return "; ".join(parts)


def _levels(points: pd.DataFrame, by: list[str]) -> str:
    """Axial/radial levels of the limit cycles and their spread over the tread position
    at fixed other parameters."""
    sq = points[points["td_status"].eq("squeal") & points["reason"].eq("limit cycle")]
    if sq.empty:
        return "no settled limit cycle"
    spread = [g["td_axial_db"].max() - g["td_axial_db"].min()
              for _, g in sq.groupby(by) if len(g) > 1] if by else []
    psi = np.radians(sq["angle_of_attack_deg"].astype(float)) if "angle_of_attack_deg" in sq \
        else None
    V0 = sq["td_axial_rms_m_s"] / sq["td_axial_over_V0"]
    text = (f"{len(sq)} settled limit cycles: axial {sq['td_axial_db'].min():.1f}-"
            f"{sq['td_axial_db'].max():.1f} dB, radial {sq['td_radial_db'].min():.1f}-"
            f"{sq['td_radial_db'].max():.1f} dB re 1e-6 m/s (RMS); radial above axial at "
            f"{int((sq['td_radial_db'] > sq['td_axial_db']).sum())} of them")
    if psi is not None and psi.notna().all():
        ratio = sq["td_axial_peak_m_s"] / (np.abs(psi) * V0)
        text += (f"; axial peak / (ψ V0) {ratio.min():.2f}-{ratio.max():.2f} "
                 f"(median {ratio.median():.2f})")
    if spread:
        text += (f"; spread of the axial level over Y_w(I) at fixed {', '.join(by)}: "
                 f"up to {max(spread):.1f} dB (median {np.median(spread):.1f} dB)")
    return text


def case_section(title: str, results, rows: str, cols: str, level_by: list[str]) -> str:
    pts = results.points
    parts = [f"## {title}", "",
             f"{len(pts)} points; status: " + ", ".join(f"{k} {v}" for k, v in pts["status"].value_counts().items()) + ".", "",
             f"Squeal frequency (Hz; '·' stable, '(f)' CEA-unstable at f but decays in time, "
             f"one entry per gauge in increasing order, joined by '/'):", "",
             _markdown(_grid(pts, rows, cols, _cell), f"{rows} \\ {cols}"), "",
             f"- Frequencies: {_clusters(pts)}",
             f"- CEA against time domain: {_agreement(results)}",
             f"- Levels: {_levels(pts, level_by)}", ""]
    return "\n".join(parts)


def constant_section(title: str, falling, constant) -> str:
    def count(r):
        pts = r.points
        squeals = pts["squeals"].astype(bool)
        text = f"{int(squeals.sum())} of {len(pts)} squeal"
        if pts["contact_points"].nunique() > 1:
            text += " (" + ", ".join(
                f"{int(squeals[pts['contact_points'] == n].sum())} of "
                f"{int((pts['contact_points'] == n).sum())} with {n} contact point{'s' if n > 1 else ''}"
                for n in sorted(pts["contact_points"].unique())) + ")"
        return text
    squealing = constant.points[constant.points["squeals"].astype(bool)]
    return "\n".join([f"## {title}", "",
                      f"- falling friction (the case as in the paper): {count(falling)}",
                      f"- constant friction (friction.law: constant): {count(constant)}; "
                      f"frequencies {_clusters(squealing) if len(squealing) else 'none'}", ""])


# the wheel modes whose damping decides the findings (case a: 0/1/2-ND axial; cases b
# and c: the 3-ND pair and the 4-ND modes)
DECIDING_MODES = ("axial 1ND", "axial 0ND", "axial 2ND", "axial-radial 3ND",
                  "axial-radial 3ND #2", "radial 4ND", "axial 4ND")
LOSS_SCALE = 3.0     # the sensitivity sweeps' wheel.loss_factor_scale (Makefile `paper`)


def damping_section() -> str:
    """The default wheel's damping of the deciding modes: the ratio in use, its parts
    and where it comes from, at the shipped loss factors and at LOSS_SCALE times them."""
    from squeal_cli.analysis.model import DEFAULT_WHEEL, default_wheel_modes
    from squeal_cli.dynamics.wheel_geometry import load_geometry
    modes = default_wheel_modes()
    scaled = modes.with_loss_factor_scale(LOSS_SCALE)
    names = list(load_geometry(DEFAULT_WHEEL)[0].materials)     # in the geometry's order
    loss = ", ".join(f"{name} {modes.loss_factors[name]:g}" for name in names)
    rows = [f"## Wheel damping of the deciding modes (default wheel: loss factors {loss})", "",
            "| mode | f [Hz] | ζ in use | source | " + " | ".join(f"{n} part" for n in names)
            + f" | ζ with loss factors × {LOSS_SCALE:g} | ζω [1/s] |",
            "|---" * (6 + len(names)) + "|"]
    parts = modes.damping_parts
    for label in DECIDING_MODES:
        i = int(np.flatnonzero(modes.label == label)[0])
        rows.append(f"| {label} | {modes.freq_hz[i]:.0f} | {modes.damping_ratio[i]:.2e} | "
                    f"{modes.damping_source[i]} | "
                    + " | ".join(f"{parts[n][i]:.2e}" for n in names)
                    + f" | {scaled.damping_ratio[i]:.2e} | "
                    f"{modes.damping_ratio[i] * 2 * np.pi * modes.freq_hz[i]:.1f} |")
    rows += ["", "Before the wheel's damping came from its materials, every mode had "
             "ζ = 0.002 (assumed).", ""]
    return "\n".join(rows)


def main(directory: str) -> None:
    d = Path(directory)
    a, b, c = (_load(d, f"case_{k}") for k in "abc")
    out = ["# Findings of the paper study (generated by scripts/paper_findings.py)", "",
           damping_section()]
    if a is not None:
        out.append(case_section("Case a: inner wheel, one contact point (gauge 1445 mm)", a,
                                MU, YW, [MU]))
    if b is not None:
        out.append(case_section("Case b: inner wheel, tread + flange back (gauges 1446-1450 mm)",
                                b, YW, MU, [MU, GAUGE]))
    if c is not None:
        out.append(case_section("Case c: outer wheel, tread + flange (gauges 1445-1450 mm)", c,
                                YW, MU, [MU, GAUGE]))
    for name, falling in (("a", a), ("b", b), ("c", c)):
        constant = _load(d, f"case_{name}_constant")
        if falling is not None and constant is not None:
            out.append(constant_section(f"Case {name} with constant friction", falling, constant))
    damped = _load(d, "case_a_loss3")
    if damped is not None:
        out.append(case_section(f"Case a with the wheel's loss factors × {LOSS_SCALE:g} "
                                "(sensitivity: rubber 0.3)", damped, MU, YW, [MU]))
    damped = _load(d, "case_c_loss3")
    if damped is not None:
        out.append(case_section(f"Case c with the wheel's loss factors × {LOSS_SCALE:g} "
                                "(sensitivity: rubber 0.3)", damped, YW, MU, [MU, GAUGE]))
    print("\n".join(out))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "study/paper/results")
