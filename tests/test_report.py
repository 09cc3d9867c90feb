"""squeal report through the real command on the CI smoke sweep and a tiny Monte-Carlo
sweep: figures, page, CSV, re-simulation, statistics and bad input."""

from __future__ import annotations

import re
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
from PIL import Image

from squeal_cli.report import data, montecarlo
from tests.conftest import REPO
from tests.test_sweep import SMOKE, squeal

MONTECARLO = REPO / "tests" / "data" / "montecarlo.yaml"


@pytest.fixture(scope="module")
def smoke_report(tmp_path_factory):
    root = tmp_path_factory.mktemp("report")
    results = root / "smoke.h5"
    run = squeal("sweep", SMOKE, "-o", results, "-j", 2, "--quiet")
    assert run.returncode == 0, run.stderr
    out = root / "report"
    made = squeal("report", results, "-o", out, "--csv")
    assert made.returncode == 0, made.stderr
    return results, out, made


def _linked(page: Path, pattern: str) -> set[str]:
    return set(re.findall(pattern, page.read_text(encoding="utf-8")))


def test_report_writes_valid_figures_all_linked_from_the_page(smoke_report):
    results, out, made = smoke_report
    pngs = sorted(out.glob("*.png"))
    names = {p.name for p in pngs}
    # maps, loci, summary, levels (bars + scatter) and the three loudest points
    assert {"map.png", "loci.png", "summary.png", "levels.png", "levels_bars.png"} <= names
    # the three loudest points: their stored traces, and their sound (re-simulated: stored
    # traces keep no modal velocities)
    assert len([n for n in names if n.startswith("point_") and "_sound" not in n]) == 3
    assert len([n for n in names if n.endswith("_sound.png")]) == 3
    for png in pngs:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        with Image.open(png) as image:
            width, height = image.size
            assert 500 <= width <= 4000 and 300 <= height <= 3000, (png.name, image.size)
            # not blank: a real figure has many distinct colours
            assert len(image.convert("RGB").getcolors(maxcolors=1 << 20) or []) > 50
            # no title runs off the figure: its top band's outer columns are background
            # (the sound figure's one-line title once did, by 30-40 dark pixels)
            grey = np.asarray(image.convert("L"))
            top = grey[:max(1, height // 12)]
            edges = np.concatenate([top[:, :3].ravel(), top[:, -3:].ravel()])
            assert (edges < 200).sum() == 0, (png.name, "title clipped at the edges")
    assert _linked(out / "index.html", r"<img src='([^']+)'") == names
    assert f"page: {out / 'index.html'}" in made.stdout


def test_csv_tables_equal_the_results_file(smoke_report):
    results, out, _ = smoke_report
    points = pd.read_csv(out / "points.csv")
    with h5py.File(results) as f:
        ids = f["points"]["point_id"][()].astype(str)
        status = f["points"]["status"][()].astype(str)
        td = {k: f["td"][k][()] for k in ("point_id", "freq_hz", "axial_db")}
    assert list(points["point_id"]) == list(ids)
    assert list(points["status"]) == list(status)
    by_id = points.set_index("point_id")
    for pid, freq, level in zip(td["point_id"].astype(str), td["freq_hz"], td["axial_db"]):
        assert by_id.loc[pid, "td_freq_hz"] == pytest.approx(freq, rel=1e-12)
        assert by_id.loc[pid, "td_axial_db"] == pytest.approx(level, rel=1e-12)
    assert {"cea.csv", "td.csv"} <= {p.name for p in out.glob("*.csv")}


def test_page_summary_counts_match_the_stored_statuses(smoke_report):
    results, out, _ = smoke_report
    text = (out / "index.html").read_text(encoding="utf-8")
    with h5py.File(results) as f:
        status = f["td"]["status"][()].astype(str)
    n_squeal = int(np.sum(status == "squeal"))
    assert f"{n_squeal} of {len(status)} points that ran squeal" in text


def test_a_point_without_stored_trace_is_simulated_again_identically(tmp_path):
    """The smoke case keeps traces of squealing points only: a stable point (with constant
    friction on one contact point; with falling friction every smoke point squeals) is
    re-simulated, and its limit-cycle analysis reproduces the stored figures exactly
    (deterministic)."""
    from squeal_cli.analysis.limitcycle import analyse
    from squeal_cli.config import load_case
    from squeal_cli.report.points import simulate_again
    results = tmp_path / "constant.h5"
    run = squeal("sweep", SMOKE, "-o", results, "--quiet", "--set", "friction.law=constant",
                 "--set", "track.gauge_mm=1445", "--set", "contact.I.lateral_position_mm=5")
    assert run.returncode == 0, run.stderr
    loaded = data.load_results(results)
    stable = loaded.points[loaded.points["td_status"] == "stable"]
    assert not stable.empty
    row = stable.iloc[0]
    made = squeal("report", results, "-o", tmp_path, "--point", row["point_id"][:8])
    assert made.returncode == 0, made.stderr
    assert (tmp_path / f"point_{row['point_id'][:12]}.png").is_file()
    assert "re-simulated" in (tmp_path / "index.html").read_text(encoding="utf-8")
    trace = simulate_again(loaded, row["point_id"])
    kick = load_case(str(SMOKE)).case.analysis.time_domain.perturbation
    V0 = row["td_axial_rms_m_s"] / row["td_axial_over_V0"]
    figures = analyse(trace, V0, kick.start_s + kick.duration_s)
    assert figures.status == row["td_status"]
    assert figures.axial_rms_m_s == pytest.approx(row["td_axial_rms_m_s"], rel=1e-9)


def test_markdown_page_links_every_figure(smoke_report, tmp_path):
    results, _, _ = smoke_report
    made = squeal("report", results, "-o", tmp_path, "--format", "md", "--loudest", "1",
                  "--no-resimulate")
    assert made.returncode == 0, made.stderr
    linked = _linked(tmp_path / "report.md", r"!\[[^\]]*\]\(([^)]+)\)")
    assert linked == {p.name for p in tmp_path.glob("*.png")} and len(linked) >= 6


def test_maps_mark_the_points_with_fewer_contact_points(smoke_report, tmp_path, monkeypatch):
    """The smoke sweep's gauge 1445 mm has no flange-back contact: on its map those points
    carry the count "1" below the marker and the legend explains it; a map whose points
    all have two contact points has neither."""
    import dataclasses

    from squeal_cli.report import maps
    figures = []
    monkeypatch.setattr(maps, "save", lambda fig, path: figures.append(fig) or path)
    results = data.load_results(smoke_report[0])
    maps.frequency_maps(results, tmp_path)
    single = results.points["contact_points"].to_numpy() == 1
    assert 0 < single.sum() < len(single)

    def marks(fig):
        return sum(t.get_text() == "1" for ax in fig.axes for t in ax.texts)

    def labels(fig):
        return [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert marks(figures[0]) == single.sum()
    assert any(text.startswith("1: one contact point") for text in labels(figures[0]))
    both = dataclasses.replace(results, points=results.points[~single])
    maps.frequency_maps(both, tmp_path)
    assert marks(figures[1]) == 0
    assert not any(text.startswith("1: one contact point") for text in labels(figures[1]))


def test_agreement_classes():
    cea = pd.DataFrame({"point_id": ["a", "a", "b", "c", "d"], "rank": [0, 1, 0, 0, 0],
                        "freq_hz": [535.0, 1600.0, 535.0, 535.0, 900.0],
                        "real_per_s": [40.0, 5.0, 30.0, -3.0, 10.0], "damping_ratio": 0.0,
                        "label": "axial 2ND"})
    points = pd.DataFrame({"point_id": list("abcd"), "status": ["squeal", "stable", "squeal",
                                                                 "squeal"]})
    td = pd.DataFrame({"point_id": list("abcd"), "status": ["squeal", "stable", "squeal", "squeal"],
                       "freq_hz": [1601.0, np.nan, 2400.0, 530.0]})
    joined = data._joined(points, cea, td).set_index("point_id")["agreement"]
    assert joined.to_dict() == {"a": "other unstable mode", "b": "CEA unstable, TD stable",
                                "c": "CEA stable, TD squeal", "d": "not an unstable mode"}


def test_wilson_interval_matches_its_closed_form():
    z = 1.959963984540054
    for k, n in ((0, 10), (3, 24), (17, 20), (50, 50)):
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        got = montecarlo.probability(k, n)
        assert got.low == pytest.approx(max(0.0, centre - half), abs=1e-9)
        assert got.high == pytest.approx(min(1.0, centre + half), abs=1e-9)


def test_montecarlo_report_probability_and_sensitivity(tmp_path):
    results = tmp_path / "mc.h5"
    run = squeal("sweep", MONTECARLO, "-o", results, "-j", 2, "--quiet")
    assert run.returncode == 0, run.stderr
    made = squeal("report", results, "-o", tmp_path / "report", "--bands", "0,1000,2000,3000,5000")
    assert made.returncode == 0, made.stderr
    assert (tmp_path / "report" / "montecarlo.png").is_file()
    loaded = data.load_results(results)
    squeals = loaded.points["squeals"].astype(bool).to_numpy()
    k, n = int(squeals.sum()), len(squeals)
    assert 0 < k < n                      # the tiny sample has both outcomes
    text = (tmp_path / "report" / "index.html").read_text(encoding="utf-8")
    assert f"({k}/{n})" in text
    # the AUC equals the fraction of (squeal, stable) pairs ordered by the input (ties 1/2)
    for s in montecarlo.sensitivities(loaded):
        x = loaded.points[s.axis].to_numpy(float)
        a, b = x[squeals], x[~squeals]
        pairs = (a[:, None] > b[None, :]).sum() + 0.5 * (a[:, None] == b[None, :]).sum()
        assert s.auc == pytest.approx(pairs / (len(a) * len(b)), rel=1e-12)
    bands = montecarlo.band_probabilities(loaded, [0, 1000, 2000, 3000, 5000])
    assert sum(p.k for _, p, _ in bands) == k      # every squeal frequency is in one band
    growing = int(loaded.points["verdict"].eq(data.GROWING).sum())
    assert sum(g for _, _, g in bands) == growing   # and the growing ones counted apart


@pytest.mark.parametrize("args, expected", [
    (["missing.h5"], "results file does not exist"),
    (["{bogus}"], "cannot read it as a squeal results file"),
    (["{smoke}", "--point", "ffffffff"], "--point ffffffff: matches no point"),
    (["{smoke}", "--map-x", "track.gauge"], "--map-x track.gauge: not a swept numeric axis"),
    (["{smoke}", "--bands", "0,2000,1000"], "expected increasing band edges"),
])
def test_bad_input_gives_one_clear_message_and_exit_2(smoke_report, tmp_path, args, expected):
    results, _, _ = smoke_report
    bogus = tmp_path / "bogus.h5"
    bogus.write_text("not hdf5")
    args = [a.format(smoke=results, bogus=bogus) for a in args]
    made = squeal("report", *args, "-o", tmp_path / "out")
    assert made.returncode == 2
    assert expected in made.stderr and "Traceback" not in made.stderr
