"""Early stop of a time-domain run: running statistics of the wheel velocity and the rule
that ends the run once its answer is known (docs/dynamics.md, "Early stop").

The integrators hand ``watch`` a sample of the axial (y) and radial (-z) wheel velocity at
contact point I every ``layout.STOP_EVERY`` steps. For each of the two components it keeps:

* the mean square over whole periods: the integral of v^2 (trapezoidal rule) from one
  upward zero crossing to the next (crossings placed by linear interpolation), summed into
  windows of at least ``STOP_WINDOW`` seconds and ``STOP_WINDOW_PERIODS`` periods; a
  window's level sqrt(integral / length) does not ripple with the phase at which it ends;
* the mean square over the window after the perturbation (``STOP_EARLY_START`` to
  ``STOP_EARLY_END``), the level ``analysis.limitcycle`` compares the end of a run with;
* the Hann-windowed amplitude at each frequency of ``STOP_FREQUENCIES`` (the CEA's
  unstable eigenvalues) over blocks of ``STOP_BLOCK`` seconds.

The rules are checked whenever a window closes (the run ends at that sample):

* **settled limit cycle**: the larger component has grown beyond ``STOP_GROWN`` times its
  level after the perturbation; over the steady span (the longest of ``STOP_SPAN_MIN``
  seconds, ``STOP_SPAN_FRACTION`` of the time elapsed and ``STOP_SPAN_PERIODS`` periods),
  which the windows kept must cover, the levels of its older and its recent half agree
  within the ratio ``STOP_TOLERANCE`` for both components, and their drift (the change
  from the older half to the recent one, at that rate from the recent half's centre to
  the end of the record, ``STOP_END``) stays within ``STOP_DRIFT_DB``; the larger
  component's windows stay within ``STOP_SPREAD`` of each other; and no CEA frequency
  other than the limit cycle's (and its second and third harmonics) grows by more than
  ``STOP_SECONDARY_GROWTH`` from the older half to the recent one, nor, growing on at its
  rate to the end of the record, would raise a component's level by more than
  ``STOP_SECONDARY_DB``: another unstable mode still growing under the limit cycle would
  change it later;
* **decay** (only where ``STOP_DECAY_ALLOWED``): for both components the level of the last
  ``STOP_DECAY_WINDOWS`` windows is below ``STOP_DECAYED`` times the level after the
  perturbation and not above the tolerance times that of the windows before them;
* **no growth** (only where ``STOP_DECAY_ALLOWED``): for both components the levels over
  the three thirds of the steady span agree within the tolerance, the latest is not above
  the level after the perturbation, and would not be at the end of the record were it to
  go on rising at the steepest rate between the thirds: the vibration has settled on a
  floor (e.g. the small forced response to transient FASTSIM's lattice ripple) instead
  of decaying further, and the run's verdict (stable) cannot change.

Divergence (NaN, runaway, loss of contact) is the integrators' own check.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from squeal_cli.kernels.layout import (MAX_STOP_FREQUENCIES, STOP_BLOCK, STOP_DECAY_ALLOWED,
                                      STOP_DECAY_WINDOWS, STOP_DECAYED, STOP_DRIFT_DB,
                                      STOP_EARLY_END, STOP_EARLY_START, STOP_END,
                                      STOP_FREQUENCIES, STOP_GROWN, STOP_SECONDARY_DB,
                                      STOP_N_FREQUENCIES, STOP_SECONDARY_GROWTH,
                                      STOP_SPAN_FRACTION, STOP_SPAN_MIN, STOP_SPAN_PERIODS,
                                      STOP_SPREAD, STOP_TOLERANCE, STOP_WINDOW,
                                      STOP_WINDOW_PERIODS)

RUNNING = 0
SETTLED = 1
DECAYED = 2
NO_GROWTH = 3

RING = 512                  # windows kept per component
BLOCK_RING = 256            # blocks kept
_END, _INTEGRAL_OF, _LENGTH_OF, _PERIODS_OF = 0, 1, 2, 3     # a window's entries

# per component c, its fields of the state at COMPONENT * c + field
_PREVIOUS = 0               # the previous sample [m/s]
_INTEGRAL = 1               # integral of v^2 since the last upward crossing [m^2/s]
_CROSSING = 2               # time of the last upward crossing [s], < 0 before the first
_WINDOW_INTEGRAL = 3        # integral of v^2 over the open window's whole periods
_WINDOW_LENGTH = 4          # their total length [s]
_WINDOW_PERIODS = 5         # their number
_WINDOW_START = 6           # [s]
_WINDOWS = 7                # windows closed so far
_EARLY = 8                  # sum of v^2 over the samples after the perturbation
_RE = 9                     # the open block's sums of w v cos, w v sin per frequency
_IM = _RE + MAX_STOP_FREQUENCIES
COMPONENT = _IM + MAX_STOP_FREQUENCIES
_TIME = 2 * COMPONENT       # the previous sample's time [s]
_SAMPLES = _TIME + 1
_EARLY_SAMPLES = _TIME + 2
_BLOCK = _TIME + 3          # the open block's number, < 0 before the first sample
_BLOCKS = _TIME + 4         # blocks closed so far
_BLOCK_WEIGHT = _TIME + 5   # the open block's sum of Hann weights
STATE_SIZE = _TIME + 6


@njit(cache=True)
def new_watch():
    """The statistics of a run before its first sample: (state (STATE_SIZE,), windows
    (2, RING, 4): end time [s], integral of v^2 [m^2/s], length [s] and periods of each
    closed window, blocks (2, BLOCK_RING, 1 + MAX_STOP_FREQUENCIES): end time [s] and the
    amplitude [m/s] at each frequency of each closed block)."""
    state = np.zeros(STATE_SIZE)
    for c in range(2):
        state[COMPONENT * c + _CROSSING] = -1.0
    state[_BLOCK] = -1.0
    return state, np.zeros((2, RING, 4)), np.zeros((2, BLOCK_RING, 1 + MAX_STOP_FREQUENCIES))


@njit(cache=True)
def watch(t, axial, radial, stop, state, windows, blocks):
    """Take the sample (axial, radial) [m/s] at time t [s] and say whether the run is
    over: RUNNING, SETTLED or DECAYED (module docstring); stop: packed as
    ``kernels.layout`` says; state, windows, blocks: from ``new_watch``, updated in place."""
    early = stop[STOP_EARLY_START] <= t < stop[STOP_EARLY_END]
    first = state[_SAMPLES] == 0.0
    h = t - state[_TIME]
    weight = _block_weight(t, stop, state, blocks)
    closed = False
    for c in range(2):
        v = axial if c == 0 else radial
        o = COMPONENT * c
        if early:
            state[o + _EARLY] += v * v
        if not first and _advance(c, t, h, v, stop, state, windows):
            closed = True
        state[o + _PREVIOUS] = v
        for k in range(int(stop[STOP_N_FREQUENCIES])):
            phase = 2.0 * math.pi * stop[STOP_FREQUENCIES + k] * t
            state[o + _RE + k] += weight * v * math.cos(phase)
            state[o + _IM + k] += weight * v * math.sin(phase)
    if early:
        state[_EARLY_SAMPLES] += 1.0
    state[_TIME] = t
    state[_SAMPLES] += 1.0
    if not closed or t < stop[STOP_EARLY_END] or state[_EARLY_SAMPLES] == 0.0:
        return RUNNING
    return _verdict(t, stop, state, windows, blocks)


@njit(cache=True)
def _block_weight(t, stop, state, blocks):
    """Close the open block when t is past its end; the Hann weight of the sample at t
    in its block (added to the block's sum of weights)."""
    length = stop[STOP_BLOCK]
    block = math.floor(t / length)
    if state[_BLOCK] >= 0.0 and block > state[_BLOCK]:
        k = int(state[_BLOCKS]) % BLOCK_RING
        for c in range(2):
            o = COMPONENT * c
            blocks[c, k, 0] = (state[_BLOCK] + 1.0) * length
            for f in range(int(stop[STOP_N_FREQUENCIES])):
                blocks[c, k, 1 + f] = 2.0 * math.hypot(state[o + _RE + f],
                                                       state[o + _IM + f]) / state[_BLOCK_WEIGHT]
                state[o + _RE + f] = 0.0
                state[o + _IM + f] = 0.0
        state[_BLOCKS] += 1.0
        state[_BLOCK_WEIGHT] = 0.0
    state[_BLOCK] = block
    weight = math.sin(math.pi * (t - block * length) / length) ** 2
    state[_BLOCK_WEIGHT] += weight
    return weight


@njit(cache=True)
def _advance(c, t, h, v, stop, state, windows):
    """Integrate v^2 of component c over the last sample interval h [s]; at an upward
    crossing close the period, and the window when it is long enough (returns True)."""
    o = COMPONENT * c
    v0 = state[o + _PREVIOUS]
    if not (v0 < 0.0 <= v):
        state[o + _INTEGRAL] += 0.5 * (v0 * v0 + v * v) * h
        return False
    s = -v0 / (v - v0)                      # the crossing at t - h + s h
    crossing = t - h + s * h
    if state[o + _CROSSING] >= 0.0:         # a whole period ends here
        state[o + _WINDOW_INTEGRAL] += state[o + _INTEGRAL] + 0.5 * v0 * v0 * s * h
        state[o + _WINDOW_LENGTH] += crossing - state[o + _CROSSING]
        state[o + _WINDOW_PERIODS] += 1.0
    else:
        state[o + _WINDOW_START] = crossing
    state[o + _INTEGRAL] = 0.5 * v * v * (1.0 - s) * h
    state[o + _CROSSING] = crossing
    if (state[o + _WINDOW_PERIODS] < stop[STOP_WINDOW_PERIODS]
            or crossing - state[o + _WINDOW_START] < stop[STOP_WINDOW]):
        return False
    k = int(state[o + _WINDOWS]) % RING
    windows[c, k, _END] = crossing
    windows[c, k, _INTEGRAL_OF] = state[o + _WINDOW_INTEGRAL]
    windows[c, k, _LENGTH_OF] = state[o + _WINDOW_LENGTH]
    windows[c, k, _PERIODS_OF] = state[o + _WINDOW_PERIODS]
    state[o + _WINDOWS] += 1.0
    state[o + _WINDOW_INTEGRAL] = 0.0
    state[o + _WINDOW_LENGTH] = 0.0
    state[o + _WINDOW_PERIODS] = 0.0
    state[o + _WINDOW_START] = crossing
    return True


@njit(cache=True)
def _window(c, state, windows, back):
    """Component c's window ``back`` windows before its latest (0: the latest): its row
    (end, integral, length, periods)."""
    return windows[c, (int(state[COMPONENT * c + _WINDOWS]) - 1 - back) % RING]


@njit(cache=True)
def _level(c, state, windows, back):
    """The RMS [m/s] of component c's window ``back`` windows before its latest."""
    w = _window(c, state, windows, back)
    return math.sqrt(w[_INTEGRAL_OF] / w[_LENGTH_OF])


@njit(cache=True)
def _span(c, t, stop, state, windows):
    """The steady span [s] at time t, from component c's latest period."""
    w = _window(c, state, windows, 0)
    return max(stop[STOP_SPAN_MIN], stop[STOP_SPAN_FRACTION] * t,
               stop[STOP_SPAN_PERIODS] * w[_LENGTH_OF] / w[_PERIODS_OF])


@njit(cache=True)
def _ahead(t, span, n, stop):
    """The time [s] from the centre of the latest of n equal parts of a steady span (up to
    t) to the end of the record."""
    return max(stop[STOP_END] - t, 0.0) + span / (2 * n)


@njit(cache=True)
def _early_level(c, state):
    """Component c's level [m/s] after the perturbation."""
    return math.sqrt(state[COMPONENT * c + _EARLY] / state[_EARLY_SAMPLES])


@njit(cache=True)
def _parts(c, t, span, n, state, windows):
    """Component c's levels [m/s] over the n equal parts of the span [s] up to t, oldest
    first (a window in the part its end falls in), and the lowest and highest level of
    the windows in the span: (levels (n,), low, high); levels[0] < 0 where the windows
    kept do not cover the span."""
    sums = np.zeros((n, 2))                 # integral, length of each part, oldest first
    levels = np.full(n, -1.0)
    low = math.inf
    high = 0.0
    for back in range(min(int(state[COMPONENT * c + _WINDOWS]), RING)):
        w = _window(c, state, windows, back)
        if w[_END] < t - span:              # an older window: the span is covered
            if np.all(sums[:, 1] > 0.0):
                for k in range(n):
                    levels[k] = math.sqrt(sums[k, 0] / sums[k, 1])
            break
        part = n - 1
        while part > 0 and w[_END] < t - (n - part) / n * span:
            part -= 1
        sums[part, 0] += w[_INTEGRAL_OF]
        sums[part, 1] += w[_LENGTH_OF]
        level = math.sqrt(w[_INTEGRAL_OF] / w[_LENGTH_OF])
        low = min(low, level)
        high = max(high, level)
    return levels, low, high


@njit(cache=True)
def _steady(c, main, t, stop, state, windows):
    """Component c's older and recent halves of its steady span up to t agree within the
    tolerance, their drift extrapolated to the end of the record stays within
    STOP_DRIFT_DB (and, for the main component, its windows within the spread)."""
    if state[COMPONENT * c + _WINDOWS] == 0.0:
        return False
    span = _span(c, t, stop, state, windows)
    halves, low, high = _parts(c, t, span, 2, state, windows)
    older, recent = halves[0], halves[1]
    if older < 0.0:
        return False
    if max(older, recent) > stop[STOP_TOLERANCE] * min(older, recent):
        return False
    drift = abs(20.0 * math.log10(recent / older))      # [dB] over half the span
    if drift * _ahead(t, span, 2, stop) / (0.5 * span) > stop[STOP_DRIFT_DB]:
        return False
    return c != main or high <= stop[STOP_SPREAD] * low


@njit(cache=True)
def _quiet(c, t, span, f_main, stop, state, blocks, windows):
    """No frequency of STOP_FREQUENCIES but the limit cycle's (f_main [Hz] and its second
    and third harmonics) grows in component c by more than STOP_SECONDARY_GROWTH from the
    older half of the span up to t to the recent one, nor, growing on at that rate (an
    exponential) to the end of the record, would add more than STOP_SECONDARY_DB to the
    component's level (its mean square over the recent half; not quiet where c's windows
    do not cover the span)."""
    halves, _, _ = _parts(c, t, span, 2, state, windows)
    if halves[0] < 0.0:
        return False
    total = halves[1] ** 2                  # the component's mean square, recent half
    count = min(int(state[_BLOCKS]), BLOCK_RING)
    resolution = 1.0 / stop[STOP_BLOCK]
    for f in range(int(stop[STOP_N_FREQUENCIES])):
        freq = stop[STOP_FREQUENCIES + f]
        if min(abs(freq - f_main), abs(freq - 2.0 * f_main),
               abs(freq - 3.0 * f_main)) <= resolution:
            continue
        older = 0.0
        recent = 0.0
        n_older = 0
        n_recent = 0
        for back in range(count):
            row = blocks[c, (int(state[_BLOCKS]) - 1 - back) % BLOCK_RING]
            if row[0] < t - span:
                break
            if row[0] < t - 0.5 * span:
                older += row[1 + f] ** 2
                n_older += 1
            else:
                recent += row[1 + f] ** 2
                n_recent += 1
        if n_older < 2 or n_recent < 2:
            return False
        recent /= n_recent                  # mean squared amplitudes
        older /= n_older
        if recent > stop[STOP_SECONDARY_GROWTH] ** 2 * older:
            return False
        if recent > older:
            rate = math.log(recent / older) / (0.5 * span)      # of the mean square [1/s]
            added = 0.5 * recent * (math.exp(min(rate * _ahead(t, span, 2, stop), 50.0)) - 1.0)
            if 10.0 * math.log10(1.0 + added / total) > stop[STOP_SECONDARY_DB]:
                return False
    return True


@njit(cache=True)
def _decayed(c, stop, state, windows):
    """The level of component c's last STOP_DECAY_WINDOWS windows is below the decayed
    fraction of its level after the perturbation, and not above the tolerance times that
    of the windows before them."""
    n = int(stop[STOP_DECAY_WINDOWS])
    if min(int(state[COMPONENT * c + _WINDOWS]), RING) < 2 * n:
        return False
    sums = np.zeros(4)
    for back in range(2 * n):
        w = _window(c, state, windows, back)
        half = 2 if back < n else 0
        sums[half] += w[_INTEGRAL_OF]
        sums[half + 1] += w[_LENGTH_OF]
    recent = math.sqrt(sums[2] / sums[3])
    older = math.sqrt(sums[0] / sums[1])
    early = _early_level(c, state)
    return recent < stop[STOP_DECAYED] * early and recent <= stop[STOP_TOLERANCE] * older


@njit(cache=True)
def _floor(c, t, stop, state, windows):
    """Component c is flat (its levels over the three thirds of its steady span up to t
    within the tolerance of each other: a decay that has not ended and a rise that has
    begun can make two halves agree, not three thirds), not above its level after the
    perturbation over the latest third, and would not be at the end of the record either
    were it to go on rising at the steepest rate between the thirds."""
    if state[COMPONENT * c + _WINDOWS] == 0.0:
        return False
    span = _span(c, t, stop, state, windows)
    thirds, _, _ = _parts(c, t, span, 3, state, windows)
    oldest, middle, latest = thirds[0], thirds[1], thirds[2]
    if oldest < 0.0:
        return False
    early = _early_level(c, state)
    if latest > early or thirds.max() > stop[STOP_TOLERANCE] * thirds.min():
        return False
    step = max(middle / oldest, latest / middle, 1.0)     # the steepest rise over a third
    rise = 20.0 * math.log10(step) * _ahead(t, span, 3, stop) * 3.0 / span
    return rise <= 20.0 * math.log10(early / latest)


@njit(cache=True)
def _verdict(t, stop, state, windows, blocks):
    """SETTLED, DECAYED, NO_GROWTH or RUNNING at time t (module docstring)."""
    level = 0.0                             # of the larger component, main
    main = 0
    for c in range(2):
        if state[COMPONENT * c + _WINDOWS] > 0.0 and _level(c, state, windows, 0) > level:
            level = _level(c, state, windows, 0)
            main = c
    early = _early_level(main, state)
    if (level > stop[STOP_GROWN] * early and _steady(0, main, t, stop, state, windows)
            and _steady(1, main, t, stop, state, windows)):
        w = _window(main, state, windows, 0)
        f_main = w[_PERIODS_OF] / w[_LENGTH_OF]
        span = _span(main, t, stop, state, windows)
        if (_quiet(0, t, span, f_main, stop, state, blocks, windows)
                and _quiet(1, t, span, f_main, stop, state, blocks, windows)):
            return SETTLED
    if stop[STOP_DECAY_ALLOWED] < 0.5:
        return RUNNING
    if _decayed(0, stop, state, windows) and _decayed(1, stop, state, windows):
        return DECAYED
    if _floor(0, t, stop, state, windows) and _floor(1, t, stop, state, windows):
        return NO_GROWTH
    return RUNNING
