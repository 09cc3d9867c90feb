"""Limit-cycle verdicts on closed-form signals: what counts as growth."""

from __future__ import annotations

import numpy as np
import pytest

from squeal_cli.analysis.limitcycle import analyse
from squeal_cli.analysis.timedomain import Trace


def _trace(axial: np.ndarray, t: np.ndarray) -> Trace:
    v = np.column_stack([np.zeros_like(t), axial, np.zeros_like(t)])
    zeros = np.zeros((len(t), 1))
    return Trace(t, v, v * 0, zeros, np.zeros((len(t), 1, 2)), zeros, np.zeros((len(t), 1, 3)),
                 v[:, None, :], v[:, None, :] * 0, 0, len(t), float(t[1] - t[0]), 0.0)


T = np.arange(1, 10001) * 5e-5                 # 0.5 s


def test_a_steady_forced_tone_after_a_decaying_perturbation_is_not_squeal():
    """Transient FASTSIM's lattice ripple drives a steady tone of a few um/s at V0/spacing
    (4150 Hz on case b's flange back); with the perturbation's response decaying, the
    record neither decays nor grows (here it creeps up by 10 % in 0.5 s): not squeal."""
    for phase in np.linspace(0.0, 2 * np.pi, 7):
        axial = (4e-5 * np.exp(-30 * T) * np.sin(2 * np.pi * 155 * T)
                 + 3e-6 * (1 + 0.2 * T) * np.sin(2 * np.pi * 4146 * T + phase))
        result = analyse(_trace(axial, T), 2.78, 0.001)
        assert result.status == "stable", phase
        assert result.reason == "no growth: the vibration stays below its level after the perturbation"
        assert result.freq_hz == pytest.approx(4146, rel=1e-3)


@pytest.mark.parametrize("rate, status", [(0.5, "stable"), (1.0, "squeal"), (2.5, "squeal")])
def test_growth_counts_from_fifty_percent_over_the_record(rate, status):
    """A level 1.5 times that after the perturbation (ln 1.5 / 0.5 s = 0.8 1/s) is the
    slowest growth a 0.5 s record resolves."""
    result = analyse(_trace(1e-4 * np.exp(rate * T) * np.sin(2 * np.pi * 800 * T), T), 2.78, 0.001)
    assert result.status == status


def test_envelope_is_scipy_hilberts():
    """The envelope's analytic signal is scipy.signal.hilbert's, odd and even lengths."""
    from scipy.fft import next_fast_len
    from scipy.signal import hilbert

    from squeal_cli.analysis.limitcycle import _envelope
    rng = np.random.default_rng(3)
    for n in (999, 1000, 4097):
        t = np.arange(n) * 5e-6
        signal = np.exp(40.0 * t) * np.sin(2 * np.pi * 1500.0 * t) + 0.1 * rng.standard_normal(n)
        reference = np.abs(hilbert(signal, N=next_fast_len(2 * n))[:n])
        assert np.allclose(_envelope(signal), reference, rtol=1e-12, atol=1e-12 * reference.max())
