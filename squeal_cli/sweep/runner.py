"""Running the points of a sweep: one pure function per point, a local process pool,
shards of point records that survive crashes, resume, a wall-time limit per point, Ctrl-C.

``run_point(loaded, point)`` does the physics of one point (CEA and/or time domain, as
the case says) and returns a plain record; any exception becomes a ``failed`` record
with its reason, so one point never stops a sweep. The points go to the workers in
chunks (:func:`chunks`: up to 64 CEA-only points, a time-domain point alone), with
the case once per chunk; about two chunks per worker are handed out at a time (joblib's
``pre_dispatch``), so a Dask scheduler never holds a whole 10^5-point study. A worker
appends each finished record to its own shard (``sweep.records``: one JSON line per
point, fsync per chunk) and never opens the results file. The parent gathers the records
that come back in a ``ResultsTable`` and writes ``results.h5`` from it every few seconds
(at most :data:`WRITE_SHARE` of the time) and at the end, atomically: the results file
is always a complete file, the shards hold everything finished, and a killed sweep loses
at most the points that were running. Rerunning the same command skips every point
already stored (status stable, squeal or diverged); failed points rerun with
``rerun_failed``, everything with ``force``; the points kept and the points run again
give the same results file as one uninterrupted sweep. A lock file refuses a second
sweep on the same output while one runs. Each record carries the digest of the code that
computed it (``sweep.code``): a resumed sweep counts the points it keeps that other code
computed, and the command says so.

**Point timeout.** A Numba kernel cannot be interrupted from Python (no signal handler
runs inside nopython code), and killing a pool worker from the parent breaks the pool
(loky) or is impossible (a remote Dask worker). So with a timeout the worker does not run
the point itself: it forks a child that runs it, writes its traces and hands its record
over in a file of its own, and waits for the child with a deadline. A child still
running at the deadline is killed (SIGKILL) and the worker writes a ``failed`` record,
reason ``timeout: point exceeded S s``, with the wall time; a child that dies of a
signal (a crash, the OOM killer) gives a ``failed`` record too. The worker stays free
for the next point either way, on loky and on Dask alike. The fork is cheap: the worker
loads the kernels and the wheel and rail models first, and every child inherits them. A
child dies with its worker (``PR_SET_PDEATHSIG`` on Linux), so no orphan keeps
computing. Without a timeout points run in the worker.

**Ctrl-C.** A terminal's Ctrl-C sends SIGINT to the whole process group, workers
included. The workers ignore it: they are started while the parent ignores SIGINT (the
pool is created and the first points dispatched in that short window, and an ignored
signal stays ignored across exec), and each task makes sure again (a worker that loky
restarts later); a local Dask cluster is started while the parent ignores SIGINT (a
Ctrl-C during its start-up is lost). So only the parent is interrupted; it stops the pool (joblib terminates
the workers and their children), writes the results file from every record on disk,
ignoring further SIGINTs while it does, and reports ``interrupted`` (the command exits
130). Everything finished is kept; the same command resumes.
"""

from __future__ import annotations

import ctypes
import fcntl
import glob
import json
import os
import select
import signal
import sys
import threading
import time
import traceback
import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed, parallel_config
from threadpoolctl import threadpool_limits
from tqdm import tqdm

from squeal_cli.analysis.cea import complex_eigenvalue_analysis
from squeal_cli.analysis.limitcycle import analyse
from squeal_cli.analysis.model import build_point_model, rail_modes, wheel_modes
from squeal_cli.analysis.resolution import time_step_warning
from squeal_cli.analysis.sound import point_acoustics, point_sound
from squeal_cli.analysis.timedomain import STOP_SETTINGS, simulate
from squeal_cli.contact.friction import FrictionLaw
from squeal_cli.contact.tangential import ContactPatch, FastsimGrid, TransientFastsim, creep_forces
from squeal_cli.errors import CaseError
from squeal_cli.kernels import layout
from squeal_cli.kernels import timedomain as kernel
from squeal_cli.storage import write_error
from squeal_cli.sweep.code import code_digest
from squeal_cli.sweep.records import (ShardWriter, iter_point_records, json_value, new_record,
                                      point_dir, write_point_file, write_trace_file)
from squeal_cli.sweep.store import ResultsTable, results_case, stored_point_ids

# time-domain figures a diverged run does not have (its record stores None: NaN in /td)
DIVERGED_UNDEFINED = ("freq_hz", "axial_rms_m_s", "radial_rms_m_s", "axial_peak_m_s",
                      "radial_peak_m_s", "axial_db", "radial_db", "axial_over_V0",
                      "radial_over_V0", "time_to_limit_cycle_s", "harmonics_db")


def run_point(loaded, point, keep_trace=None) -> dict:
    """The record of one sweep point (never raises for a physics or input problem).
    ``keep_trace(record, trace)`` is called with the time-domain trace when there is one."""
    start, start_cpu = time.perf_counter(), time.process_time()
    case = point.case
    record = new_record(point)
    try:
        model = build_point_model(loaded, case)
        verdicts = []
        result = None
        if case.analysis.cea.enabled:
            cea_start = time.perf_counter()
            result = complex_eigenvalue_analysis(model, case.creep_force.cea_law,
                                                 case.analysis.cea.max_freq_hz,
                                                 case.creep_force.n_strips,
                                                 case.creep_force.traction_bound,
                                                 case.creep_force.exact_grid)
            record["cea"] = [{"freq_hz": e.freq_hz, "real_per_s": e.growth_rate,
                              "damping_ratio": e.damping_ratio, "label": e.label}
                             for e in result.eigenvalues[:case.analysis.cea.n_eigenvalues]]
            record["cea_wall_s"] = time.perf_counter() - cea_start
            verdicts.append("squeal" if result.unstable else "stable")
        if case.analysis.time_domain.enabled:
            td = case.analysis.time_domain
            trace = simulate(model, case, cea=result)
            figures = analyse(trace, model.V0, td.perturbation.start_s + td.perturbation.duration_s)
            warnings_ = [w for w in (time_step_warning(model, case), trace.warning) if w]
            record["td"] = {**figures.as_dict(), "wall_s": trace.wall_s, "steps": trace.steps,
                            "stop_rule": trace.stop_rule, "stop_time_s": trace.steps * trace.dt,
                            "warning": "; ".join(warnings_) or None}
            if figures.status == "diverged":        # what ran before it blew up is no level
                record["td"].update(dict.fromkeys(DIVERGED_UNDEFINED))
                record["td"]["sound"] = {"reason": "no sound levels: the run diverged"}
            else:
                sound, why = point_sound(loaded, case, model, trace)
                record["td"]["sound"] = sound.as_record() if sound is not None else {"reason": why}
            record["status"], record["reason"] = figures.status, figures.reason
            wanted = case.output.traces
            if keep_trace is not None and (wanted == "all" or (wanted == "squeal"
                                                               and figures.status == "squeal")):
                keep_trace(record, trace)
        else:
            record["status"] = verdicts[0] if verdicts else "stable"
            record["reason"] = "CEA: an unstable eigenvalue" if record["status"] == "squeal" \
                else "CEA: all eigenvalues stable"
    except Exception as exc:   # one point's failure is recorded, the sweep goes on
        record["status"] = "failed"
        record["reason"] = f"{type(exc).__name__}: {exc}"
        record["traceback"] = traceback.format_exc(limit=6)
    record["wall_s"] = time.perf_counter() - start
    record["cpu_s"] = time.process_time() - start_cpu     # below wall_s: waits for a core
    return json_value(record)


def _run_and_store(loaded, point, directory: Path) -> dict:
    """Run one point and write its traces when the case keeps them (the record is stored
    by the caller, after the traces: a stored record means the point is complete)."""
    def keep(record, trace):
        write_trace_file(directory, record["point_id"], trace)
        record["trace_file"] = f"{record['point_id']}.trace.npz"
    return run_point(loaded, point, keep)


def _ignore_sigint() -> None:
    """In a worker: Ctrl-C is the parent's business (see the module docstring)."""
    if threading.current_thread() is threading.main_thread() \
            and signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextmanager
def _sigint_ignored():
    """SIGINT ignored in this process for the duration (main thread only; elsewhere a
    no-op); processes started meanwhile inherit the ignored SIGINT."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


_WARM = False


def _warm_worker(loaded, point) -> None:
    """Load the kernels and this point's wheel and rail models into the worker once, so
    that the children it forks inherit them instead of each loading them again."""
    global _WARM
    try:
        if not _WARM:
            warmup()
            _WARM = True
    except Exception:            # the point itself (in its child) will report the problem
        pass
    _prepare_data(loaded, [point])


def _die_with_parent() -> None:
    """Linux: this (forked) process gets SIGKILL when the thread that forked it ends."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)          # PR_SET_PDEATHSIG
    except (OSError, AttributeError):                   # not Linux: best effort
        pass


def _wait_or_kill(pid: int, deadline: float) -> tuple[int, bool]:
    """Wait for child ``pid`` until ``deadline`` (time.perf_counter() [s]), SIGKILL it
    then; returns (its wait status, whether it was killed). Wakes up as soon as the child
    ends (a pidfd on Linux, else polling every 20 ms)."""
    try:
        fd = os.pidfd_open(pid)
    except (AttributeError, OSError):
        fd = None
    try:
        while True:
            try:
                done, status = os.waitpid(pid, os.WNOHANG)
            except ChildProcessError:   # reaped by someone else: the point file tells
                return 0, False
            if done:
                return status, False
            left = deadline - time.perf_counter()
            if left <= 0:
                os.kill(pid, signal.SIGKILL)
                return os.waitpid(pid, 0)[1], True
            if fd is not None:
                select.select([fd], [], [], left)
            else:
                time.sleep(min(0.02, left))
    finally:
        if fd is not None:
            os.close(fd)


def _run_with_timeout(loaded, point, directory: Path, timeout_s: float) -> dict:
    """Run one point in a forked child, killed if it runs longer than ``timeout_s`` [s]
    (see the module docstring); returns the point's record."""
    _warm_worker(loaded, point)
    parent = os.getpid()
    handover = directory / f".{point.point_id}.child-{parent}.tmp"     # the child's record
    start = time.perf_counter()
    with warnings.catch_warnings():     # Python >= 3.12 warns about fork in a threaded
        warnings.simplefilter("ignore", DeprecationWarning)   # process; the child only
        pid = os.fork()                 # computes and writes its files, then _exits
    if pid == 0:                        # the child: never returns
        code = 1
        try:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            _die_with_parent()
            if os.getppid() == parent:
                write_point_file(handover, _run_and_store(loaded, point, directory))
                code = 0
        except BaseException:
            pass
        finally:
            os._exit(code)
    try:
        status, killed = _wait_or_kill(pid, start + timeout_s)
    except BaseException:               # interrupted while waiting: no orphan computing
        try:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        except (ProcessLookupError, ChildProcessError):
            pass
        raise
    wall_s = time.perf_counter() - start
    if os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0:   # finished, maybe just
        try:                                                     # before the deadline
            return json.loads(handover.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            reason = "the point's process ended without storing its result"
        finally:
            handover.unlink(missing_ok=True)
    elif killed:
        reason = f"timeout: point exceeded {timeout_s:g} s"
    elif os.WIFSIGNALED(status):
        reason = f"the point's process died of {signal.Signals(os.WTERMSIG(status)).name}"
    else:
        reason = f"the point's process failed (exit code {os.WEXITSTATUS(status)})"
    handover.unlink(missing_ok=True)
    record = new_record(point)
    record["reason"], record["wall_s"] = reason, wall_s
    return json_value(record)


_SHARDS: dict[tuple[str, str], ShardWriter] = {}     # (directory, sweep run) -> this process's


@cache
def _one_blas_thread() -> None:
    """Limit this process's BLAS (OpenBLAS) to one thread, once: a point's linear algebra
    (the CEA's eigenvalue problems of a few hundred states) gains nothing from a second
    thread, and OpenBLAS's idle threads spin between calls, so a sweep run in the parent
    (one worker) took half as much CPU again as it needs. Loky's workers start with one
    thread already (joblib's environment), Dask's too (:func:`_backend`); the limit is
    set at run time because the library is loaded before the first point."""
    threadpool_limits(limits=1, user_api="blas")


def _shard(directory: str, run: str) -> ShardWriter:
    """This process's shard for sweep run ``run`` (one file per worker and run)."""
    key = (directory, run)
    if key not in _SHARDS:
        for old in [k for k in _SHARDS if k[0] == directory]:   # an earlier run's: done
            _SHARDS.pop(old).close()
        _SHARDS[key] = ShardWriter(Path(directory), run)
    return _SHARDS[key]


def _work(loaded, points, directory: str, run: str, timeout_s: float | None = None,
          parent_pid: int | None = None) -> list[dict]:
    """Worker: run a chunk of points one by one (each in a child with a deadline when
    ``timeout_s`` is given), append each record to this worker's shard as soon as the
    point is done, flush the shard to the disk at the end of the chunk and return the
    records. The case (``loaded``) comes once per chunk, not once per point."""
    _one_blas_thread()
    if parent_pid is not None and os.getpid() != parent_pid:
        _ignore_sigint()
    shard = _shard(directory, run)
    records = []
    try:
        for point in points:
            if timeout_s is not None:
                record = _run_with_timeout(loaded, point, Path(directory), timeout_s)
            else:
                record = _run_and_store(loaded, point, Path(directory))
            shard.append(record)
            records.append(record)
    finally:
        if records:
            shard.sync()
    return records


@dataclass
class SweepSummary:
    total: int
    skipped: int
    ran: int
    counts: dict
    wall_s: float
    interrupted: bool = False
    stored: int = 0                 # points of the plan in the results file at the end
    other_code: int = 0             # points kept from the results file, computed by other code
    workers: int = 0                # worker processes used (at most one per point to run)
    replaced: str | None = None     # the case whose results file this sweep replaced (force)
    statuses: dict = field(default_factory=dict)   # status -> points of the plan stored
    first_failure: str = ""         # the reason of the first failed point of the plan
    store_s: float = 0.0            # parent: gathering the records, writing the results file
    writes: int = 0                 # times the results file was written
    point_s: float = 0.0            # summed wall time of the points run (in the workers)
    cpu_s: float = 0.0              # their CPU time (less than point_s on a busy machine)
    cea_s: float = 0.0              # of which the CEA
    td_s: float = 0.0               # and the time-domain kernel
    tasks: int = 0                  # chunks of points handed out
    dispatched: int = 0
    received: int = 0
    max_in_flight: int = 0          # chunks handed out and not yet back, at most

    @property
    def all_failed(self) -> bool:
        """Every point of the plan is stored, and stored as failed."""
        return self.stored == self.total > 0 and self.statuses.get("failed", 0) == self.stored


class SweepLock:
    """An exclusive lock on a results file for the duration of a sweep."""

    def __init__(self, output: Path):
        self.path = output.with_name(output.name + ".lock")
        self.fd = None

    def __enter__(self):
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise write_error(self.path.with_suffix(""), exc, "creating its lock file") from None
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(self.fd)
            self.fd = None
            raise CaseError.single(str(self.path.with_suffix("")), "another sweep is writing it: "
                                   "wait for it or choose another output") from None
        os.write(self.fd, str(os.getpid()).encode())
        return self

    def __exit__(self, *exc):
        if self.fd is not None:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.path.unlink(missing_ok=True)


def warmup() -> float:
    """Compile (or load from the cache) every Numba kernel in this process [s]."""
    start = time.perf_counter()
    patch = ContactPatch(4e-3, 3e-3, 2e4, 8e10, 0.28)
    law = FrictionLaw("falling", 0.45)
    creep_forces("fastsim", patch, 0.0, 0.05, 0.1, law, 2.8, FastsimGrid(4, 4))
    creep_forces("polach", patch, 0.0, 0.05, 0.1, law, 2.8)
    transient = TransientFastsim(FastsimGrid(4, 4), law, 2.8, 4e-3)
    transient.step(patch, 0.0, 0.05, 0.1, 5e-6)
    transient.settle(patch, 0.0, 0.05, 0.1, 5e-6, rolled_lengths=0.1)
    n, nc = 2, 1
    grid = FastsimGrid(4, 4)
    packed = (grid.yn, grid.x0n, grid.xn, grid.wn, grid.shape, float(grid.shape_integral))
    contact = np.zeros((nc, layout.N_CONTACT_COLS))
    contact[0, [layout.COL_DELTA0, layout.COL_C_H, layout.COL_F30, layout.COL_ETA0, layout.COL_A0,
                layout.COL_B0, layout.COL_G, layout.COL_V0]] = (1e-5, 1e10, 1e4, 0.05, 4e-3, 3e-3,
                                                              8e10, 2.8)
    law_row = np.array([[0.0, 4.0, 4.0, 1.5]])          # steady FASTSIM, C11, C22, C23
    friction = np.concatenate(([float(law.code)], law.curve))   # as simulate() packs it
    spec = np.array([[1e-3, 0.0]])                      # lattice spacing, elliptic bound
    args = (np.ones(n) * 3e3, np.full(n, 0.01), np.zeros((3 * nc, n)), np.zeros((3 * nc, n)),
            np.zeros((3 * nc, n)), contact, law_row, friction, packed, spec,
            np.zeros((nc, 2, 4, 4)), np.zeros((nc, 4, 4)), np.zeros((nc, transient.memory.size)))
    kernel.contact_forces(np.zeros(n), np.zeros(n), *args[2:3], *args[5:9], np.zeros((4, 4, 3)),
                          np.zeros(3 * nc), np.zeros((nc, layout.N_AUX)))   # simulate's f0
    traces = np.zeros((3, layout.trace_width(nc)))
    perturb = np.zeros(layout.N_PERTURB)
    stop = np.zeros(layout.N_STOP)                      # the early-stop rule, compiled too
    stop[layout.STOP_RULE] = 1.0
    for column, value in STOP_SETTINGS.items():
        stop[column] = value
    absorbers = (np.zeros((1, n)), np.array([[1e6, 10.0, 1.0, n - 1.0]]))   # k, c, 1/sqrt(m), i
    for extra in ((), absorbers):          # without and with tuned wheel absorbers
        kernel.integrate(*args, 5e-6, 2, 1, perturb, False, 10.0, traces, stop, *extra)
        kernel.integrate_exact_modal(np.zeros((n, 2, 2)), np.zeros((n, 2)), np.zeros((n, 2)),
                                     *args[2:], 5e-6, 2, 1, perturb, 10.0, traces, stop, *extra)
    return time.perf_counter() - start


COMPILING_NOTICE = ("compiling the Numba kernels: once after an install or a change of the "
                    "code, a minute or more; later runs load them from their cache")


def warmup_saying_so(say: bool, loaded=None, points=(), after_s: float = 2.0) -> float:
    """``warmup`` and ``warm_exact_transient(loaded, points)`` [s], with
    ``COMPILING_NOTICE`` on stderr if they have not finished after ``after_s`` (loading the
    cache takes well under a second, compiling about a minute, and until the progress bar
    appears a first sweep would otherwise look stuck). say: False keeps it quiet."""
    timer = threading.Timer(after_s, lambda: print(COMPILING_NOTICE, file=sys.stderr,
                                                   flush=True))
    timer.daemon = True
    if say:
        timer.start()
    try:
        seconds = warmup()
        warm_exact_transient(loaded, points)
        return seconds
    finally:
        timer.cancel()


def warm_exact_transient(loaded, points) -> None:
    """Compile the integrators' exact-transient variant (or load it from the cache) in this
    process when one of ``points`` uses ``creep_force.law: exact-transient``: a few steps
    of the first such point (the kernels' exact argument is packed from a point's model,
    which :func:`warmup` does not have). A point that fails here fails again, with its
    reason, when it runs."""
    for point in points:
        case = point.case
        if case.creep_force.law == "exact-transient" and case.analysis.time_domain.enabled:
            try:
                simulate(build_point_model(loaded, case), case,
                         duration=2 * case.analysis.time_domain.dt_s)
            except Exception:        # the point reports it when it runs
                pass
            return


def longest_first(points, stored: dict) -> list:
    """The points in the order they are handed out to the workers: the longest expected
    first, so that no worker runs alone at the end. The expected wall time of a point is
    what its stored record took (a rerun), else its simulated time times its contact
    points (the transient creep law costs per contact point); the early stop makes the
    rest unknown before the point runs. Equal estimates keep the plan's order."""
    def expected_s(point) -> float:
        record = stored.get(point.point_id) or {}
        if record.get("wall_s"):
            return float(record["wall_s"])
        td = point.case.analysis.time_domain
        return td.duration_s * point.case.contact.n_points if td.enabled else 0.0
    return sorted(points, key=expected_s, reverse=True)


def _prepare_data(loaded, points) -> None:
    """Generate the wheel modes and fit the rail once, here, before the workers start
    (they then read the disk cache instead of all computing it at once)."""
    seen = set()
    for p in points:
        key = (p.case.wheel.modes_file, p.case.wheel.geometry_file, p.case.rail.modes_file)
        if key in seen:
            continue
        seen.add(key)
        try:
            wheel = wheel_modes(loaded, p.case)
            rail_modes(loaded, p.case)
            if p.case.analysis.time_domain.enabled:
                point_acoustics(loaded, p.case, wheel)      # the FE wheel for the sound
        except Exception:        # the point itself will report the problem
            pass


SCHEDULER_TIMEOUT_S = 10


@contextmanager
def _backend(name: str, jobs: int, scheduler: str | None):
    """The joblib backend: loky processes here, or a Dask cluster (the scheduler at
    ``scheduler``, or a LocalCluster of ``jobs`` single-threaded workers), with the
    workers' BLAS, OpenMP and Numba threads pinned to 1."""
    if name == "loky":
        yield {"n_jobs": jobs, "backend": "loky"}
        return
    import dask                 # only here: dask takes seconds to import, loky sweeps never need it
    from dask.distributed import Client, LocalCluster
    environ = {**dask.config.get("distributed.nanny.pre-spawn-environ"), "OMP_NUM_THREADS": 1,
               "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1, "NUMBA_NUM_THREADS": 1}
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        cluster = None
        if not scheduler:       # its workers inherit an ignored SIGINT (module docstring);
            with _sigint_ignored():     # Ctrl-C waits until the cluster has started
                cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
        try:
            client = Client(scheduler or cluster, timeout=SCHEDULER_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise CaseError.single(f"--scheduler {scheduler}", f"cannot reach the Dask scheduler "
                                   f"in {SCHEDULER_TIMEOUT_S} s ({reason})") from None
        try:
            with parallel_config(backend="dask"):
                yield {"n_jobs": -1}
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def _check_output(output: Path, plan, force: bool) -> str | None:
    """Refuse an output that squeal did not write, or (without ``force``) that holds the
    results of another case; returns that other case's name when it is to be replaced."""
    name = results_case(output)
    if name is None or name == plan.loaded.name:
        return None
    if not force:
        raise CaseError.single(str(output), f"holds the results of case '{name}', not "
                                            f"'{plan.loaded.name}': choose another output, or "
                                            f"add --force to replace them")
    return name


def _remove_leftovers(output: Path) -> None:
    """Temporary files of an earlier sweep on ``output`` that was killed (the lock is held)."""
    candidates = [output.with_name(output.name + ".tmp"),
                  *output.parent.glob(f".{glob.escape(output.name)}.*.tmp")]
    directory = point_dir(output)
    if directory.is_dir():
        candidates += [p for p in directory.iterdir() if ".tmp" in p.name]
    for path in candidates:
        try:
            path.unlink()
        except FileNotFoundError:
            pass
        except OSError as exc:
            raise write_error(path, exc, "removing a temporary file of an earlier sweep") from None


def _postfix(counts: dict) -> dict:
    """The progress bar's counts: squeal, diverged and failed points so far."""
    return {k: counts.get(k, 0) for k in ("squeal", "diverged", "failed")}


def _statuses(plan, table: ResultsTable) -> tuple[dict, str]:
    """(status -> points of the plan stored, the reason of the first failed one)."""
    counts: dict[str, int] = {}
    first = ""
    for p in plan.points:
        record = table.stored(p.point_id)
        if record is not None:
            counts[record["status"]] = counts.get(record["status"], 0) + 1
            if record["status"] == "failed" and not first:
                first = table.reason(p.point_id)
    return counts, first


def _stored_table(directory: Path) -> ResultsTable:
    """The rows of every record stored in ``directory`` (the latest of each point)."""
    table = ResultsTable()
    for record in iter_point_records(directory):
        table.add(record)
    return table


def rebuild_results(plan, output: Path, force: bool = False) -> tuple[int, int]:
    """Write ``output`` again from the point records of ``plan`` (under the sweep lock);
    returns (points stored, points planned). Refuses, unless ``force``, to drop points
    the results file holds that are not points of this plan (a --set that changed the
    point ids would otherwise empty a complete results file)."""
    with SweepLock(output):
        _check_output(output, plan, force)
        table = _stored_table(point_dir(output))
        wanted = {p.point_id for p in plan.points}
        kept = {pid for pid in wanted if pid in table}
        held = stored_point_ids(output)
        dropped = held - kept
        if dropped and not force:
            raise CaseError.single(str(output), f"--rebuild would keep {len(held & kept)} of the "
                                                f"{len(held)} points it holds: the others are not "
                                                f"points of this plan (did --set change the point "
                                                f"ids?); add --force to rebuild it anyway")
        _remove_leftovers(output)
        table.write(output, plan, wanted)
    return len(kept), len(plan.points)


CHUNK_POINTS = 64           # CEA-only points in one task at most
CHUNKS_PER_WORKER = 8       # tasks per worker at least (the load balance at the end)
WRITE_INTERVAL_S = 5.0      # the results file is written at most this often during a sweep,
WRITE_SHARE = 0.02          # and at most this share of the time (a large file takes long)


def chunks(points, workers: int) -> list[list]:
    """The tasks of a sweep: the points (in the order they are handed out) in chunks. A
    point with a time-domain run (seconds) is a task of its own; CEA-only points (tens of
    milliseconds) go in chunks of up to :data:`CHUNK_POINTS`, small enough to give every
    worker :data:`CHUNKS_PER_WORKER` tasks at least."""
    size = max(1, min(CHUNK_POINTS, len(points) // (CHUNKS_PER_WORKER * max(workers, 1))))
    out, current = [], []
    for p in points:
        if p.case.analysis.time_domain.enabled:
            out.append([p])
            continue
        current.append(p)
        if len(current) >= size:
            out.append(current)
            current = []
    if current:
        out.append(current)
    return out


class _Writer:
    """Writes the results file from the table now and then (every
    :data:`WRITE_INTERVAL_S` at most, and in at most :data:`WRITE_SHARE` of the time),
    and counts the time spent storing."""

    def __init__(self, output: Path, plan, wanted: set, table: ResultsTable):
        self.output, self.plan, self.wanted, self.table = output, plan, wanted, table
        self.store_s = 0.0
        self.writes = 0
        self.next = time.perf_counter() + WRITE_INTERVAL_S

    def write(self) -> None:
        start = time.perf_counter()
        self.table.write(self.output, self.plan, self.wanted)
        end = time.perf_counter()
        self.store_s += end - start
        self.writes += 1
        self.next = end + max(WRITE_INTERVAL_S, (end - start) / WRITE_SHARE)

    def maybe_write(self) -> None:
        if time.perf_counter() >= self.next:
            self.write()


def run_sweep(plan, output: Path, jobs: int, rerun_failed: bool = False, force: bool = False,
              progress: bool = True, backend: str = "loky", scheduler: str | None = None,
              point_timeout_s: float | None = None, observe=None) -> SweepSummary:
    """Run every point of ``plan`` not yet stored and keep ``output`` up to date; a point
    running longer than ``point_timeout_s`` [s] is stored as failed. Ctrl-C (SIGINT) stops
    the sweep cleanly: the summary says ``interrupted`` (see the module docstring).
    ``observe(points_done)`` is called as chunks of points come back (benchmarks).

    The points go to the workers in chunks (:func:`chunks`), about two chunks per worker
    handed out at a time (a Dask scheduler never holds the whole study);
    the records come back to a :class:`ResultsTable` and the results file is written from
    it every few seconds and at the end.

    Raises CaseError for an output that is not a squeal results file, or holds another
    case's results (unless ``force``), and when the disk is full or the directory
    read-only: the previous results file is then left as it was."""
    directory = point_dir(output)
    start = time.perf_counter()
    with SweepLock(output):
        replaced = _check_output(output, plan, force)
        _remove_leftovers(output)
        table = _stored_table(directory)
        wanted = {p.point_id for p in plan.points}
        todo = []
        other_code = 0                  # kept points that other code computed
        for p in plan.points:
            record = table.stored(p.point_id)
            if force or record is None or (record["status"] == "failed" and rerun_failed):
                todo.append(p)
            elif record.get("code") != code_digest():
                other_code += 1
        skipped = len(plan.points) - len(todo)
        counts: dict[str, int] = {}
        interrupted = False
        failure = None                  # a CaseError that stops the sweep (disk full, ...)
        workers = min(jobs, len(todo))
        writer = _Writer(output, plan, wanted, table)
        timing = {"point_s": 0.0, "cpu_s": 0.0, "cea_s": 0.0, "td_s": 0.0}
        flow = {"tasks": 0, "dispatched": 0, "received": 0, "max_in_flight": 0}
        if todo:
            bar = None
            known = {p.point_id: table.stored(p.point_id) for p in todo if p.point_id in table}
            tasks_of = chunks(longest_first(todo, known), workers)
            flow["tasks"] = len(tasks_of)
            run = os.urandom(4).hex()   # this run's shards

            def tasks():
                for chunk in tasks_of:
                    flow["dispatched"] += 1
                    yield delayed(_work)(plan.loaded, chunk, str(directory), run,
                                         point_timeout_s, os.getpid())
            try:
                # compile once here: the workers load the cache
                warmup_saying_so(progress, plan.loaded, todo)
                _prepare_data(plan.loaded, todo)
                bar = tqdm(total=len(todo), unit="point", disable=not progress,
                           dynamic_ncols=True)
                with _backend(backend, workers, scheduler) as options:
                    runner = Parallel(return_as="generator_unordered", batch_size=1,
                                      pre_dispatch="2*n_jobs", **options)
                    with _sigint_ignored():     # the workers start now: they inherit it
                        results = runner(tasks())
                    try:
                        for records in results:
                            flow["max_in_flight"] = max(flow["max_in_flight"],
                                                        flow["dispatched"] - flow["received"])
                            flow["received"] += 1
                            took = time.perf_counter()
                            for record in records:
                                table.add(record)
                                counts[record["status"]] = counts.get(record["status"], 0) + 1
                                timing["point_s"] += record.get("wall_s") or 0.0
                                timing["cpu_s"] += record.get("cpu_s") or 0.0
                                timing["cea_s"] += record.get("cea_wall_s") or 0.0
                                timing["td_s"] += (record.get("td") or {}).get("wall_s") or 0.0
                            writer.store_s += time.perf_counter() - took
                            bar.update(len(records))
                            bar.set_postfix(_postfix(counts), refresh=False)
                            writer.maybe_write()
                            if observe is not None:
                                observe(sum(counts.values()))
                    finally:
                        with _sigint_ignored(), warnings.catch_warnings():
                            warnings.filterwarnings(  # stopping early is what we ask for
                                "ignore", message=".*You could benefit from adjusting the input")
                            results.close()     # on an interrupt: stops the workers
            except KeyboardInterrupt:
                interrupted = True
            except CaseError as exc:
                failure = exc
            except OSError as exc:          # a worker could not store its point
                failure = write_error(directory, exc, "storing a point's result")
            finally:
                if bar is not None:
                    bar.close()
        with _sigint_ignored():         # a second Ctrl-C must not lose the results file
            if interrupted or failure is not None:      # finished points whose chunk
                for record in iter_point_records(directory):     # did not come back
                    table.add(record)
            if any(pid in table for pid in wanted) or output.exists():
                try:
                    writer.write()
                except CaseError as exc:
                    failure = failure or exc
        if failure is not None:
            raise failure
    statuses, first = _statuses(plan, table)
    return SweepSummary(len(plan.points), skipped, sum(counts.values()), counts,
                        time.perf_counter() - start, interrupted,
                        sum(1 for p in plan.points if p.point_id in table), other_code,
                        workers, replaced, statuses, first, store_s=writer.store_s,
                        writes=writer.writes, **timing, **flow)
