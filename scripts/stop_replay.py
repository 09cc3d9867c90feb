"""Replay the early stop (``kernels.earlystop``) on whole records of the paper's grid.

A settled run follows the same trajectory as the full one up to the sample where the rule
stops it, so its answer is the full record cut there and analysed as ``analysis.limitcycle``
analyses any record. This script records the 288 points of cases a, b and c once with
``stop: full`` (CEA and 0.5 s of transient FASTSIM each, about 100 s on 2 cores; one pickle
per point), then replays the rule with the settings given, in a few seconds per variant,
against the full answers: verdicts that differ (stable, or squeal with a settled limit
cycle or still growing, as the report states them), and where the full run settled to a
limit cycle the largest frequency and level differences (the targets: the same verdicts, 0.1 %,
0.2 dB), and the simulated time the rule leaves.

    python scripts/stop_replay.py record DIR [--cases abc] [KEY=VALUE ...]
    python scripts/stop_replay.py replay DIR [NAME=VALUE ...]

``record`` takes case-file overrides as ``squeal sweep --set`` does (e.g.
``wheel.loss_factor_scale=3``, ``friction.law=constant``: the variants of ``make paper``).

NAME is a column of the packed rule (``kernels.layout`` STOP_*, e.g. an entry of
``analysis.timedomain.STOP_SETTINGS``) without its ``STOP_`` prefix, lower case (e.g.
``span_fraction=0.25 drift_db=0.2``); each NAME=VALUE list is one variant, separated by
``--`` for several (``span_fraction=0.5 -- span_fraction=0.25``).
With none, the current settings.
"""

from __future__ import annotations

import dataclasses
import pickle
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from squeal_cli.kernels import layout  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent / "configs" / "cases"
CASES = "abc"


def _plan(name: str, stop: str, sets: dict):
    from squeal_cli.config import load_case
    from squeal_cli.plan import build_plan
    return build_plan(load_case(ROOT / f"paper_case_{name}.yaml",
                                {**sets, "analysis.time_domain.stop": (stop, stop)}))


def _record_point(name: str, index: int, directory: Path, sets: dict) -> float:
    """Simulate one point with its whole record; pickle the trace, its CEA's unstable
    eigenvalues and the settings the rule is built from; return the kernel's wall time."""
    from squeal_cli.analysis.cea import complex_eigenvalue_analysis
    from squeal_cli.analysis.model import build_point_model
    from squeal_cli.analysis.timedomain import simulate
    plan = _plan(name, "full", sets)
    case = plan.points[index].case
    model = build_point_model(plan.loaded, case)
    cf = case.creep_force
    cea = complex_eigenvalue_analysis(model, cf.cea_law, case.analysis.cea.max_freq_hz,
                                      cf.n_strips, cf.traction_bound, cf.exact_grid)
    trace = simulate(model, case, cea=cea)
    td = case.analysis.time_domain
    record = {"trace": trace, "V0": model.V0, "td": td,
              "perturbation_end": td.perturbation.start_s + td.perturbation.duration_s,
              "unstable": [(e.freq_hz, e.growth_rate) for e in cea.unstable]}
    with open(directory / f"{name}{index:03d}.pkl", "wb") as f:
        pickle.dump(record, f)
    return trace.wall_s


def record(directory: Path, cases: str, sets: dict) -> None:
    """The whole records of the paper's cases (a, b, c or some) with the overrides
    ``sets`` ({dotted key: (value, text)}) into ``directory`` (2 workers)."""
    from joblib import Parallel, delayed
    directory.mkdir(parents=True, exist_ok=True)
    jobs = [(n, i) for n in cases for i in range(len(_plan(n, "full", sets).points))]
    start = time.perf_counter()
    walls = Parallel(n_jobs=2, batch_size=4)(delayed(_record_point)(n, i, directory, sets)
                                             for n, i in jobs)
    print(f"{len(jobs)} points recorded in {directory} in {time.perf_counter() - start:.0f} s "
          f"(kernels {sum(walls):.0f} s)")


def _stop_of(rec: dict, settings: dict) -> np.ndarray:
    """The packed rule of a recorded point with some STOP_SETTINGS columns replaced."""
    from types import SimpleNamespace

    from squeal_cli.analysis.timedomain import _stop_rule
    cea = SimpleNamespace(unstable=tuple(SimpleNamespace(freq_hz=f, growth_rate=g)
                                         for f, g in rec["unstable"]))
    td = rec["td"]
    settled = SimpleNamespace(stop="settled", decimation=td.decimation, duration_s=td.duration_s)
    stop = _stop_rule(settled, rec["perturbation_end"], cea)
    for column, value in settings.items():
        stop[column] = value
    return stop


def _stopped(rec: dict, stop: np.ndarray) -> tuple[int, str]:
    """(index of the last sample, rule) where the rule ends the recorded run."""
    from squeal_cli.kernels.earlystop import DECAYED, NO_GROWTH, SETTLED, new_watch, watch
    rules = {SETTLED: "limit cycle", DECAYED: "decay", NO_GROWTH: "no growth"}
    trace = rec["trace"]
    state, windows, blocks = new_watch()
    axial, radial = trace.axial, trace.radial
    for k in range(len(trace.time)):
        verdict = watch(trace.time[k], axial[k], radial[k], stop, state, windows, blocks)
        if verdict:
            return k, rules[verdict]
    return len(trace.time) - 1, "end"


def _cut(trace, last: int):
    """The trace up to and including sample ``last``."""
    n = len(trace.time)
    fields = {f.name: getattr(trace, f.name) for f in dataclasses.fields(trace)}
    return type(trace)(**{k: v[:last + 1] if isinstance(v, np.ndarray) and v.ndim and len(v) == n
                          else v for k, v in fields.items()})


def replay(directory: Path, settings: dict, label: str) -> None:
    """Replay the rule with ``settings`` on every recorded point and print the comparison."""
    from squeal_cli.analysis.limitcycle import analyse, verdict
    files = sorted(directory.glob("*.pkl"))
    if not files:
        sys.exit(f"{directory}: no records; run `python scripts/stop_replay.py record {directory}`")
    differ, worst_level, worst_freq, simulated, rules, over = [], (0.0, ""), (0.0, ""), 0.0, {}, []
    limit_cycles = 0
    for path in files:
        with open(path, "rb") as f:
            rec = pickle.load(f)
        trace = rec["trace"]
        full = analyse(trace, rec["V0"], rec["perturbation_end"])
        last, rule = _stopped(rec, _stop_of(rec, settings))
        settled = full if rule == "end" else analyse(_cut(trace, last), rec["V0"],
                                                      rec["perturbation_end"])
        simulated += trace.time[last]
        rules.setdefault(rule, []).append(trace.time[last])
        a, b = verdict(full.status, full.reason), verdict(settled.status, settled.reason)
        if a != b:
            differ.append(f"{path.stem}: full {a}, settled {b} "
                          f"({rule} at {trace.time[last]:.3f} s)")
        if full.reason != "limit cycle":
            continue
        limit_cycles += 1
        df = abs(settled.freq_hz / full.freq_hz - 1)
        dl = max(abs(settled.axial_db - full.axial_db), abs(settled.radial_db - full.radial_db))
        worst_freq = max(worst_freq, (df, path.stem))
        worst_level = max(worst_level, (dl, path.stem))
        if df > 1e-3 or dl > 0.2:
            over.append(f"{path.stem}: frequency {df * 100:.3f} %, levels {dl:.2f} dB "
                        f"({rule} at {trace.time[last]:.3f} s)")
    print(f"{label}: {simulated:.1f} simulated s of {len(files) * trace.time[-1]:.0f}; "
          f"{len(differ)} of {len(files)} verdicts differ; "
          + ", ".join(f"{k} {len(v)} (median {np.median(v):.3f} s)"
                      for k, v in sorted(rules.items())))
    print(f"  where the full run settled ({limit_cycles} limit cycles): frequency within "
          f"{worst_freq[0] * 100:.4f} % ({worst_freq[1]}), levels within {worst_level[0]:.3f} dB "
          f"({worst_level[1]}); {len(over)} beyond 0.1 % or 0.2 dB")
    for line in differ + over:
        print(f"  {line}")


def _variants(args: list[str]) -> list[tuple[str, dict]]:
    """The NAME=VALUE lists of the command line as (label, {STOP_* column: value})."""
    variants, current = [], []
    for a in args + ["--"]:
        if a != "--":
            current.append(a)
            continue
        settings = {}
        for item in current:
            name, _, value = item.partition("=")
            column = getattr(layout, f"STOP_{name.upper()}", None)
            if column is None or not value:
                sys.exit(f"{item}: expected NAME=VALUE with NAME a STOP_ setting, e.g. "
                         f"span_fraction=0.25")
            settings[column] = float(value)
        variants.append((" ".join(current) or "current settings", settings))
        current = []
    return variants


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("record", "replay"):
        sys.exit(__doc__)
    where = Path(sys.argv[2])
    if sys.argv[1] == "record":
        import yaml
        rest = sys.argv[3:]
        cases = CASES
        if "--cases" in rest:
            k = rest.index("--cases")
            cases = rest[k + 1]
            del rest[k:k + 2]
        sets = {}
        for item in rest:
            key, _, text = item.partition("=")
            sets[key] = (yaml.safe_load(text), text)
        record(where, cases, sets)
    else:
        for label, settings in _variants(sys.argv[3:]):
            replay(where, settings, label)
