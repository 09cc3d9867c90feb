"""The CEA with the transient patch's frequency response (analysis/cea_dynamic.py, issue 16)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.signal import butter, hilbert, sosfiltfilt

from squeal_cli.analysis.cea import complex_eigenvalue_analysis
from squeal_cli.analysis.cea_dynamic import transient_eigenvalues, transient_linearisation
from squeal_cli.analysis.model import build_point_model
from squeal_cli.cli import main
from squeal_cli.config import load_case
from squeal_cli.contact.tangential import ContactPatch, FastsimGrid, creep_forces
from squeal_cli.plan import build_plan
from tests.conftest import CASES

NEAR_SATURATION = {"contact.I.creepage_lat": (0.005, "0.005"),
                   "creep_force.exact_grid": (16, "16")}


def _model(case, index, sets=None):
    plan = build_plan(load_case(CASES / case, sets or {}))
    point = plan.points[index]
    return point, build_point_model(plan.loaded, point.case)


def test_at_low_frequency_the_transient_response_is_the_steady_slope():
    """The quasi-static limit: transient FASTSIM's response at 5 Hz (the patch rolls its
    length in 3 ms, 70 times per period) is FASTSIM's steady slope on the same 25 x 25
    grid by central differences (within 2 %), in phase (the imaginary part under 2 % of the
    real), for the lateral creepage and the load."""
    _, model = _model("paper_case_a.yaml", 16)
    c = model.contacts[0]
    lin = transient_linearisation(model, c, 5.0, "fastsim-transient", 2e-5)
    grid = FastsimGrid(25, 25)

    def f2(load, eta):
        s = (load / c.normal_load) ** (1 / 3)
        patch = ContactPatch(c.at_load.a * s, c.at_load.b * s, load, model.G, model.nu)
        return creep_forces("fastsim", patch, c.xi, eta, c.phi, model.friction, model.V0,
                            grid).F2
    h = 1e-3 * c.eta
    beta22 = (f2(c.normal_load, c.eta + h) - f2(c.normal_load, c.eta - h)) / (2 * h) / model.V0
    dF = 1e-3 * c.normal_load
    alpha2 = (f2(c.normal_load + dF, c.eta) - f2(c.normal_load - dF, c.eta)) / (2 * dF)
    for got, want in ((lin.beta[1, 1], beta22), (lin.alpha[1], alpha2)):
        assert got.real == pytest.approx(want, rel=0.02)
        assert abs(got.imag) < 0.02 * abs(got.real)


def test_deep_in_sliding_the_transient_patch_changes_nothing():
    """The paper's regime (case b point 100, two contacts, 12^2): the transient patch's
    response at 1.6 kHz is its steady slope (docs/dynamics.md, the error map), so the
    least stable eigenvalue moves by under 1 % in growth and 0.05 % in frequency."""
    _, model = _model("paper_case_b.yaml", 100)
    steady = complex_eigenvalue_analysis(model, "exact", exact_grid=12)
    [t] = transient_eigenvalues(model, steady, "exact-transient", 5e-6, modes=1, exact_grid=12)
    assert t.converged
    assert t.growth_rate == pytest.approx(steady.eigenvalues[0].growth_rate, rel=0.01)
    assert t.freq_hz == pytest.approx(steady.eigenvalues[0].freq_hz, rel=5e-4)


def test_near_saturation_the_transient_patch_destabilises_modes_the_steady_cea_calls_stable():
    """Case a point 10 at lateral creepage 0.005 (exact theory, 16^2): the steady CEA has
    one unstable mode (2-ND, 535 Hz, 9.1 1/s) and the 5-ND (3.9 kHz) stable; with the
    exact transient patch's response at each mode's frequency the 2-ND grows 2.5 times
    faster and the 5-ND is unstable (the time domain agrees: test below)."""
    _, model = _model("paper_case_a.yaml", 10, NEAR_SATURATION)
    steady = complex_eigenvalue_analysis(model, "exact", exact_grid=16)
    by_freq = {round(e.freq_hz, -2): e for e in steady.eigenvalues[:3]}
    assert by_freq[500.0].growth_rate > 0 > by_freq[3900.0].growth_rate
    t = {round(x.freq_hz, -2): x for x in transient_eigenvalues(
        model, steady, "exact-transient", 5e-6, modes=2, exact_grid=16)}
    assert all(x.converged for x in t.values())
    assert t[500.0].growth_rate > 2 * by_freq[500.0].growth_rate
    assert t[3900.0].growth_rate > 10.0


@pytest.mark.slow
def test_the_time_domain_grows_at_the_transient_cea_s_rates_near_saturation():
    """The independent check: exact-transient in the time domain (16^2, 0.25 s) at the
    point above grows at 535 Hz (0.01-0.04 s, before its amplitude saturates) and at
    3.9 kHz (0.08-0.24 s) within 15 % of the transient-patch CEA's rates (measured 21.4
    against 23.2 and 17.6 against 19.4 1/s), where the steady CEA gives 9.1 and -0.8 1/s."""
    import squeal_cli.analysis.timedomain as td
    sets = {**NEAR_SATURATION, "creep_force.law": ("exact-transient", "exact-transient"),
            "analysis.time_domain.stop": ("full", "full")}
    point, model = _model("paper_case_a.yaml", 10, sets)
    steady = complex_eigenvalue_analysis(model, "exact", exact_grid=16)
    rates = {round(x.freq_hz, -2): x.growth_rate for x in transient_eigenvalues(
        model, steady, "exact-transient", 5e-6, modes=2, exact_grid=16)}
    trace = td.simulate(model, point.case, duration=0.25)
    t = trace.time
    fs = 1.0 / (t[1] - t[0])
    for f0, window, signal in ((536.0, (0.01, 0.04), trace.axial),
                               (3897.0, (0.08, 0.24), trace.radial)):
        sos = butter(4, [0.93 * f0, 1.07 * f0], btype="band", fs=fs, output="sos")
        envelope = np.abs(hilbert(sosfiltfilt(sos, signal)))
        m = (t > window[0]) & (t < window[1])
        growth = np.polyfit(t[m], np.log(envelope[m]), 1)[0]
        assert growth == pytest.approx(rates[round(f0, -2)], rel=0.15)


def test_the_fastsim_transient_patch_grows_the_3_9_khz_mode_as_its_time_domain_does():
    """Transient FASTSIM's response is read from a record of at least 10 ms
    (``contact.compare.MIN_RECORD_S``): its lattice's shift (8.3 kHz here) mixes a 3.9 kHz
    input to 4.4 kHz, which three periods of 3.9 kHz could not separate (the transient CEA
    then called the 5-ND mode stable, -2.7 1/s). Case a point 10 at lateral creepage
    0.005, the lattice 25 x 75 (the time domain's rate falls as the lattice is refined,
    14.1, 13.1, 11.7 and 11.0 1/s on 20, 25, 40 and 75 elements: the lattice's time
    variation, which a harmonic fit does not see): the transient-patch CEA's 3.9 kHz growth
    rate within 10 % of the time domain's (measured 10.5 against 11.0 1/s; 3 periods
    without the 10 ms: 6.8 1/s)."""
    import squeal_cli.analysis.timedomain as td
    sets = {**NEAR_SATURATION, "creep_force.n_elements": (75, "75"),
            "creep_force.law": ("fastsim-transient", "fastsim-transient"),
            "analysis.time_domain.stop": ("full", "full")}
    point, model = _model("paper_case_a.yaml", 10, sets)
    steady = complex_eigenvalue_analysis(model, "exact", exact_grid=16)
    [rate] = [x.growth_rate for x in transient_eigenvalues(
        model, steady, "fastsim-transient", 5e-6, modes=2, n_elements=75)
        if round(x.freq_hz, -2) == 3900.0]
    trace = td.simulate(model, point.case, duration=0.4)
    t = trace.time
    sos = butter(4, [0.93 * 3900.0, 1.07 * 3900.0], btype="band", fs=1.0 / (t[1] - t[0]),
                 output="sos")
    envelope = np.abs(hilbert(sosfiltfilt(sos, trace.radial)))
    m = (t > 0.15) & (t < 0.35)
    growth = np.polyfit(t[m], np.log(envelope[m]), 1)[0]
    assert rate == pytest.approx(growth, rel=0.10)


def test_cli_prints_the_transient_patch_eigenvalues_and_needs_one_point():
    runner = CliRunner()
    args = ["cea", str(CASES / "paper_case_a.yaml"), "--set", "contact.I.creepage_lat=0.005",
            "--set", "creep_force.linearisation=exact", "--set", "creep_force.exact_grid=12",
            "--transient-patch", "fastsim-transient"]
    result = runner.invoke(main, args + ["--point", "10", "-n", "1"])
    assert result.exit_code == 0, result.output
    assert "with the transient patch (fastsim-transient" in result.output
    line = result.output.strip().splitlines()[-1].split()
    assert math.isclose(float(line[0]), 535, rel_tol=0.01) and float(line[3]) > 0
    result = runner.invoke(main, args)
    assert result.exit_code == 2 and "--transient-patch" in result.output
