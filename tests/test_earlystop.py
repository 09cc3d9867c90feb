"""The early stop of a time-domain run (analysis.time_domain.stop: settled): the kernel's
rule against its NumPy twin, and settled against full runs of the paper's cases."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from squeal_cli.analysis.cea import complex_eigenvalue_analysis
from squeal_cli.analysis.limitcycle import analyse
from squeal_cli.analysis.model import build_point_model
from squeal_cli.analysis.timedomain import _stop_rule, simulate
from squeal_cli.config import load_case
from squeal_cli.kernels import layout
from squeal_cli.kernels.earlystop import (DECAYED, NO_GROWTH, RUNNING, SETTLED, new_watch,
                                         watch)
from squeal_cli.plan import build_plan
from tests.conftest import CASES
from tests.reference.earlystop_numpy import stop_index

PERTURBATION_END = 1e-3
DT = 5e-5                                   # the decimated trace: 10 steps of 5e-6 s


def _twin_settings(stop):
    """The packed stop rule as the NumPy twin's dict."""
    names = {"tolerance": layout.STOP_TOLERANCE, "spread": layout.STOP_SPREAD,
             "window_s": layout.STOP_WINDOW, "window_periods": layout.STOP_WINDOW_PERIODS,
             "span_fraction": layout.STOP_SPAN_FRACTION, "span_periods": layout.STOP_SPAN_PERIODS,
             "span_min_s": layout.STOP_SPAN_MIN, "early_start_s": layout.STOP_EARLY_START,
             "early_end_s": layout.STOP_EARLY_END, "grown": layout.STOP_GROWN,
             "decayed": layout.STOP_DECAYED, "decay_windows": layout.STOP_DECAY_WINDOWS,
             "decay_allowed": layout.STOP_DECAY_ALLOWED, "block_s": layout.STOP_BLOCK,
             "secondary_growth": layout.STOP_SECONDARY_GROWTH, "end_s": layout.STOP_END,
             "drift_db": layout.STOP_DRIFT_DB, "secondary_db": layout.STOP_SECONDARY_DB}
    settings = {k: float(stop[v]) for k, v in names.items()}
    n = int(stop[layout.STOP_N_FREQUENCIES])
    settings["frequencies"] = list(stop[layout.STOP_FREQUENCIES:layout.STOP_FREQUENCIES + n])
    return settings


def _settings(unstable=()):
    """The stop rule of a default case as a packed array and as the twin's dict; unstable:
    the CEA's unstable eigenvalues as (frequency [Hz], growth rate [1/s])."""
    case = build_plan(load_case(CASES / "paper_case_a.yaml")).points[0].case
    cea = SimpleNamespace(unstable=tuple(SimpleNamespace(freq_hz=f, growth_rate=g)
                                         for f, g in unstable))
    stop = _stop_rule(case.analysis.time_domain, PERTURBATION_END, cea)
    return stop, _twin_settings(stop)


def _kernel_stop(t, axial, radial, stop):
    """Feed the kernel's rule sample by sample: (verdict, index of the sample that ended
    the run, or the last)."""
    state, windows, blocks = new_watch()
    for i in range(len(t)):
        verdict = watch(t[i], axial[i], radial[i], stop, state, windows, blocks)
        if verdict != RUNNING:
            return verdict, i
    return RUNNING, len(t) - 1


def _signal(envelope, freq=800.0, duration=0.5, noise=0.0, seed=1):
    t = np.arange(1, int(duration / DT) + 1) * DT
    env = envelope(t)
    rng = np.random.default_rng(seed)
    axial = env * np.sin(2 * np.pi * freq * t) + noise * rng.standard_normal(len(t))
    radial = 0.3 * env * np.sin(2 * np.pi * freq * t + 0.7) + 0.05 * env * np.sin(
        2 * np.pi * 2 * freq * t)
    return t, axial, radial


SIGNALS = {   # name: (envelope, what the rule says, about when [s])
    "settles at 0.05 s": (lambda t: 1e-3 * np.minimum(np.exp(150 * t), np.exp(150 * 0.05)),
                          SETTLED, 0.1),
    "decays": (lambda t: 1e-3 * np.exp(-60 * t), DECAYED, 0.1),
    "grows to the end": (lambda t: 1e-3 * np.exp(4 * t), RUNNING, 0.5),
    # grows to a level that beats by +-1.6 dB at 7 Hz: no settled limit cycle
    "beats": (lambda t: 1e-2 * (1 + 0.2 * np.sin(2 * np.pi * 7 * t))
              * np.minimum(np.exp(150 * (t - 0.03)), 1.0), RUNNING, 0.5),
    # the perturbation's response dies out above a floor at 0.7 of the level after it
    # (about 0.8e-3), which the decay rule (half that level) never sees
    "decays to a floor": (lambda t: 1e-3 * (0.7 + 0.3 * np.exp(-100 * t)), NO_GROWTH, 0.1),
    # the same floor rising at 4 dB/s from 0.05 s: below the level after the perturbation
    # until 0.34 s, but at that rate above it by the end of the record
    "rises from a floor": (lambda t: 1e-3 * (0.3 * np.exp(-100 * t) + 0.7 * 10 ** (
        4 * np.maximum(t - 0.05, 0.0) / 20)), RUNNING, 0.5),
}
RULES = {SETTLED: "settled", DECAYED: "decayed", NO_GROWTH: "no growth", RUNNING: "end"}


@pytest.mark.parametrize("name", SIGNALS)
def test_the_kernels_rule_is_its_numpy_twin_on_closed_form_signals(name):
    envelope, verdict, when = SIGNALS[name]
    t, axial, radial = _signal(envelope)
    stop, settings = _settings()
    got, at = _kernel_stop(t, axial, radial, stop)
    rule, index = stop_index(t, axial, radial, settings)
    assert got == verdict
    assert RULES[got] == rule
    assert at == index
    assert t[at] == pytest.approx(when, abs=0.03)


def test_a_decay_does_not_end_the_run_where_the_cea_found_an_unstable_eigenvalue():
    t, axial, radial = _signal(SIGNALS["decays"][0])
    stop, _ = _settings(unstable=[(2600.0, 5.0)])
    assert _kernel_stop(t, axial, radial, stop)[0] == RUNNING


def test_a_limit_cycle_is_not_settled_while_another_unstable_mode_grows_under_it():
    """A tone that settles at 0.05 s, with a second one at another unstable CEA frequency
    growing underneath at 20 1/s (from 60 dB below, up to a third): settled only once that
    one has stopped growing; without it, the same CEA frequency changes nothing."""
    t, axial, radial = _signal(SIGNALS["settles at 0.05 s"][0])
    second = 1e-3 * np.exp(150 * 0.05) * np.minimum(1e-3 * np.exp(20 * t), 0.3)
    stop, _ = _settings([(800.0, 150.0), (2650.0, 20.0)])
    _assert_stops(t, axial + second * np.sin(2 * np.pi * 2650.0 * t),
                  radial + 0.5 * second * np.sin(2 * np.pi * 2650.0 * t + 1.0), stop, (0.4, 0.5))
    _assert_stops(t, axial, radial, stop, (0.08, 0.13))


def _assert_stops(t, axial, radial, stop, when):
    """The kernel's rule ends the run within ``when`` [s] (or runs to the end), at the
    sample and by the rule its NumPy twin says."""
    got, at = _kernel_stop(t, axial, radial, stop)
    assert stop_index(t, axial, radial, _twin_settings(stop)) == (RULES[got], at)
    assert when[0] <= t[at] <= when[1]


def _without(stop, column):
    """The packed rule with one of its checks switched off (its limit infinite)."""
    stop = stop.copy()
    stop[column] = np.inf
    return stop


def test_a_limit_cycle_whose_level_drifts_is_not_settled_until_the_drift_cannot_matter():
    """A tone that reaches its level at 0.05 s and then rises by 1 dB/s: over half the
    run its halves differ by less than the 0.1 dB tolerance until about 0.4 s (by more
    after it), but before then that drift, extrapolated to the end of the record (0.5 s),
    would change the level by more than 0.1 dB, so the run goes on to the end; with the
    extrapolation switched off the same signal settles by 0.15 s. The NumPy twin agrees
    in both cases."""
    t, axial, radial = _signal(lambda t: 1e-3 * np.exp(150 * np.minimum(t, 0.05))
                               * 10 ** (np.maximum(t - 0.05, 0.0) / 20))
    stop, _ = _settings([(800.0, 150.0)])
    _assert_stops(t, axial, radial, stop, (0.5, 0.5))
    _assert_stops(t, axial, radial, _without(stop, layout.STOP_DRIFT_DB), (0.08, 0.15))


def test_a_limit_cycle_is_not_settled_while_a_slow_mode_under_it_would_still_change_it():
    """Under a tone that settles at 0.05 s, another unstable CEA frequency 20 dB below it
    grows at 3 1/s: over half the steady span it grows by well under the 2 dB that the
    growth test allows, but grown on to the end of the record (0.5 s) it would raise the
    level by more than 0.1 dB, so the run goes on to the end (the same in the twin); with
    that extrapolation switched off it settles by 0.15 s."""
    t, axial, radial = _signal(SIGNALS["settles at 0.05 s"][0])
    second = 0.1 * 1e-3 * np.exp(150 * 0.05) * np.exp(3 * t)
    axial = axial + second * np.sin(2 * np.pi * 2650.0 * t)
    radial = radial + 0.3 * second * np.sin(2 * np.pi * 2650.0 * t + 1.0)
    stop, _ = _settings([(800.0, 150.0), (2650.0, 3.0)])
    _assert_stops(t, axial, radial, stop, (0.5, 0.5))
    _assert_stops(t, axial, radial, _without(stop, layout.STOP_SECONDARY_DB), (0.08, 0.15))


def _point(case_file, index, stop, sets=None):
    sets = {k: (v, str(v)) for k, v in (sets or {}).items()}
    plan = build_plan(load_case(CASES / case_file,
                                {**sets, "analysis.time_domain.stop": (stop, stop)}))
    p = plan.points[index]
    return p, build_point_model(plan.loaded, p.case)


# Points of the paper's cases (default wheel damped by its materials, transient FASTSIM,
# 0.5 s) of each kind, as the full run classifies them: (case file, point, rule that ends
# the settled run, its time window [s]). Case b point 108 settles at 0.35 s when the rule
# is given no CEA frequencies: another unstable mode grows under its 2.6 kHz limit cycle; case
# c point 34 is barely stable (least stable CEA eigenvalue -0.8 1/s); with thrice the
# wheel's loss factors case c point 12 decays within 40 ms to a floor of 11-12 dB re 1e-6
# m/s (the forced response to transient FASTSIM's lattice ripple), in the radial component
# 0.6 of its level after the perturbation, which the decay rule (both below half) never
# sees.
KINDS = {
    "settles early": ("paper_case_b.yaml", 100, "limit cycle", (0.1, 0.25)),
    "settles late": ("paper_case_a.yaml", 10, "limit cycle", (0.28, 0.45)),
    "another mode grows under the limit cycle": ("paper_case_b.yaml", 108, "end", (0.5, 0.5)),
    "decays": ("paper_case_b.yaml", 13, "decay", (0.04, 0.1)),
    "decays, barely stable": ("paper_case_c.yaml", 34, "decay", (0.04, 0.1)),
    "grows to the end": ("paper_case_a.yaml", 3, "end", (0.5, 0.5)),
    "settles on a floor": ("paper_case_c.yaml", 12, "no growth", (0.1, 0.3),
                           {"wheel.loss_factor_scale": 3}),
}


@pytest.mark.parametrize("kind", KINDS)
def test_the_settled_run_gives_the_answer_of_the_full_run(kind):
    """The same verdict; where the full run ends on a limit cycle, its frequency within
    0.1 % and its levels within 0.2 dB; the run ends where the NumPy twin of the rule,
    given the full run's trace, says."""
    case_file, index, rule, when, *sets = KINDS[kind]
    p, model = _point(case_file, index, "full", *sets)
    full = simulate(model, p.case)
    settled_point, settled_model = _point(case_file, index, "settled", *sets)
    cea = complex_eigenvalue_analysis(settled_model, settled_point.case.creep_force.law)
    settled = simulate(settled_model, settled_point.case, cea=cea)
    assert full.stop_rule == "end" and settled.stop_rule == rule
    assert when[0] - 1e-9 <= settled.steps * settled.dt <= when[1] + 1e-9
    end = PERTURBATION_END
    a, b = analyse(full, model.V0, end), analyse(settled, model.V0, end)
    assert a.status == b.status
    if a.reason == "limit cycle":
        assert b.reason == "limit cycle"
        assert b.freq_hz == pytest.approx(a.freq_hz, rel=1e-3)
        assert abs(b.axial_db - a.axial_db) < 0.2 and abs(b.radial_db - a.radial_db) < 0.2
    stop = _stop_rule(settled_point.case.analysis.time_domain, end, cea)
    twin, last = stop_index(full.time, full.axial, full.radial, _twin_settings(stop))
    assert {"settled": "limit cycle", "decayed": "decay", "no growth": "no growth",
            "end": "end"}[twin] == rule
    assert last == len(settled.time) - 1
    np.testing.assert_array_equal(settled.axial, full.axial[:last + 1])
