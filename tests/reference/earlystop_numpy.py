"""Plain NumPy twin of the early-stop rule (``squeal_cli.kernels.earlystop``), over a whole
sampled trace at once: whole periods between upward zero crossings, windows of them, the
steady span and the decay test, written with arrays and lists."""

from __future__ import annotations

import numpy as np


def _windows(t, v, window_s, window_periods):
    """The closed windows of one component: [(end time, integral of v^2, length, periods)]
    and the sample index at which each closed."""
    k = np.nonzero((v[:-1] < 0) & (v[1:] >= 0))[0] + 1       # samples just after a crossing
    h = np.diff(t)
    s = -v[k - 1] / (v[k] - v[k - 1])
    crossing = t[k - 1] + s * h[k - 1]
    # trapezoids between samples; an interval with a crossing as two, v = 0 at the crossing
    segment = 0.5 * (v[:-1] ** 2 + v[1:] ** 2) * h
    before = 0.5 * v[k - 1] ** 2 * s * h[k - 1]
    segment[k - 1] = before + 0.5 * v[k] ** 2 * (1 - s) * h[k - 1]
    cumulative = np.concatenate([[0.0], np.cumsum(segment)])
    at = cumulative[k - 1] + before             # the integral from the start to each crossing
    out, where = [], []
    start = 0
    for j in range(1, len(k)):
        if j - start >= window_periods and crossing[j] - crossing[start] >= window_s:
            out.append((crossing[j], at[j] - at[start], crossing[j] - crossing[start], j - start))
            where.append(k[j])
            start = j
    return out, where


def _blocks(t, v, block_s, freqs):
    """Hann-windowed amplitudes [m/s] of v at each frequency over consecutive blocks of
    block_s seconds from t = 0: [(block end, [amplitude per frequency])], and the index of
    the sample that closed each (the first at or past its end)."""
    index = np.floor(t / block_s).astype(int)
    out, where = [], []
    for b in range(index[0], index[-1]):
        inside = index == b
        tt, vv = t[inside], v[inside]
        w = np.sin(np.pi * (tt - b * block_s) / block_s) ** 2
        amps = [2 * abs(np.sum(w * vv * np.exp(-2j * np.pi * f * tt))) / np.sum(w) for f in freqs]
        out.append(((b + 1) * block_s, amps))
        where.append(int(np.nonzero(index > b)[0][0]))
    return out, where


def _level(windows):
    return np.sqrt(sum(w[1] for w in windows) / sum(w[2] for w in windows))


def stop_index(t, axial, radial, p):
    """(rule, index of the last sample of the run) for the sampled wheel velocity at
    contact point I; rule "settled", "decayed", "no growth" or "end"; p: the ``stop``
    entries as a dict (tolerance, spread, window_s, window_periods, span_fraction,
    span_periods, span_min_s, early_start_s, early_end_s, grown, decayed, decay_windows,
    decay_allowed, block_s, secondary_growth, end_s, drift_db, secondary_db,
    frequencies)."""
    comps = (np.asarray(axial), np.asarray(radial))
    early = (t >= p["early_start_s"]) & (t < p["early_end_s"])
    closed = [_windows(t, v, p["window_s"], p["window_periods"]) for v in comps]
    freqs = list(p.get("frequencies", ()))
    blocks = [_blocks(t, v, p["block_s"], freqs) for v in comps]
    n = int(p["decay_windows"])
    for i in sorted(set(closed[0][1]) | set(closed[1][1])):
        now = t[i]
        if now < p["early_end_s"] or not early[:i + 1].any():
            continue
        early_level = [np.sqrt(np.mean(v[:i + 1][early[:i + 1]] ** 2)) for v in comps]
        done = [[w for w, at in zip(*closed[c]) if at <= i] for c in range(2)]
        levels = [_level(d[-1:]) if d else 0.0 for d in done]
        main = 0 if levels[0] >= levels[1] else 1

        def span_of(d):
            return max(p["span_min_s"], p["span_fraction"] * now,
                       p["span_periods"] * d[-1][2] / d[-1][3])

        def ahead(span):
            """From the centre of the span's recent half to the end of the record [s]."""
            return max(p["end_s"] - now, 0.0) + span / 4

        def steady(d, is_main):
            """The two halves of the steady span agree within the tolerance, their drift
            extrapolated to the end of the record within drift_db (and, for the larger
            component, no window strays beyond the spread)."""
            if not d:
                return False
            span = span_of(d)
            if d[0][0] >= now - span:            # the windows do not reach back so far
                return False
            older = [w for w in d if now - span <= w[0] < now - span / 2]
            recent = [w for w in d if w[0] >= now - span / 2]
            if not older or not recent:
                return False
            a, b = _level(older), _level(recent)
            if max(a, b) > p["tolerance"] * min(a, b):
                return False
            if abs(20 * np.log10(b / a)) * ahead(span) / (span / 2) > p["drift_db"]:
                return False
            if is_main:
                each = [_level([w]) for w in older + recent]
                return max(each) <= p["spread"] * min(each)
            return True

        def quiet(c, span):
            """No other unstable CEA frequency grows over the steady span, nor would,
            growing on exponentially to the end of the record, add more than secondary_db to
            the component's level over the span's recent half (not quiet where the
            component's windows do not cover the span)."""
            f_main = done[main][-1][3] / done[main][-1][2]
            if not done[c] or done[c][0][0] >= now - span:
                return False
            inside = [w for w in done[c] if w[0] >= now - span]
            early_half = [w for w in inside if w[0] < now - span / 2]
            late = [w for w in inside if not w[0] < now - span / 2]
            if not early_half or not late:
                return False
            total = sum(w[1] for w in late) / sum(w[2] for w in late)
            mine = [(end, amps) for (end, amps), at in zip(*blocks[c]) if at <= i]
            for k, f in enumerate(freqs):
                if min(abs(f - m * f_main) for m in (1, 2, 3)) <= 1.0 / p["block_s"]:
                    continue
                older = [a[k] for end, a in mine if now - span <= end < now - span / 2]
                recent = [a[k] for end, a in mine if end >= now - span / 2]
                if len(older) < 2 or len(recent) < 2:
                    return False
                grown_by = np.mean(np.square(recent)) / np.mean(np.square(older))
                if np.sqrt(grown_by) > p["secondary_growth"]:
                    return False
                if grown_by > 1:
                    rate = np.log(grown_by) / (span / 2)
                    grown_on = np.exp(min(rate * ahead(span), 50.0)) - 1.0
                    added = 0.5 * np.mean(np.square(recent)) * grown_on
                    if 10 * np.log10(1 + added / total) > p["secondary_db"]:
                        return False
            return True

        if (levels[main] > p["grown"] * early_level[main]
                and all(steady(d, c == main) for c, d in enumerate(done))
                and all(quiet(c, span_of(done[main])) for c in range(2))):
            return "settled", i

        def decayed(d, early_c):
            """The last n windows below the fraction, not above the n before them."""
            if len(d) < 2 * n:
                return False
            recent, older = _level(d[-n:]), _level(d[-2 * n:-n])
            return recent < p["decayed"] * early_c and recent <= p["tolerance"] * older

        if not p["decay_allowed"]:
            continue
        if all(decayed(d, e) for d, e in zip(done, early_level)):
            return "decayed", i

        def floor(d, early_c):
            """The three thirds of the steady span within the tolerance of each other, the
            latest not above early_c, nor at the end of the record at the steepest rise
            between them."""
            if not d:
                return False
            span = span_of(d)
            if d[0][0] >= now - span:
                return False
            inside = [w for w in d if w[0] >= now - span]
            parts = [[w for w in inside if w[0] < now - 2 / 3 * span],
                     [w for w in inside if now - 2 / 3 * span <= w[0] < now - 1 / 3 * span],
                     [w for w in inside if not w[0] < now - 1 / 3 * span]]
            if not all(parts):
                return False
            oldest, middle, latest = (_level(part) for part in parts)
            if latest > early_c or max(oldest, middle, latest) > p["tolerance"] * min(
                    oldest, middle, latest):
                return False
            step = max(middle / oldest, latest / middle, 1.0)
            rise = 20 * np.log10(step) * (max(p["end_s"] - now, 0.0) + span / 6) * 3 / span
            return rise <= 20 * np.log10(early_c / latest)

        if all(floor(d, e) for d, e in zip(done, early_level)):
            return "no growth", i
    return "end", len(t) - 1
