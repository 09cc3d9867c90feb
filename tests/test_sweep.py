"""The sweep engine through the real command: smoke sweep, resume, kill, Ctrl-C, lock,
failures, point timeout, reading the results with h5py, pandas and xarray."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from tests.conftest import REPO

SMOKE = REPO / "configs" / "smoke.yaml"


_EXEC_WITH_DEFAULT_SIGINT = ("import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); "
                             "os.execv(sys.argv[1], sys.argv[1:])")


def squeal(*args, env=None, wait=True):
    exe = Path(sys.executable).parent / "squeal"
    cmd = [str(exe), *map(str, args)]
    full_env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", **(env or {})}
    if not wait:        # its own process group, like a job in a terminal: its workers too;
        # and SIGINT at its default, as a shell starts a job, whatever this process inherited
        # (an ignored SIGINT survives exec, and Python then installs no handler)
        return subprocess.Popen([sys.executable, "-c", _EXEC_WITH_DEFAULT_SIGINT, *cmd],
                                cwd=REPO, env=full_env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
    return subprocess.run(cmd, cwd=REPO, env=full_env, capture_output=True, text=True)


def tables(path):
    with h5py.File(path) as f:
        points = {k: f["points"][k][()] for k in f["points"]}
        td = {k: f["td"][k][()] for k in f["td"]}
        cea = {k: f["cea"][k][()] for k in f["cea"]}
    return points, td, cea


def assert_same_tables(got, ref):
    """The tables (points, td, cea) hold the same rows, whatever their order, up to the
    wall times and the row numbers."""
    for g, r in zip(got, ref):
        assert g.keys() == r.keys()
        keys = [k for k in ("point_id", "rank") if k in g]
        order_g = np.lexsort([g[k] for k in reversed(keys)])
        order_r = np.lexsort([r[k] for k in reversed(keys)])
        for k in g:
            if k in ("wall_s", "row"):
                continue
            a, b = g[k][order_g], r[k][order_r]
            if a.dtype.kind == "f":
                np.testing.assert_allclose(a, b, rtol=1e-9, equal_nan=True, err_msg=k)
            else:
                assert np.array_equal(a, b), k


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke") / "smoke.h5"
    result = squeal("sweep", SMOKE, "-o", out, "-j", 2, "--quiet")
    assert result.returncode == 0, result.stderr
    return out, result


def test_smoke_sweep_stores_real_results(smoke_run):
    out, result = smoke_run
    assert "8 run" in result.stdout
    points, td, cea = tables(out)
    status = points["status"].astype(str)
    assert len(status) == 8 and set(status) <= {"stable", "squeal"} and "squeal" in status
    contacts = points["contact_points"]
    assert set(contacts) == {1, 2}                  # one and two contact points
    freq = td["freq_hz"][td["status"].astype(str) == "squeal"]
    assert np.all((freq > 400) & (freq < 5000))
    # the single-contact points at Y_w 20 mm squeal at the axial 2ND mode (535 Hz)
    single20 = (contacts == 1) & (points["contact.I.lateral_position_mm"] == 20)
    ids = set(points["point_id"][single20].astype(str))
    tdf = {pid: f for pid, f in zip(td["point_id"].astype(str), td["freq_hz"])}
    assert all(abs(tdf[pid] - 535) < 15 for pid in ids)
    assert len(cea["freq_hz"]) == 8 * 10
    # what ended each run and when (analysis.time_domain.stop: settled, the default)
    assert set(td["stop_rule"].astype(str)) <= {"end", "limit cycle", "decay", "no growth",
                                                     "divergence"}
    assert np.all((td["stop_time_s"] > 0.016) & (td["stop_time_s"] <= 0.15 + 1e-9))
    with h5py.File(out) as f:
        assert f["td"]["axial_db"].attrs["units"] == "dB re 1e-6 m/s"
        assert f["td"]["stop_time_s"].attrs["units"] == "s"
        assert "smoke" in f.attrs["case_text"]
        squealing = set(points["point_id"][status == "squeal"].astype(str))
        assert set(f["traces"]) == squealing                 # output.traces: squeal
        some = f["traces"][sorted(squealing)[0]]
        assert some["axial"].attrs["units"] == "m/s" and some["time"][-1] > 0.1


def test_rerun_skips_stored_points_and_rebuild_matches(smoke_run):
    out, _ = smoke_run
    before = tables(out)
    again = squeal("sweep", SMOKE, "-o", out, "--quiet")
    assert again.returncode == 0 and "8 already stored, 0 run" in again.stdout
    out.unlink()
    rebuilt = squeal("sweep", SMOKE, "-o", out, "--rebuild")
    assert rebuilt.returncode == 0 and "rebuilt from 8 of 8" in rebuilt.stdout
    after = tables(out)
    for a, b in zip(before, after):
        assert a.keys() == b.keys()
        for k in a:
            nan_ok = a[k].dtype.kind == "f"
            assert np.array_equal(a[k], b[k], equal_nan=nan_ok), k


def test_resume_says_which_kept_points_other_code_computed(smoke_run, tmp_path):
    """Every point records the digest of the code that computed it; a resumed sweep keeps
    the points computed by other code and says how many there are."""
    import shutil

    from squeal_cli.sweep.code import code_digest
    out, _ = smoke_run
    copy = tmp_path / "copy.h5"
    shutil.copytree(out.with_name(out.name + ".points"), copy.with_name(copy.name + ".points"))
    points, _, _ = tables(out)
    assert set(points["code"].astype(str)) == {code_digest()}
    same = squeal("sweep", SMOKE, "-o", copy, "--quiet")
    assert same.returncode == 0 and "warning" not in same.stderr
    shards = sorted(copy.with_name(copy.name + ".points").glob("shard-*.jsonl"))
    assert 1 <= len(shards) <= 2                     # one per worker, not one per point
    lines = [line for path in shards for line in path.read_text().splitlines()]
    assert len(lines) == 8
    for path in shards:
        path.unlink()
    edited = []
    for k, line in enumerate(lines):
        record = json.loads(line)
        if k < 3:
            record["code"] = "0123456789ab"          # computed by another version
        edited.append(json.dumps(record))
    shards[0].write_text("\n".join(edited) + "\n")
    again = squeal("sweep", SMOKE, "-o", copy, "--quiet")
    assert again.returncode == 0 and "8 already stored, 0 run" in again.stdout
    assert "warning: 3 of the 8 points kept" in again.stderr and "--force" in again.stderr
    assert sorted(tables(copy)[0]["code"].astype(str)).count("0123456789ab") == 3


def test_killed_sweep_resumes_without_losing_or_duplicating_points(smoke_run, tmp_path):
    reference, _ = smoke_run
    out = tmp_path / "killed.h5"
    for delay in (0.5, 3.0):
        proc = squeal("sweep", SMOKE, "-o", out, "-j", 2, "--quiet", wait=False)
        time.sleep(delay)
        os.killpg(proc.pid, signal.SIGKILL)       # the sweep and its workers, nothing else
        proc.wait()
    done = squeal("sweep", SMOKE, "-o", out, "-j", 2, "--quiet")
    assert done.returncode == 0, done.stderr
    got, ref = tables(out), tables(reference)
    assert sorted(got[0]["point_id"].astype(str)) == sorted(ref[0]["point_id"].astype(str))
    order_g, order_r = np.argsort(got[1]["point_id"]), np.argsort(ref[1]["point_id"])
    np.testing.assert_allclose(got[1]["freq_hz"][order_g], ref[1]["freq_hz"][order_r], rtol=1e-9)


WARM_THEN_RUN = """
import sys
from numba.core.registry import CPUDispatcher
from squeal_cli.config import load_case
from squeal_cli.plan import build_plan
from squeal_cli.sweep.runner import run_point, warmup
import squeal_cli.kernels.fastsim, squeal_cli.kernels.polach, squeal_cli.kernels.timedomain
kernels = [getattr(m, k) for m in (squeal_cli.kernels.fastsim, squeal_cli.kernels.polach,
                                   squeal_cli.kernels.timedomain) for k in dir(m)]
kernels = [k for k in kernels if isinstance(k, CPUDispatcher)]
warmup()
before = {k.py_func.__qualname__: set(k.signatures) for k in kernels}
for law in ("fastsim-transient", "polach", "fastsim"):
    for integrator in ("rk4", "exact-modal"):
        sets = {"creep_force.law": (law, law), "analysis.time_domain.integrator":
                (integrator, integrator), "analysis.time_domain.duration_s": (0.004, "0.004")}
        plan = build_plan(load_case(sys.argv[1], sets))
        for point in plan.points[:4:3]:          # one and two contact points
            record = run_point(plan.loaded, point)
            assert record["status"] != "failed", record["reason"]
for integrator in ("rk4", "exact-modal"):        # tuned wheel absorbers: the kernels' extra arguments
    sets = {"analysis.time_domain.integrator": (integrator, integrator),
            "analysis.time_domain.duration_s": (0.004, "0.004")}
    plan = build_plan(load_case(sys.argv[2], sets))
    record = run_point(plan.loaded, plan.points[0])
    assert record["status"] != "failed", record["reason"]
new = {k.py_func.__qualname__: set(k.signatures) - before[k.py_func.__qualname__]
       for k in kernels}
print({k: len(v) for k, v in new.items() if v})
"""


def test_warmup_compiles_every_kernel_a_point_runs():
    """After ``warmup()`` (run in the parent before the pool starts, so that the workers
    only load the cache) a point compiles nothing more: every law, both integrators, one
    and two contact points, with and without tuned wheel absorbers (a fresh process)."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    absorbers = REPO / "configs" / "demo_wheel_absorber.yaml"
    result = subprocess.run([sys.executable, "-c", WARM_THEN_RUN, str(SMOKE), str(absorbers)],
                            cwd=REPO,
                            env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "{}", result.stdout


WARM_EXACT_THEN_RUN = """
import sys
from numba.core.registry import CPUDispatcher
from squeal_cli.config import load_case
from squeal_cli.plan import build_plan
from squeal_cli.sweep.runner import run_point, warm_exact_transient, warmup
import squeal_cli.kernels.exact, squeal_cli.kernels.timedomain
kernels = [getattr(m, k) for m in (squeal_cli.kernels.exact, squeal_cli.kernels.timedomain)
           for k in dir(m)]
kernels = [k for k in kernels if isinstance(k, CPUDispatcher)]
sets = {"creep_force.law": ("exact-transient", "exact-transient"),
        "creep_force.exact_grid": (12, "12"), "analysis.time_domain.duration_s": (0.002, "0.002")}
plan = build_plan(load_case(sys.argv[1], sets))
warmup()
warm_exact_transient(plan.loaded, plan.points)
before = {k.py_func.__qualname__: set(k.signatures) for k in kernels}
for point in plan.points[:4:3]:          # one and two contact points
    record = run_point(plan.loaded, point)
    assert record["status"] != "failed", record["reason"]
new = {k.py_func.__qualname__: set(k.signatures) - before[k.py_func.__qualname__]
       for k in kernels}
print({k: len(v) for k, v in new.items() if v})
"""


def test_the_exact_transient_warmup_compiles_what_its_points_run():
    """A sweep of exact-transient points compiles the integrators' exact variant in the
    parent (``warm_exact_transient``), so that the workers only load it: after it, one and
    two contact points compile nothing more (a fresh process)."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    result = subprocess.run([sys.executable, "-c", WARM_EXACT_THEN_RUN, str(SMOKE)], cwd=REPO,
                            env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "{}", result.stdout


@pytest.mark.parametrize("seconds, say, told", [(0.3, True, True), (0.0, True, False),
                                                (0.3, False, False)])
def test_a_slow_warmup_says_the_kernels_are_compiling(monkeypatch, capsys, seconds, say, told):
    """A first sweep compiles for about a minute before its progress bar appears: the
    runner says so when the warm-up outlasts its delay, and is silent when it is quick (a
    cache load) or quiet."""
    import time as time_
    from squeal_cli.sweep import runner
    calls = []
    monkeypatch.setattr(runner, "warmup", lambda: time_.sleep(seconds) or seconds)
    monkeypatch.setattr(runner, "warm_exact_transient", lambda *args: calls.append(args))
    runner.warmup_saying_so(say, "loaded", ["point"], after_s=0.1)
    assert calls == [("loaded", ["point"])]           # the exact variant under the same notice
    time_.sleep(0.15)                                 # a late notice would show here
    assert (runner.COMPILING_NOTICE in capsys.readouterr().err) == told


def test_a_second_sweep_on_the_same_output_is_refused(tmp_path):
    from squeal_cli.sweep.runner import SweepLock
    out = tmp_path / "locked.h5"
    with SweepLock(out):
        result = squeal("sweep", SMOKE, "-o", out, "--quiet")
    assert result.returncode == 2 and "another sweep is writing" in result.stderr


def test_a_failing_point_is_recorded_and_the_sweep_goes_on(tmp_path):
    # a position outside the wheel data's tread: the point fails, with its reason
    result = squeal("sweep", SMOKE, "-o", tmp_path / "fail2.h5", "--quiet", "-j", 1,
                    "--set", "friction.mu0=0.45", "--set", "track.gauge_mm=1445",
                    "--set", "contact.I.lateral_position_mm=120")
    assert result.returncode == 1, result.stderr          # its only point failed
    points, _, _ = tables(tmp_path / "fail2.h5")
    assert list(points["status"].astype(str)) == ["failed"]
    assert "outside the tread" in points["reason"].astype(str)[0]


def test_dask_local_cluster_gives_the_same_results(smoke_run, tmp_path):
    reference, _ = smoke_run
    out = tmp_path / "dask.h5"
    result = squeal("sweep", SMOKE, "-o", out, "-j", 2, "--backend", "dask", "--quiet")
    assert result.returncode == 0, result.stderr
    got, ref = tables(out), tables(reference)
    g, r = np.argsort(got[1]["point_id"]), np.argsort(ref[1]["point_id"])
    assert list(got[1]["point_id"][g]) == list(ref[1]["point_id"][r])
    for key in ("freq_hz", "axial_rms_m_s", "growth_rate_per_s"):
        np.testing.assert_allclose(got[1][key][g], ref[1][key][r], rtol=1e-12, equal_nan=True)


def _cmdline(process) -> str:
    import psutil
    try:
        return " ".join(process.cmdline())
    except psutil.Error:                # gone meanwhile
        return ""


def _interrupt(out, when):
    """Start a sweep, send SIGINT to its process group (what Ctrl-C in a terminal does) at
    ``when(stored point ids, workers)``, check it stopped cleanly and return the ids it kept."""
    import psutil

    from squeal_cli.sweep.records import read_point_files
    files = out.with_name(out.name + ".points")
    proc = squeal("sweep", SMOKE, "-o", out, "-j", 2, "--quiet", wait=False)
    deadline = time.monotonic() + 120
    while True:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the moment never came"
        family = psutil.Process(proc.pid).children(recursive=True)
        workers = [p for p in family if "popen_loky_posix" in _cmdline(p)]
        if when(list(read_point_files(files)), workers):
            break
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, (stderr, "SIGINT here:", signal.getsignal(signal.SIGINT))
    assert "Traceback" not in stderr and "Aborted" not in stderr, stderr
    kept = set(read_point_files(files))
    assert f"interrupted: {len(kept)} of 8 points are stored in {out}; run the same " \
           f"command to resume" in stderr
    _, alive = psutil.wait_procs(family, timeout=15)      # no worker left behind
    assert not alive, [_cmdline(p) for p in alive]
    if kept:                                       # the file opens: every finished point
        points, _, _ = tables(out)
        assert sorted(points["point_id"].astype(str)) == sorted(kept)
    else:                                          # nothing ran: no empty results file
        assert not out.exists()
    return kept


def test_ctrl_c_stops_cleanly_keeps_the_finished_points_and_resumes(smoke_run, tmp_path):
    reference, _ = smoke_run
    out = tmp_path / "interrupted.h5"
    # while the workers start (importing: they must not print a KeyboardInterrupt each):
    # 0.3 s after both exist, or at the first stored point if that comes sooner, so that
    # the signal lands while points still run (a Ctrl-C while the results file is written
    # at the end is ignored by design)
    seen = []
    _interrupt(out, lambda files, workers: len(workers) == 2 and (
        seen.append(time.monotonic()) or time.monotonic() - seen[0] > 0.3 or len(files) > 0))
    # once some points are done and others running
    kept = _interrupt(out, lambda files, workers: len(files) > 0)
    assert 0 < len(kept) < 8
    again = squeal("sweep", SMOKE, "-o", out, "-j", 2, "--quiet")
    assert again.returncode == 0, again.stderr
    assert f"{len(kept)} already stored, {8 - len(kept)} run" in again.stdout
    assert_same_tables(tables(out), tables(reference))


TIMEOUT_CASE = f"""\
name: smoke-timeout
vehicle: {{speed_kmh: 10}}
track: {{gauge_mm: 1445, curve_radius_m: 17.5}}
wheel: {{side: inner}}
contact:
  I:
    hertz: {{semi_axes: {{a_mm: 4.1, b_mm: 3.2, at_load_kN: 25.9}}}}
friction: {{law: polach, mu0: 0.45}}
creep_force: {{law: polach}}
steady_state:
  table: {REPO / "configs" / "steady_states_tramcar.csv"}
analysis:
  time_domain: {{decimation: 20, stop: full}}     # the whole record, not the early stop
sweep:
  point_timeout_s: 4
  axes:
    contact.I.lateral_position_mm: [5, 20]
    analysis.time_domain.duration_s: [60, 0.1]   # a point of about a minute, and a short one
"""


def test_a_point_over_the_timeout_is_stored_as_failed_and_the_sweep_goes_on(tmp_path):
    case = tmp_path / "timeout.yaml"
    case.write_text(TIMEOUT_CASE, encoding="utf-8")
    out = tmp_path / "timeout.h5"

    def stored():
        points, td, _ = tables(out)
        long = points["analysis.time_domain.duration_s"] == 60
        return (long, points["status"].astype(str), points["reason"].astype(str),
                points["wall_s"], points["point_id"].astype(str), td["point_id"].astype(str))

    first = squeal("sweep", case, "-o", out, "-j", 2, "--quiet")        # sweep.point_timeout_s
    assert first.returncode == 0, first.stderr
    assert "4 run" in first.stdout and "2 failed" in first.stdout
    long, status, reason, wall, ids, td_ids = stored()
    assert long.sum() == 2
    assert list(status[long]) == ["failed"] * 2
    assert list(reason[long]) == ["timeout: point exceeded 4 s"] * 2
    assert np.all((wall[long] >= 4) & (wall[long] < 7))    # killed, not waited for
    assert set(status[~long]) <= {"stable", "squeal"}
    assert sorted(td_ids) == sorted(ids[~long])             # the short points ran in full
    short_walls = wall[~long].copy()

    # --rerun-failed reruns the timed-out points; --point-timeout overrides the case file;
    # with one worker the sweep runs in this process, and still goes on after a timeout
    again = squeal("sweep", case, "-o", out, "-j", 1, "--quiet", "--rerun-failed",
                   "--point-timeout", 1.5)
    assert again.returncode == 0, again.stderr
    assert "2 already stored, 2 run (2 failed)" in again.stdout
    long, status, reason, wall, ids, td_ids = stored()
    assert list(reason[long]) == ["timeout: point exceeded 1.5 s"] * 2
    assert np.all((wall[long] >= 1.5) & (wall[long] < 4.5))
    assert np.array_equal(wall[~long], short_walls)         # done points are not rerun


def test_bad_point_timeouts_are_one_clear_error(tmp_path):
    result = squeal("sweep", SMOKE, "-o", tmp_path / "x.h5", "--point-timeout", 0)
    assert result.returncode == 2
    assert result.stderr.strip() == "error: --point-timeout: must be a number of seconds > 0 (got 0)"
    case = tmp_path / "bad.yaml"
    case.write_text(TIMEOUT_CASE.replace("point_timeout_s: 4", "point_timeout_s: -1"),
                    encoding="utf-8")
    result = squeal("sweep", case, "-o", tmp_path / "x.h5")
    assert result.returncode == 2
    assert result.stderr.strip() == f"error: {case}:15:20: sweep.point_timeout_s: must be > 0 (got -1)"
    assert not (tmp_path / "x.h5").exists()


def test_results_read_alike_with_h5py_pandas_and_xarray(smoke_run):
    import warnings

    import pandas as pd
    import xarray as xr
    out, _ = smoke_run
    with h5py.File(out) as f:                  # plain h5py, and pandas as in the README
        raw = {g: {k: f[g][k][()] for k in f[g]} for g in ("points", "cea", "td")}
        units = {g: {k: f[g][k].attrs["units"] for k in f[g]} for g in raw}
        frames = {g: pd.DataFrame({k: f[g][k][()] for k in f[g]}) for g in raw}
    assert [len(frames[g]) for g in ("points", "cea", "td")] == [8, 80, 8]
    for group, columns in raw.items():
        with warnings.catch_warnings():
            warnings.simplefilter("error")     # e.g. h5netcdf's phony_dims warning
            with xr.open_dataset(out, group=group, engine="h5netcdf") as ds:
                ds.load()
        assert dict(ds.sizes) == {"row": len(frames[group])}
        assert set(ds.variables) == set(columns)
        assert list(ds["row"].values) == list(range(len(frames[group])))
        for name, values in columns.items():
            assert ds[name].dims == ("row",), name
            assert ds[name].attrs["units"] == units[group][name], name
            got, framed = ds[name].values, frames[group][name].to_numpy()
            if values.dtype.kind == "O":                   # h5py: bytes; xarray: str
                text = [v.decode() for v in values]
                assert list(got) == text and [v.decode() for v in framed] == text, name
            else:
                np.testing.assert_array_equal(got, values, err_msg=name)
                np.testing.assert_array_equal(framed, values, err_msg=name)
    with xr.open_dataset(out, group="points", engine="h5netcdf") as points, \
            xr.open_dataset(out, group="td", engine="h5netcdf") as td:
        by_id = td.set_coords("point_id").swap_dims(row="point_id")     # as in the README
        squealing = points["point_id"].values[points["status"].values == "squeal"]
        assert len(squealing) > 0
        h5 = dict(zip(raw["td"]["point_id"].astype(str), raw["td"]["freq_hz"]))
        assert list(by_id["freq_hz"].sel(point_id=squealing).values) == [h5[i] for i in squealing]


def test_full_rate_channels_and_angle_of_attack_are_stored(tmp_path):
    case = tmp_path / "full.yaml"
    text = TIMEOUT_CASE.replace("  point_timeout_s: 4\n", "").replace(
        "analysis.time_domain.duration_s: [60, 0.1]   # a point of about a minute, and a short one",
        "analysis.time_domain.duration_s: [0.01]").replace(
        "time_domain: {decimation: 20, stop: full}",
        "time_domain: {decimation: 20, stop: full, full_rate_channels: [normal_force]}")
    case.write_text(text + "output: {traces: all}\n", encoding="utf-8")
    out = tmp_path / "full.h5"
    result = squeal("sweep", case, "-o", out, "-j", 1, "--quiet",
                    "--set", "friction.mu0=0.45")
    assert result.returncode == 0, result.stderr
    with h5py.File(out) as f:
        assert json.loads(f.attrs["set_overrides"]) == ["friction.mu0=0.45"]
        psi = f["points"]["angle_of_attack_deg"]
        assert psi.attrs["units"] == "deg" and np.all(np.isfinite(psi[()]))
        assert len(f["traces"]) == 2
        for g in f["traces"].values():
            full = g["full_rate"]
            assert set(full) == {"time", "normal_force"} and full["normal_force"].attrs["units"] == "N"
            assert len(full["time"]) == 2000
            np.testing.assert_array_equal(full["normal_force"][::20], g["normal_force"][()])


def test_points_are_handed_out_longest_first():
    """Stored wall times (a rerun) where there are some, else the simulated time times the
    contact points; equal estimates keep the plan's order."""
    from types import SimpleNamespace

    from squeal_cli.sweep.runner import longest_first

    def point(pid, contacts, duration=0.5, enabled=True):
        td = SimpleNamespace(duration_s=duration, enabled=enabled)
        case = SimpleNamespace(analysis=SimpleNamespace(time_domain=td),
                               contact=SimpleNamespace(n_points=contacts))
        return SimpleNamespace(point_id=pid, case=case)
    points = [point("a", 1), point("b", 2), point("c", 1), point("d", 2, 0.1),
              point("e", 2, enabled=False), point("f", 1)]
    stored = {"f": {"wall_s": 3.0}, "c": {"wall_s": None}}
    assert [p.point_id for p in longest_first(points, stored)] == ["f", "b", "a", "c", "d", "e"]


BLAS_THREADS_AFTER_A_POINT = """
import json, sys, tempfile
from threadpoolctl import threadpool_info
from squeal_cli.config import load_case
from squeal_cli.plan import build_plan
from squeal_cli.sweep.runner import _work

def blas():
    return sorted({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})

plan = build_plan(load_case(sys.argv[1]))
before = blas()
with tempfile.TemporaryDirectory() as d:
    records = _work(plan.loaded, plan.points[:1], d, "run")
print(json.dumps({"before": before, "after": blas(), "status": records[0]["status"]}))
"""


def test_points_run_with_one_blas_thread():
    """A point runs with BLAS limited to one thread, also where it runs in the sweep's own
    process (-j 1; idle OpenBLAS threads spin between the CEA's eigenvalue problems): a
    process that starts with two BLAS threads has one after its first point."""
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    env["OPENBLAS_NUM_THREADS"] = "2"
    result = subprocess.run([sys.executable, "-c", BLAS_THREADS_AFTER_A_POINT, str(SMOKE)],
                            cwd=REPO, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    seen = json.loads(result.stdout.strip().splitlines()[-1])
    assert seen["before"] == [2]
    assert seen["after"] == [1]
    assert seen["status"] != "failed"
