"""``squeal contact --law exact|exact-transient`` and ``--compare`` as a user sees them."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from squeal_cli.cli import main

BASE = ["contact", "--a-mm", "4.1", "--b-mm", "3.2", "--load-kN", "25.9", "--friction",
        "constant", "--mu0", "0.45"]


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_exact_json_reports_adhesion_moment_iterations_and_writes_the_traction_plot(tmp_path):
    png = tmp_path / "traction.png"
    result = run(*BASE, "--law", "exact", "--eta", "0.003", "--grid", "16", "--json",
                 "--plot", png)
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert out["law"] == "exact" and out["grid"] == 16
    assert 0 < out["adhesion_fraction"] < 1
    assert out["F2_N"] < 0 and out["iterations"] > 0 and out["residual"] < 1e-6
    assert "M3_Nm" in out
    assert png.stat().st_size > 10_000


def test_exact_sweep_prints_the_adhesion_curve():
    result = run(*BASE, "--law", "exact", "--grid", "12", "--sweep-creepage", "eta",
                 "--sweep-max", "0.02", "--sweep-points", "5")
    assert result.exit_code == 0, result.output
    last = result.output.strip().splitlines()[-1].split()
    assert float(last[0]) == pytest.approx(0.02)
    assert float(last[2]) == pytest.approx(-0.45, abs=1e-3)


def test_compare_lists_every_law_with_its_error_against_exact():
    result = run(*BASE, "--eta", "0.004", "--compare", "--grid", "16", "--json")
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    laws = {r["law"]: r for r in out["laws"]}
    assert set(laws) == {"exact", "fastsim", "fastsim-transient", "polach"}
    assert laws["exact"]["error_over_muF3"] == 0
    assert laws["fastsim"]["error_over_muF3"] > 0.01
    steps = {r["law"]: r for r in out["step_response"]["laws"]}
    assert steps["fastsim-transient"]["first_step_N"] > steps["exact-transient"]["first_step_N"]


def test_step_history_gives_the_force_history_with_a_changing_load(tmp_path):
    csv = tmp_path / "steps.csv"
    rows = ["dt_s,xi,eta,spin_per_m,load_kN"] + ["5e-5,0,0.004,0,25.9"] * 3 \
        + ["5e-5,0,0.004,0,35"] * 2
    csv.write_text("\n".join(rows) + "\n")
    result = run(*BASE, "--law", "exact-transient", "--grid", "12", "--step-history", csv,
                 "--json")
    assert result.exit_code == 0, result.output
    history = json.loads(result.stdout)["history"]
    assert len(history) == 5
    assert history[-1]["t_s"] == pytest.approx(25e-5)
    forces = [h["F2_N"] for h in history]
    assert all(f < 0 for f in forces) and abs(forces[2]) > abs(forces[0])
    assert history[-1]["load_N"] == 35e3


@pytest.mark.parametrize("text, message", [
    ("dt_s,xi,eta\n1e-5,0,0.01\n", "missing column"),
    ("dt_s,xi,eta,spin_per_m\n1e-5,0,zero,0\n", ":2: expected numbers"),
    ("dt_s,xi,eta,spin_per_m\n-1e-5,0,0.01,0\n", "must be > 0"),
])
def test_bad_step_history_exits_2_naming_the_file_and_line(tmp_path, text, message):
    csv = tmp_path / "steps.csv"
    csv.write_text(text)
    result = run(*BASE, "--law", "exact-transient", "--step-history", csv)
    assert result.exit_code == 2
    assert message in result.output and "steps.csv" in result.output


def test_step_history_needs_the_transient_exact_law(tmp_path):
    csv = tmp_path / "steps.csv"
    csv.write_text("dt_s,xi,eta,spin_per_m\n1e-5,0,0.01,0\n")
    result = run(*BASE, "--law", "exact", "--step-history", csv)
    assert result.exit_code == 2 and "exact-transient" in result.output


def test_compare_with_harmonics_gives_each_law_s_dynamic_response():
    """--harmonic-hz adds the dynamic response of both transient laws (creepage and load
    inputs) to --compare; in full sliding at constant friction the load response is
    Coulomb's, F2 per unit relative load (within 1 %), for both."""
    result = run(*BASE, "--eta", "0.2", "--grid", "12", "--compare", "--harmonic-hz", "1600",
                 "--json")
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    rows = {r["input"]: r for r in out["dynamic_response"]}
    assert set(rows) == {"eta", "load"} and rows["load"]["frequency_Hz"] == 1600
    f2 = next(r["F2_N"] for r in out["laws"] if r["law"] == "exact")
    for law in ("fastsim_transient", "exact_transient"):
        assert rows["load"][law][0] == pytest.approx(f2, rel=0.01)
    assert abs(rows["load"]["amplitude_error"]) < 0.01


@pytest.mark.parametrize("args, message", [
    (("--compare", "--harmonic-hz", "535,-3"), "frequencies must be > 0 Hz"),
    (("--compare", "--harmonic-hz", "fast"), "separated by commas"),
    (("--harmonic-hz", "535"), "--harmonic-hz needs --compare"),
])
def test_bad_harmonic_frequencies_exit_2(args, message):
    result = run(*BASE, "--eta", "0.01", *args)
    assert result.exit_code == 2 and message in result.output
