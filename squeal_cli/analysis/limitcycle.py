"""What a time trace says: stable, squeal or diverged; frequency, level, growth.

* status: ``diverged`` when the integrator stopped (NaN, runaway, permanent loss of
  contact); ``stable`` when the wheel vibration after the perturbation has not grown: the
  RMS of the last tenth of the record below 1.5 times the RMS just after the
  perturbation, the squeal component's envelope never later ten times its largest value
  just after the perturbation (nor 1.5 times with a growth rate that makes ten times over
  the record: so that a short record, or a vibration that grows until the contact is
  lost, is not called stable), and its envelope over the second half falls or grows by
  less than 50 %
  (growth slower than about ln 1.5 per record, 0.8 1/s in 0.5 s, is not resolved, and a
  steady forced response, e.g. to transient FASTSIM's lattice ripple at V0 / spacing, is
  not squeal); ``squeal`` otherwise. A
  squeal is a "limit cycle" only when the last quarter is steady (window RMS within 20 %)
  and the late envelope trend is below a tenth of the growth rate; otherwise "growing".
* frequency: Hann-windowed FFT of the last quarter of the record, zero-padded to 8 times
  its length, with parabolic interpolation of the log-magnitude peak, on the wheel
  component with the larger RMS.
* levels: RMS and peak of the axial (y) and radial (-z) wheel velocity at contact point I
  over the last quarter, in m/s, divided by V0, and in dB re 1e-6 m/s (the paper's
  Figs. 9 and 20).
* growth rate: a straight line through the log of the Hilbert envelope of the squeal
  component (the signal band-passed to +-15 % around the dominant frequency, so that other
  modes do not bias it) in the later half of the linear phase (between its lowest point
  after the perturbation and 30 % of its largest value) [1/s]; for a stable point, the
  decay rate. Hilbert envelopes and band-passes are zero-padded against wrap-around.
* time to the limit cycle: when the envelope first reaches 90 % of its final level (only
  for a limit cycle).
* harmonics: the levels at 2 f and 3 f relative to f [dB].

A record that the early stop ended (``analysis.time_domain.stop: settled``) is analysed in
the same way: a settled limit cycle ends the run only once both components have been
steady over its last half (the half whose trend tells a limit cycle from growth here)
with no drift or other growing mode that would change them by the end of the record, a
decay once both have stayed below half their level after the perturbation, no growth
once both have settled on a floor not above that level.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.fft
from scipy.fft import next_fast_len

from squeal_cli.analysis.timedomain import EARLY_WINDOW_S, GROWN, REASONS, Trace

REFERENCE_VELOCITY = 1e-6      # [m/s], dB reference (paper Figs. 9, 20)
# a point's verdict as reports state it: its status, squeal split by its reason
LIMIT_CYCLE = "squeal: limit cycle"
GROWING = "squeal: growing"
GREW = 10.0                    # a rise after the perturbation no stable point shows (20 dB)
ZERO_PADDING = 8               # the FFT of the frequency estimate on 8 times the samples


@dataclass(frozen=True)
class LimitCycle:
    status: str                 # stable / squeal / diverged
    reason: str
    freq_hz: float
    growth_rate_per_s: float
    axial_rms_m_s: float
    radial_rms_m_s: float
    axial_peak_m_s: float
    radial_peak_m_s: float
    axial_db: float
    radial_db: float
    axial_over_V0: float
    radial_over_V0: float
    time_to_limit_cycle_s: float | None
    harmonics_db: tuple = field(default=())

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def verdict(status: str, reason: str) -> str:
    """A point's verdict from its status and reason: stable, diverged or failed as they
    are, squeal as LIMIT_CYCLE (reason "limit cycle") or GROWING."""
    if status != "squeal":
        return status
    return LIMIT_CYCLE if reason == "limit cycle" else GROWING


def _db(value: float) -> float:
    return float(20 * np.log10(max(value, 1e-30) / REFERENCE_VELOCITY))


def dominant_frequency(time: np.ndarray, signal: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """(peak frequency [Hz], frequencies, magnitude) of a Hann-windowed FFT, zero-padded
    to ZERO_PADDING times the length: the parabola through the log-magnitude peak then
    errs by < 5e-5 of the frequency on 20 ms of a tone (1.5e-3 without the padding)."""
    if len(signal) < 8:
        return float("nan"), np.zeros(1), np.zeros(1)
    dt = float(np.median(np.diff(time)))
    x = (signal - signal.mean()) * np.hanning(len(signal))
    m = next_fast_len(ZERO_PADDING * len(x))
    spectrum = np.abs(np.fft.rfft(x, m))
    freq = np.fft.rfftfreq(m, dt)
    k = int(np.argmax(spectrum[1:])) + 1
    if 1 <= k < len(spectrum) - 1 and np.all(spectrum[k - 1:k + 2] > 0):
        a, b, c = np.log(spectrum[k - 1:k + 2])
        shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
    else:
        shift = 0.0
    return float((k + shift) * (freq[1] - freq[0])), freq, spectrum


def analyse(trace: Trace, V0: float, perturbation_end: float) -> LimitCycle:
    """The limit-cycle figures of a trace (see the module docstring)."""
    t = trace.time
    axial, radial = trace.axial, trace.radial
    quarter = t >= t[0] + 0.75 * (t[-1] - t[0])
    rms_a = float(np.sqrt(np.mean(axial[quarter] ** 2)))
    rms_r = float(np.sqrt(np.mean(radial[quarter] ** 2)))
    main = axial if rms_a >= rms_r else radial
    freq, spec_f, spec = dominant_frequency(t[quarter], main[quarter])
    harmonics = []
    for order in (2, 3):
        level = np.interp(order * freq, spec_f, spec) if order * freq < spec_f[-1] else 0.0
        base = np.interp(freq, spec_f, spec)
        harmonics.append(float(20 * np.log10(max(level, 1e-30) / max(base, 1e-30))))
    envelope = _envelope(_band(t, main - main.mean(), freq, 0.15))
    after = t >= perturbation_end + EARLY_WINDOW_S[0]
    early = after & (t < perturbation_end + EARLY_WINDOW_S[1])
    last = t >= t[0] + 0.9 * (t[-1] - t[0])
    early_rms = float(np.sqrt(np.mean(main[early] ** 2))) if np.any(early) else 0.0
    last_rms = float(np.sqrt(np.mean(main[last] ** 2)))
    final = float(np.median(envelope[quarter]))
    growth = _envelope_rate(t, envelope, after, float(np.max(envelope[after])) if np.any(after) else 0.0)
    late = _late_trend(t, main)
    if trace.status_code != 0:
        status, reason = "diverged", REASONS.get(trace.status_code, "integration stopped")
    elif (last_rms < GROWN * early_rms and late < np.log(GROWN) / (0.5 * (t[-1] - t[0]))
          and not _rose(t, envelope, early, growth)):
        status = "stable"
        reason = ("the vibration after the perturbation decays" if late < 0 else
                  "no growth: the vibration stays below its level after the perturbation")
    else:
        status = "squeal"
        windows = np.array_split(main[quarter], 4)
        levels = [np.sqrt(np.mean(w ** 2)) for w in windows]
        settled = (max(levels) < 1.2 * min(levels) and np.isfinite(growth) and growth > 0
                   and abs(late) < 0.1 * growth)
        reason = ("limit cycle" if settled else
                  "growing: the limit cycle is not reached by the end of the run")
    time_to = None
    if status == "squeal" and reason == "limit cycle":
        hit = np.nonzero(after & (envelope >= 0.9 * final))[0]
        time_to = float(t[hit[0]]) if hit.size else None
    return LimitCycle(status, reason, freq, growth, rms_a, rms_r, float(np.abs(axial[quarter]).max()),
                      float(np.abs(radial[quarter]).max()), _db(rms_a), _db(rms_r), rms_a / V0,
                      rms_r / V0, time_to, tuple(harmonics))


def _rose(t: np.ndarray, envelope: np.ndarray, early: np.ndarray, growth: float) -> bool:
    """Whether the squeal component grew strongly after the perturbation although the
    record ends below GROWN times its early level: its envelope rises later to GREW times
    its largest value in the ``early`` window, or above GROWN times with a linear-phase
    growth rate that makes GREW over the record. Otherwise a short record, or a vibration
    that grows until the contact is lost, compares the end with a reference taken while
    the vibration already grows, and is called stable. (A forced tone that settles, e.g.
    transient FASTSIM's lattice ripple building up to its level, rises by a factor of 2-3
    with no growth rate: still stable.)"""
    if not np.any(early):
        return False
    later = t > t[early][-1]
    if not np.any(later):
        return False
    ratio = float(np.max(envelope[later]) / max(np.max(envelope[early]), 1e-300))
    span = float(t[-1] - t[early][0])
    return ratio > GREW or (np.isfinite(growth) and growth * span > np.log(GREW) and ratio > GROWN)


def _envelope(signal: np.ndarray) -> np.ndarray:
    """Hilbert envelope (the modulus of the analytic signal), zero-padded against
    wrap-around. The analytic signal is formed from the FFT as ``scipy.signal.hilbert``
    forms it (positive frequencies doubled, negative ones dropped); not calling that
    function keeps scipy.signal, a third of a second to import, out of every sweep worker."""
    n = len(signal)
    m = next_fast_len(2 * n)
    weight = np.zeros(m)
    weight[0] = 1.0
    weight[1:(m + 1) // 2] = 2.0
    if m % 2 == 0:
        weight[m // 2] = 1.0
    return np.abs(scipy.fft.ifft(scipy.fft.fft(signal, m) * weight)[:n])


def _late_trend(t: np.ndarray, signal: np.ndarray) -> float:
    """Slope of the log of the broadband envelope over the second half of the record."""
    envelope = _envelope(signal - signal.mean())
    late = (t >= t[0] + 0.5 * (t[-1] - t[0])) & (envelope > 0)
    if np.count_nonzero(late) < 10:
        return 0.0
    return float(np.polyfit(t[late], np.log(envelope[late]), 1)[0])


def _band(t: np.ndarray, signal: np.ndarray, freq: float, width: float) -> np.ndarray:
    """Zero-phase band-pass by FFT mask: keep |f - freq| <= width * freq (zero-padded to
    twice the length against wrap-around)."""
    n = len(signal)
    m = next_fast_len(2 * n)
    spectrum = np.fft.rfft(signal, m)
    f = np.fft.rfftfreq(m, float(np.median(np.diff(t))))
    if np.isfinite(freq):
        spectrum[np.abs(f - freq) > width * freq] = 0.0
    return np.fft.irfft(spectrum, m)[:n]


def _envelope_rate(t, envelope, after, final) -> float:
    """Slope of log(envelope) in the linear phase: the later half of the span from the
    envelope's lowest point after the perturbation to 30 % of ``final``, its largest value
    (by then the free responses that the perturbation started, e.g. of the stable twin of
    a mode pair, have faded)."""
    idx = np.nonzero(after)[0]
    if idx.size < 10:
        return float("nan")
    stop = idx[-1]
    growing = envelope[idx[-1]] > envelope[idx[0]]
    above = np.nonzero(envelope[idx] >= 0.3 * final)[0]
    if growing and above.size and above[0] > 10:
        stop = idx[above[0]]
    first = idx[0]
    if growing:                        # the later half: other free responses have faded
        low = idx[0] + int(np.argmin(envelope[idx[0]:stop + 1]))
        first = (low + stop) // 2
        if stop - first < 10:
            first = idx[0]
    sel = np.arange(first, stop + 1)
    # where the envelope is well above the band-pass leakage of the start
    sel = sel[envelope[sel] > 1e-2 * np.max(envelope[sel])]
    if sel.size < 10:
        return float("nan")
    slope, _ = np.polyfit(t[sel], np.log(envelope[sel]), 1)
    return float(slope)


def velocity_spectrogram(time: np.ndarray, signal: np.ndarray, window_s: float = 0.01):
    """(frequencies [Hz], times [s], level dB re 1e-6 m/s) of a velocity signal."""
    from scipy.signal import spectrogram   # reports only: kept out of the workers
    fs = 1.0 / float(np.median(np.diff(time)))
    nper = max(16, int(window_s * fs))
    f, tt, power = spectrogram(signal, fs=fs, window="hann", nperseg=nper, noverlap=nper // 2,
                               scaling="spectrum")
    rms = np.sqrt(np.maximum(power, 1e-40))
    return f, tt + time[0], 20 * np.log10(rms / REFERENCE_VELOCITY)
