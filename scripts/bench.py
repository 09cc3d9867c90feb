"""Benchmarks: ``python scripts/bench.py contact`` (also ``exact``, ``cea``, ``td``,
``sweep``, and, not run by default, ``scale --points 500,2000,3000,30000 --repeat 3``:
Monte-Carlo sweeps at scale, and ``dynamics``: transient FASTSIM's dynamic error map
against exact transient theory, about 6 minutes).

Prints evaluations per second (median of repeats, one core) of each creep-force law
as the time integrator calls it: from compiled code, once per contact point and step,
with the paper's tread contact in full sliding (eta = 0.05, spin -0.07 1/m). Also the
cost growth with the FASTSIM grid and the speed-up of the kernels over their NumPy twins,
then Kalker's exact theory (``contact/exact.py``; also alone as ``bench.py exact``): a
steady solve from cold, a warm-started transient step, the cost growth with the grid and
the grid needed for 2 % force accuracy.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from squeal_cli.contact.friction import FrictionLaw  # noqa: E402
from squeal_cli.contact.hertz import shear_modulus  # noqa: E402
from squeal_cli.contact.tangential import ContactPatch, FastsimGrid, TransientFastsim  # noqa: E402
from squeal_cli.kernels.fastsim import fastsim_forces, fastsim_transient_midpoint  # noqa: E402
from squeal_cli.kernels.polach import polach_forces  # noqa: E402
from tests.reference.contact_numpy import (TransientFastsimNumpy, fastsim_numpy,  # noqa: E402
                                           polach_numpy)

G = shear_modulus(210e9, 0.28)
V0 = 10 / 3.6
PATCH = ContactPatch(4.1e-3, 3.2e-3, 25.9e3, G, 0.28)
C = PATCH.coefficients
ARGS = (PATCH.a, PATCH.b, PATCH.F3, G, C.C11, C.C22, C.C23)
FALLING = 1
CURVE = FrictionLaw("falling", 0.45, 0.4, 0.6).curve   # globals are compile-time constants


@njit  # not cached: Numba's cache of a caller keeps the kernels it was compiled with
def _loop_steady(n, a, b, F3, G, C11, C22, C23, yn, x0n, xn, wn, shape, integral, state):
    total = 0.0
    for i in range(n):
        F1, F2, M3 = fastsim_forces(a, b, F3, G, C11, C22, C23, 0.0, 0.05 + 1e-9 * i, -0.07,
                                    FALLING, CURVE, V0, yn, x0n, xn, wn, shape, integral, 1,
                                    state)
        total += F2
    return total


@njit  # not cached: Numba's cache of a caller keeps the kernels it was compiled with
def _loop_transient(n, a, b, F3, G, C11, C22, C23, yn, spacing, traction, slip, memory):
    total = 0.0
    for i in range(n):
        eta = 0.05 + 1e-9 * i
        # as the time-domain kernels call it (kernels.timedomain._transient_step): the
        # slip rates, which nothing reads there, not written
        F1, F2, M3 = fastsim_transient_midpoint(a, b, F3, 0.0, eta, a, b, F3, 0.0, eta, G,
                                                C11, C22, C23, -0.07, FALLING, CURVE, V0, yn,
                                                False, spacing, 5e-6, traction, slip, memory,
                                                False)
        total += F2
    return total


@njit  # not cached: Numba's cache of a caller keeps the kernels it was compiled with
def _loop_polach(n, a, b, F3, G, C11, C22, C23):
    total = 0.0
    for i in range(n):
        F1, F2 = polach_forces(a, b, F3, G, C11, C22, C23, 0.0, 0.05 + 1e-9 * i, -0.07,
                               FALLING, CURVE, V0, 1.0, 1.0)
        total += F2
    return total


# Transient FASTSIM's floating-point work per element and step (kernels.fastsim._patch_update,
# elliptic bound), counted from the source as written: additions, subtractions and
# multiplications (min, max, compares and selects not counted): extent 4, shape 5, part of
# the step inside 2, traction increment 9, bound and |p|^2 5, projection 2, slip 2, the four
# sums 9 (the moment's -y sum p_x w once per strip); and the square roots (shape, |p|) and
# the division (onto the bound).
ELEMENT_FLOPS = 38
ELEMENT_SQRTS = 2
ELEMENT_DIVISIONS = 1


@njit(cache=True)
def _add_chain(n, x):
    """n dependent additions: their latency (3 cycles on AMD Zen 3 and Zen 4, 4 on Intel
    since Skylake) gives the clock."""
    for _ in range(n):
        x = x + 1e-9
    return x


@njit(cache=True, fastmath={"contract"})
def _fma_throughput(x, repeats):
    """Eight independent multiply-add chains per element of x, vectorised over x: the
    core's vector multiply-add rate (2 flops each)."""
    for _ in range(repeats):
        for i in range(x.shape[0]):
            a0 = x[i]
            a1 = a0 + 0.1
            a2 = a0 + 0.2
            a3 = a0 + 0.3
            a4 = a0 + 0.4
            a5 = a0 + 0.5
            a6 = a0 + 0.6
            a7 = a0 + 0.7
            for _k in range(16):
                a0 = a0 * 0.9999 + 1e-4
                a1 = a1 * 0.9999 + 1e-4
                a2 = a2 * 0.9999 + 1e-4
                a3 = a3 * 0.9999 + 1e-4
                a4 = a4 * 0.9999 + 1e-4
                a5 = a5 * 0.9999 + 1e-4
                a6 = a6 * 0.9999 + 1e-4
                a7 = a7 * 0.9999 + 1e-4
            x[i] = 0.125 * (a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7)
    return x


@njit(cache=True, error_model="numpy")
def _sqrt_throughput(x, repeats):
    """Vectorised square roots (and an addition each) over an array in the L1 cache, each
    repeat on the previous one's results."""
    for _ in range(repeats):
        for i in range(x.shape[0]):
            x[i] = math.sqrt(x[i]) + 0.5
    return x


@njit(cache=True, error_model="numpy")
def _div_throughput(x, repeats):
    """Vectorised divisions (and an addition each) over an array in the L1 cache, each
    repeat on the previous one's results."""
    for _ in range(repeats):
        for i in range(x.shape[0]):
            x[i] = 1.5 / x[i] + 0.5
    return x


def _transient_25():
    """Transient FASTSIM 25 x 25 on the paper's tread in full sliding, rolled in, as the
    integrators call it: (grid, contact, the arguments of ``_loop_transient`` after n)."""
    grid = FastsimGrid(25, 25)
    contact = TransientFastsim(grid, FrictionLaw("falling", 0.45), V0, PATCH.a)
    args = (*ARGS, grid.yn, contact.spacing, contact.traction, contact.slip, contact.memory)
    _loop_transient(2000, *args)                              # a rolled-in patch
    return grid, contact, args


def _transient_step_us(args, steps=20_000, repeats=5) -> float:
    """The median time [us] of a step of ``_transient_25``'s patch (one core): also the
    host's speed as the sweep's kernel feels it (about 0.15 s at the defaults)."""
    return 1e6 / _rate(lambda k: _loop_transient(k, *args), steps, repeats)


def core_arithmetic(repeats=5):
    """The core's arithmetic, measured: (clock [Hz] from the add latency, vector
    multiply-add rate [flop/s], ns per vector-loop square root, ns per division)."""
    def best(func, *args):
        func(*args)
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            func(*args)
            times.append(time.perf_counter() - start)
        return statistics.median(times)
    n = 10_000_000
    clock = 3 * n / best(_add_chain, n, 0.0)          # Zen 3/4: 3 cycles per dependent add
    x = np.linspace(1.0, 2.0, 512)
    reps = 2000
    fma = 2 * 8 * 16 * len(x) * reps / best(_fma_throughput, x.copy(), reps)
    sqrt_ns = best(_sqrt_throughput, x.copy(), reps) / (len(x) * reps) * 1e9
    div_ns = best(_div_throughput, x.copy(), reps) / (len(x) * reps) * 1e9
    return clock, fma, sqrt_ns, div_ns


def _rate(func, n, repeats=5):
    func(10)  # compile / warm
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        func(n)
        rates.append(n / (time.perf_counter() - start))
    return statistics.median(rates)


def bench_contact():
    print("creep-force law evaluations per second (median of 5, one core)")
    print(f"{'law':<26}{'grid':>8}{'evals/s':>12}{'us/eval':>10}{'target':>10}")
    targets = {("fastsim", 10): 8e5, ("fastsim", 20): 2e5, ("fastsim-transient", 10): 8e5,
               ("fastsim-transient", 20): 2e5}
    results = {}
    for n in (10, 20, 40):
        grid = FastsimGrid(n, n)
        state = grid.new_state()
        count = max(2000, 4_000_000 // (n * n))
        r = _rate(lambda k: _loop_steady(k, *ARGS, grid.yn, grid.x0n, grid.xn, grid.wn, grid.shape,
                                         grid.shape_integral, state), count)
        results[("fastsim", n)] = r
        contact = TransientFastsim(grid, FrictionLaw("falling", 0.45), V0, PATCH.a)
        rt = _rate(lambda k: _loop_transient(k, *ARGS, grid.yn, contact.spacing, contact.traction,
                                             contact.slip, contact.memory), count)
        results[("fastsim-transient", n)] = rt
    rp = _rate(lambda k: _loop_polach(k, *ARGS), 5_000_000)
    results[("polach", 0)] = rp
    for (law, n), r in results.items():
        target = targets.get((law, n), 5e6 if law == "polach" else None)
        grid = f"{n}x{n}" if n else "-"
        print(f"{law:<26}{grid:>8}{r:>12.3g}{1e6 / r:>10.3f}"
              f"{(f'{target:.0e}' if target else ''):>10}")
    print("cost growth with the grid (time per evaluation relative to 10x10):")
    for law in ("fastsim", "fastsim-transient"):
        base = results[(law, 10)]
        print(f"  {law:<24}" + "  ".join(f"{n}x{n}: {base / results[(law, n)]:.1f}x"
                                         for n in (20, 40)))

    print("kernel speed-up over the NumPy twin (20x20, one evaluation from Python):")
    grid = FastsimGrid(20, 20)
    state = grid.new_state()

    def py_time(func, repeats=30):
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            func()
            times.append(time.perf_counter() - start)
        return statistics.median(times)
    t_kernel = _rate(lambda k: _loop_steady(k, *ARGS, grid.yn, grid.x0n, grid.xn, grid.wn, grid.shape,
                                            grid.shape_integral, state), 200_000)
    t_numpy = py_time(lambda: fastsim_numpy(*ARGS, 0.0, 0.05, -0.07, FALLING, 0.45, 0.4, 0.6,
                                            V0, 20, 20))
    print(f"  fastsim            {t_kernel * t_numpy:8.0f}x")
    contact = TransientFastsim(grid, FrictionLaw("falling", 0.45), V0, PATCH.a)
    twin = TransientFastsimNumpy(20, contact.slip.shape[1], contact.spacing)
    t_kernel = _rate(lambda k: _loop_transient(k, *ARGS, grid.yn, contact.spacing,
                                               contact.traction, contact.slip, contact.memory),
                     200_000)
    t_numpy = py_time(lambda: twin.step(*ARGS, 0.0, 0.05, -0.07, FALLING, 0.45, 0.4, 0.6, V0,
                                        5e-6))
    print(f"  fastsim-transient  {t_kernel * t_numpy:8.0f}x")
    t_kernel = _rate(lambda k: _loop_polach(k, *ARGS), 2_000_000)
    t_numpy = py_time(lambda: polach_numpy(*ARGS, 0.0, 0.05, -0.07, FALLING, 0.45, 0.4, 0.6, V0))
    print(f"  polach             {t_kernel * t_numpy:8.0f}x")
    bench_exact()


def _median_time(func, repeats):
    func()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _median_wall_cpu(func, repeats):
    """Medians of the wall time and of the process's CPU time [s] of func() (after one
    warm-up call): on a shared machine the CPU time leaves out the waits for a core."""
    func()
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        func()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return statistics.median(wall), statistics.median(cpu)


EXACT_CASES = {"partial slip (eta 0.002)": (0.0, 0.002, 0.0),
               "near saturation (eta 0.004, spin 0.5)": (0.0, 0.004, 0.5),
               "saturated (eta 0.01)": (0.0, 0.01, 0.0),
               "full sliding (eta 0.05, spin -0.07)": (0.0, 0.05, -0.07)}


def _kernel_step_ms(contact, memory, creep, dt, tol, steps) -> tuple[float, float]:
    """Median wall time [ms] and mean GMRES iterations of ``kernels.exact.transient_step``
    called directly (no Python wrapper: the time domain's way) over ``steps`` steps from a
    copy of the memory ``memory`` (``TransientExact.snapshot`` of ``contact``) at
    tolerance tol: the steps the wrapper was timed on, at tol = contact.tol."""
    import squeal_cli.contact.exact as ex
    from squeal_cli.kernels import exact as kx
    x, y, dx, dy, spectra, previous, inverse, diag, upstream = contact.operands(PATCH, dt)
    law, mu_patch = ex._law(contact.friction, contact.V0, creep[0], creep[1])
    traction, mu_memory, increment = (m.copy() for m in memory)
    n = contact.n
    out = (np.zeros((n, n)), np.zeros((2, n, n)), np.zeros((n, n)), np.zeros((n, n), np.int64))
    times, linear = [], []
    for _ in range(steps):
        start = time.perf_counter()
        result = kx.transient_step(x, y, dx, dy, PATCH.a, PATCH.b, PATCH.F3, *creep,
                                   contact.V0 * dt, contact.V0, spectra, previous, inverse,
                                   diag, upstream, law, mu_patch, contact.friction.curve,
                                   contact.regularisation_m, tol, contact.max_newton,
                                   contact.max_linear, traction, mu_memory, increment, *out)
        times.append(time.perf_counter() - start)
        linear.append(result[4])
    return statistics.median(times) * 1e3, statistics.mean(linear)


def bench_exact():
    """Kalker's exact theory on the paper's tread patch, Coulomb friction mu = 0.45."""
    import squeal_cli.contact.exact as ex
    from squeal_cli.analysis.timedomain import EXACT_TOLERANCE
    from squeal_cli.contact.exact import TransientExact, steady_rolling
    coulomb = FrictionLaw("constant", 0.45)
    print("exact theory, steady solve on 32x32 from cold (zero tractions; influence "
          "coefficients cached), median of 9, one core; target <= 5 ms")
    print(f"{'case':<40}{'ms':>8}{'cpu ms':>8}{'newton':>8}{'gmres':>7}{'adhesion':>10}")
    for name, creep in EXACT_CASES.items():
        t, cpu = _median_wall_cpu(lambda: steady_rolling(PATCH, *creep, coulomb, V0, n=32), 9)
        s = steady_rolling(PATCH, *creep, coulomb, V0, n=32)
        print(f"{name:<40}{t * 1e3:8.2f}{cpu * 1e3:8.2f}{s.iterations:8d}"
              f"{s.linear_iterations:7d}{s.adhesion_fraction:10.3f}")

    def with_coefficients():
        for cached in (ex._kernel_spectra, ex._spectra, ex._steady_spectra, ex._periodic_inverse):
            cached.cache_clear()
        steady_rolling(PATCH, 0.0, 0.004, 0.5, coulomb, V0, n=32)
    print(f"  the same near saturation including the influence coefficients: "
          f"{_median_time(with_coefficients, 9) * 1e3:.2f} ms")

    print("exact theory, one transient step on 32x32 warm-started from the previous step "
          "(rolled into steady state first), median over a patch length; target <= 1 ms")
    print(f"{'case':<40}{'dq/dx':>7}{'ms':>8}{'cpu ms':>8}{'gmres/step':>12}")
    dx = 2 * PATCH.a / 32
    for name in ("near saturation (eta 0.004, spin 0.5)", "full sliding (eta 0.05, spin -0.07)"):
        creep = EXACT_CASES[name]
        for ratio in (1.0, 0.05):
            contact = TransientExact(coulomb, V0, PATCH.a, PATCH.b, n=32)
            dt = ratio * dx / V0
            for _ in range(int(2 * 32 / ratio)):
                contact.step(PATCH, *creep, dt)
            settled = contact.snapshot()
            steps = int(32 / ratio) if ratio >= 0.5 else 64
            times, cpu, linear = [], [], []
            for _ in range(steps):
                start, start_cpu = time.perf_counter(), time.process_time()
                s = contact.step(PATCH, *creep, dt)
                times.append(time.perf_counter() - start)
                cpu.append(time.process_time() - start_cpu)
                linear.append(s.linear_iterations)
            print(f"{name:<40}{ratio:7.2f}{statistics.median(times) * 1e3:8.2f}"
                  f"{statistics.median(cpu) * 1e3:8.2f}{statistics.mean(linear):12.1f}")
            for tol in (contact.tol, EXACT_TOLERANCE):
                ms, gmres = _kernel_step_ms(contact, settled, creep, dt, tol, steps)
                print(f"  the compiled step alone, as the time domain calls it, tolerance "
                      f"{tol:.0e}: {ms:.2f} ms, {gmres:.1f} GMRES per step")

    print("exact theory, cost growth with the grid (steady, near saturation; median of 3)")
    base = None
    for n in (16, 32, 64, 128):
        t = _median_time(lambda: steady_rolling(PATCH, 0.0, 0.004, 0.5, coulomb, V0, n=n), 3)
        base = base or t
        print(f"  {n:>3}x{n:<3} {t * 1e3:9.1f} ms  {t / base:6.1f}x  (elements x{(n / 16) ** 2:.0f})")

    print("exact theory, grid for 2 % force accuracy (reference: Richardson extrapolation "
          "of 64 and 128)")
    grids = (8, 12, 16, 24, 32, 48, 64)
    for name, creep in EXACT_CASES.items():
        f = {n: np.hypot(*(lambda s: (s.F1, s.F2))(steady_rolling(PATCH, *creep, coulomb, V0,
                                                                  n=n)))
             for n in (*grids, 128)}
        reference = 2 * f[128] - f[64]
        errors = {n: abs(f[n] / reference - 1) for n in grids}
        enough = next((n for n in grids if all(errors[m] <= 0.02 for m in grids if m >= n)), None)
        cost = _median_time(lambda: steady_rolling(PATCH, *creep, coulomb, V0, n=enough), 5) \
            if enough else float("nan")
        print(f"  {name:<40} errors " + " ".join(f"{n}:{100 * e:.1f}%" for n, e in errors.items())
              + f"  -> {enough}x{enough}, {cost * 1e3:.2f} ms")


def bench_cea():
    """Time per point of the complex eigenvalue analysis, split into assembly,
    linearisation and eigen-solution (wheel and rail data cached beforehand)."""
    from squeal_cli.analysis.cea import feedback_matrix, linearise_contact
    from squeal_cli.analysis.model import build_point_model
    from squeal_cli.config import load_case
    from squeal_cli.plan import build_plan
    root = Path(__file__).resolve().parent.parent / "configs" / "cases"
    print("CEA per point (median of 7, one core); target <= 20 ms for about 300 states")
    print(f"{'model':<34}{'states':>7}{'assembly':>11}{'linearise':>11}{'eigen':>9}{'total':>9}")
    for name, file, pick in (("one contact (case a)", "paper_case_a.yaml", 16),
                             ("two contacts (case b)", "paper_case_b.yaml", 100)):
        plan = build_plan(load_case(root / file))
        point = plan.points[pick]
        build_point_model(plan.loaded, point.case)            # fill the data caches
        times = {"assembly": [], "linearise": [], "eigen": []}
        for _ in range(7):
            t0 = time.perf_counter()
            model = build_point_model(plan.loaded, point.case)
            A, B = model.coupled.matrices()
            t1 = time.perf_counter()
            lins = [linearise_contact(model, c, point.case.creep_force.law) for c in model.contacts]
            gamma = feedback_matrix(model, lins)
            t2 = time.perf_counter()
            np.linalg.eig(A + B @ gamma)
            t3 = time.perf_counter()
            times["assembly"].append(t1 - t0)
            times["linearise"].append(t2 - t1)
            times["eigen"].append(t3 - t2)
        med = {k: statistics.median(v) * 1e3 for k, v in times.items()}
        print(f"{name:<34}{A.shape[0]:>7}{med['assembly']:>9.2f}ms{med['linearise']:>9.2f}ms"
              f"{med['eigen']:>7.2f}ms{sum(med.values()):>7.2f}ms")


def bench_td():
    """Simulated seconds per wall-clock second of the time-domain kernel, per model,
    creep-force law and integrator (compiled beforehand; median of 3 runs of 0.1 s), and
    the speed-up over a plain SciPy solve_ivp implementation of the same equations
    (Polach, RK45; median of 3 runs of 5 ms), in this run."""
    from scipy.integrate import solve_ivp

    import squeal_cli.analysis.timedomain as td
    from squeal_cli.analysis.model import build_point_model
    from squeal_cli.config import load_case
    from squeal_cli.plan import build_plan
    from tests.reference.timedomain_numpy import polach_rhs
    root = Path(__file__).resolve().parent.parent / "configs" / "cases"
    repeats, span = 3, 0.1
    print("time domain: simulated s per wall s, median of 3 (one core, 0.1 s simulated, "
          "dt 5e-6 s, FASTSIM 25x25); in brackets us per step")
    print(f"{'model':<22}{'law':<20}{'rk4':>16}{'exact-modal':>18}")
    captured = {}
    kernel_rates = {}
    for name, file, pick in (("one contact (a)", "paper_case_a.yaml", 16),
                             ("two contacts (b)", "paper_case_b.yaml", 100)):
        for law in ("polach", "fastsim", "fastsim-transient"):
            rates = []
            for integrator in ("rk4", "exact-modal"):
                plan = build_plan(load_case(root / file, {
                    "creep_force.law": (law, law), "analysis.time_domain.stop": ("full", "full"),
                    "analysis.time_domain.integrator": (integrator, integrator)}))
                p = plan.points[pick]
                model = build_point_model(plan.loaded, p.case)
                td.simulate(model, p.case, duration=0.002)               # compile
                original = td.kernel.integrate
                if law == "polach" and integrator == "rk4" and name not in captured:
                    def spy(*args, _orig=original, _name=name):
                        captured[_name] = args
                        return _orig(*args)
                    td.kernel.integrate = spy
                walls = []
                for _ in range(repeats):
                    walls.append(td.simulate(model, p.case, duration=span).wall_s)
                    td.kernel.integrate = original
                wall = statistics.median(walls)
                rates.append((span / wall, wall / (span / p.case.analysis.time_domain.dt_s) * 1e6))
                kernel_rates[(name, law, integrator)] = span / wall
            print(f"{name:<22}{law:<20}" + "".join(f"{r:>9.2f} ({us:4.1f})" for r, us in rates))
    print("SciPy solve_ivp (RK45, rtol 1e-6) on the same equations, Polach "
          "(tests/reference/timedomain_numpy.polach_rhs):")
    for name, args in captured.items():
        omega, zeta, Crel, _, _, contact, law, friction = args[:8]
        perturb = args[16]
        rhs = polach_rhs(omega, zeta, Crel, contact, law[:, 1:], friction, perturb)
        n = len(omega)

        def f(t, y):
            dq, ddq = rhs(t, y[:n], y[n:])
            return np.concatenate([dq, ddq])
        scipy_span = 0.005
        walls = []
        for _ in range(repeats):
            start = time.perf_counter()
            sol = solve_ivp(f, (0.0, scipy_span), np.zeros(2 * n), method="RK45", rtol=1e-6,
                            atol=1e-12, max_step=5e-5)
            walls.append(time.perf_counter() - start)
        scipy_rate = scipy_span / statistics.median(walls)
        rk4 = kernel_rates[(name, "polach", "rk4")]
        exact = kernel_rates[(name, "polach", "exact-modal")]
        print(f"  {name:<20} scipy {scipy_rate:.4f} sim-s/s ({sol.nfev} right-hand sides, "
              f"{len(sol.t) - 1} steps); kernel RK4 {rk4:.2f}: {rk4 / scipy_rate:.0f} times faster; "
              f"exact-modal {exact:.2f}: {exact / scipy_rate:.0f} times")
    transient_arithmetic()
    bench_td_exact(root)


def bench_td_exact(root, repeats=3, span=0.02):
    """exact-transient in the time domain (Kalker's exact theory, its memory advanced once
    per step): simulated s per wall s and ms per step, per model, grid (exact_grid, the
    patch on exact_grid / exact_capacity elements per axis) and integrator, median of
    ``repeats`` runs of ``span`` s after a compiling run; with the solver's mean Newton
    and GMRES iterations per step and contact, and the set-up time of a run (mostly the
    roll-in that settles each patch's memory)."""
    import squeal_cli.analysis.timedomain as td
    from squeal_cli.analysis.model import build_point_model
    from squeal_cli.config import load_case
    from squeal_cli.plan import build_plan
    print(f"exact-transient: simulated s per wall s, median of {repeats} (one core, {span} s "
          f"simulated, dt 5e-6 s, capacity 1.3); in brackets ms per step")
    print(f"{'model':<22}{'grid':>6}{'rk4':>18}{'exact-modal':>18}{'Newton/GMRES per step':>24}"
          f"{'set-up':>9}")
    for name, file, pick, grids in (("one contact (a)", "paper_case_a.yaml", 16, (12, 32, 64)),
                                    ("two contacts (b)", "paper_case_b.yaml", 100, (12, 32))):
        for n in grids:
            cells, iterations, setup = [], "", 0.0
            for integrator in ("rk4", "exact-modal"):
                plan = build_plan(load_case(root / file, {
                    "creep_force.law": ("exact-transient", "exact-transient"),
                    "creep_force.exact_grid": (n, str(n)),
                    "analysis.time_domain.stop": ("full", "full"),
                    "analysis.time_domain.integrator": (integrator, integrator)}))
                p = plan.points[pick]
                model = build_point_model(plan.loaded, p.case)
                td.simulate(model, p.case, duration=0.001)               # compile
                walls = []
                for _ in range(repeats):
                    captured = {}
                    original = td.kernel.integrate if integrator == "rk4" else \
                        td.kernel.integrate_exact_modal

                    def spy(*args, _orig=original, _captured=captured):
                        _captured["exact"] = args[-1]
                        return _orig(*args)
                    setattr(td.kernel, original.__name__, spy)
                    start = time.perf_counter()
                    try:
                        trace = td.simulate(model, p.case, duration=span)
                    finally:
                        setattr(td.kernel, original.__name__, original)
                    setup = time.perf_counter() - start - trace.wall_s
                    walls.append(trace.wall_s)
                stats = captured["exact"][-1]
                steps = stats[:, 0].sum()
                iterations = (f"{stats[:, 1].sum() / steps:.2f} / "
                              f"{stats[:, 2].sum() / steps:.2f}")
                wall = statistics.median(walls)
                cells.append(f"{span / wall:>9.4f} ({wall / (span / 5e-6) * 1e3:5.2f})")
            print(f"{name:<22}{n:>6}" + "".join(f"{c:>18}" for c in cells)
                  + f"{iterations:>24}{setup:>8.1f}s")


def transient_arithmetic(rounds=5):
    """Transient FASTSIM (25 x 25, the paper's tread in full sliding, as the integrators
    call it once per contact and step) against the core's arithmetic: elements per step,
    time per element, the achieved flop rate as a fraction of the core's peak, and the
    arithmetic limit of an element: the slower of its flops at the measured vector
    multiply-add rate and its square roots and division at their vector-loop rate.

    The core's rates and the kernel are measured back to back in each of ``rounds``
    rounds and the ratio taken per round (this shared host's speed drifts by 1.5 times
    within minutes, and a limit measured at one speed and a kernel at another made the
    ratio wander between 2.2 and 3.2); the round with the median ratio is printed, with
    the range over the rounds."""
    from llvmlite import binding

    from squeal_cli.kernels.fastsim import VECTOR_BLOCK
    grid, contact, args = _transient_25()
    ranges = contact.memory[3:3 + 2 * grid.n_strips].reshape(-1, 2)
    counts = ranges[:, 1] - ranges[:, 0] + 1
    elements = int(np.sum(counts))
    lanes = int(np.sum(np.ceil(counts / VECTOR_BLOCK) * VECTOR_BLOCK))
    measured = []
    for _ in range(rounds):
        clock, fma, sqrt_ns, div_ns = core_arithmetic(repeats=3)
        step_us = _transient_step_us(args, 40_000, repeats=3)
        element_ns = step_us * 1e3 / elements
        flops_ns = ELEMENT_FLOPS / fma * 1e9
        roots_ns = ELEMENT_SQRTS * sqrt_ns + ELEMENT_DIVISIONS * div_ns   # one unit does both
        limit_ns = max(flops_ns, roots_ns)
        measured.append((element_ns / limit_ns, clock, fma, sqrt_ns, div_ns, step_us,
                         element_ns, flops_ns, roots_ns, limit_ns))
    measured.sort()
    ratio, clock, fma, sqrt_ns, div_ns, step_us, element_ns, flops_ns, roots_ns, limit_ns = \
        measured[len(measured) // 2]
    achieved = ELEMENT_FLOPS * elements / (step_us * 1e-6)
    bound = "square roots and division" if roots_ns > flops_ns else "multiply-adds"
    print(f"core ({binding.get_host_cpu_name()}, as LLVM names it; the round of median ratio "
          f"of {rounds}): clock {clock / 1e9:.2f} GHz "
          f"(from the latency of dependent additions, 3 cycles on AMD Zen 3 and 4), nominal "
          f"peak {16 * clock / 1e9:.0f} Gflop/s (two 256-bit FMA pipes), measured vector multiply-add {fma / 1e9:.1f} Gflop/s; vector loop: "
          f"sqrt {sqrt_ns:.2f} ns, division {div_ns:.2f} ns per element")
    print(f"transient FASTSIM 25x25: {step_us:.2f} us per step, {elements} elements touching "
          f"the patch ({lanes} updated in whole blocks of {VECTOR_BLOCK}), "
          f"{element_ns:.2f} ns per touching element ({ELEMENT_FLOPS} flops, "
          f"{ELEMENT_SQRTS} sqrt, {ELEMENT_DIVISIONS} division each): "
          f"{achieved / 1e9:.2f} Gflop/s, {achieved / (16 * clock) * 100:.1f} % of the nominal "
          f"peak; arithmetic limit {limit_ns:.2f} ns per element ({bound}: flops "
          f"{flops_ns:.2f}, sqrt and division {roots_ns:.2f} ns), achieved {ratio:.2f} "
          f"times that (rounds: {measured[0][0]:.2f}-{measured[-1][0]:.2f})")


def _worker_start(run_id):
    """In a fresh pool worker: import what a point needs (the runner, which imports the
    analysis) and load the compiled kernels."""
    t0 = time.perf_counter()
    from squeal_cli.sweep.runner import warmup
    warmup()
    return time.perf_counter() - t0


def _grid_sweeps(plans, directory: Path, jobs: int) -> tuple[dict, float]:
    """Run the plans' sweeps into ``directory``: ({point_id: record}, total wall time [s])."""
    from squeal_cli.sweep.records import point_dir, read_point_files
    from squeal_cli.sweep.runner import run_sweep
    records, total = {}, 0.0
    for name, plan in plans.items():
        output = directory / f"{name}.h5"
        s = run_sweep(plan, output, jobs, progress=False)
        total += s.wall_s
        print(f"  case {name}: {len(plan.points)} points in {s.wall_s:.1f} s "
              f"({', '.join(f'{v} {k}' for k, v in sorted(s.counts.items()))})")
        print(f"    {overhead_line(s, jobs)}")
        records.update(read_point_files(point_dir(output)))
    return records, total


def compare_stop_rules(settled: dict, full: dict, pairs: list) -> dict:
    """The settled run against the full one, point by point (pairs: the (settled, full)
    point ids of each point; ``stop: full`` gives other ids): verdicts that differ (squeal
    with a settled limit cycle and still growing count as two), and
    where the full run settled to a limit cycle the largest frequency [relative] and
    level [dB] differences and the points beyond the issue's tolerances (0.1 %, 0.2 dB;
    a settled run without a frequency counts as beyond); the stop rules and times of the
    settled run; the median point wall times and the summed kernel and point wall times
    [s] of both runs."""
    from squeal_cli.analysis.limitcycle import verdict
    differ, freq, level, over, lc = [], [], [], [], 0
    rules: dict[str, list] = {}
    for pid, full_id in pairs:
        s, f = settled[pid], full[full_id]
        if verdict(s["status"], s["reason"]) != verdict(f["status"], f["reason"]):
            differ.append((pid[:8], verdict(f["status"], f["reason"]),
                           verdict(s["status"], s["reason"]), s["td"]["stop_rule"]))
        rules.setdefault(s["td"]["stop_rule"], []).append(s["td"]["stop_time_s"])
        if f["td"]["reason"] != "limit cycle":
            continue
        lc += 1
        if s["td"]["freq_hz"] is None:
            over.append((pid[:8], math.inf, math.inf, s["td"]["stop_rule"], s["td"]["stop_time_s"]))
            continue
        df = abs(s["td"]["freq_hz"] / f["td"]["freq_hz"] - 1)
        dl = max(abs(s["td"]["axial_db"] - f["td"]["axial_db"]),
                 abs(s["td"]["radial_db"] - f["td"]["radial_db"]))
        freq.append((df, pid[:8]))
        level.append((dl, pid[:8]))
        if df > 1e-3 or dl > 0.2:
            over.append((pid[:8], df, dl, s["td"]["stop_rule"], s["td"]["stop_time_s"]))
    walls = {name: (statistics.median(r["wall_s"] for r in records.values()),
                    sum(r["td"]["wall_s"] for r in records.values()),
                    sum(r["wall_s"] for r in records.values()))
             for name, records in (("settled", settled), ("full", full))}
    return {"differ": differ, "freq": max(freq, default=(0.0, "")),
            "level": max(level, default=(0.0, "")), "limit_cycles": lc, "over": over,
            "rules": rules, "walls": walls}


def bench_sweep():
    """The paper's grid (cases a, b, c: 288 points, CEA and the case files' own 0.5 s of
    transient FASTSIM each) on 2 workers, with the early stop (``stop: settled``, the
    default) and with the whole record (``stop: full``), in one run: both wall times and
    their ratio, the whole-grid comparison of the two (verdicts; frequency and levels where
    the full run settled to a limit cycle; targets: the same verdicts, 0.1 %, 0.2 dB), the
    stop rules and times; then the parallel efficiency 1 -> 2 workers on case a with the
    early stop, and the worker start-up. The wheel modes and rail fits are computed (or
    read from the disk cache) first, so that no timed run pays for them. Each sweep also
    prints its per-point costs (``overhead_line``: the wall time minus the CEA and the
    time-domain kernel, per point and worker), and a one-core reference step before,
    between and after the two grid runs (``_transient_step_us``) tells whether the host's
    speed changed meanwhile."""
    import tempfile

    from joblib import Parallel, delayed
    from joblib.externals.loky import get_reusable_executor

    from squeal_cli.config import load_case
    from squeal_cli.plan import build_plan
    from squeal_cli.sweep.runner import _prepare_data, run_sweep, warmup
    root = Path(__file__).resolve().parent.parent / "configs" / "cases"
    full_set = {"analysis.time_domain.stop": ("full", "full")}
    plans = {name: build_plan(load_case(root / f"paper_case_{name}.yaml")) for name in "abc"}
    full_plans = {name: build_plan(load_case(root / f"paper_case_{name}.yaml", full_set))
                  for name in "abc"}
    start = time.perf_counter()
    warmup()
    print(f"kernel warm-up (cache load) in the parent: {time.perf_counter() - start:.2f} s")
    start = time.perf_counter()
    for plan in plans.values():
        _prepare_data(plan.loaded, plan.points)
    print(f"wheel modes and rail fits (disk cache): {time.perf_counter() - start:.2f} s")
    get_reusable_executor().shutdown(wait=True)
    start = time.perf_counter()
    inside = Parallel(n_jobs=2, backend="loky")(delayed(_worker_start)(i) for i in range(2))
    print(f"worker start-up: 2 fresh workers ready in {time.perf_counter() - start:.2f} s "
          f"(imports + kernel load inside a worker: {max(inside):.2f} s)")
    n = sum(len(p.points) for p in plans.values())
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        run_sweep(plans["a"], Path(tmp) / "warm.h5", 2, progress=False)
        print(f"untimed warm-up sweep (case a, so that neither timed run starts the workers): "
              f"{time.perf_counter() - start:.1f} s")
        probe = _transient_25()[2]
        probes = [_transient_step_us(probe)]
        print(f"paper grid, {n} points, 2 workers, stop: settled (the default)")
        settled, wall_settled = _grid_sweeps(plans, Path(tmp) / "settled", 2)
        probes.append(_transient_step_us(probe))
        print(f"paper grid, {n} points, 2 workers, stop: full")
        full, wall_full = _grid_sweeps(full_plans, Path(tmp) / "full", 2)
        probes.append(_transient_step_us(probe))
        print(f"paper grid: settled {wall_settled:.1f} s, full {wall_full:.1f} s, "
              f"{wall_full / wall_settled:.1f} times faster (targets <= 30 s, >= 4x)")
        print("  the host's speed meanwhile, a transient-FASTSIM 25x25 step on one core before "
              "the settled run, between the two and after the full one (compare absolute "
              "times only between runs where it agrees): "
              + ", ".join(f"{us:.2f}" for us in probes) + " us")
        pairs = [(ps.point_id, pf.point_id) for name in plans
                 for ps, pf in zip(plans[name].points, full_plans[name].points)]
        c = compare_stop_rules(settled, full, pairs)
        print(f"settled vs full: {len(c['differ'])} of {n} verdicts differ"
              + "".join(f"\n  {pid}: full {a}, settled {b} (ended by {rule})"
                        for pid, a, b, rule in c["differ"]))
        print(f"  where the full run settled ({c['limit_cycles']} limit cycles): frequency "
              f"within {c['freq'][0] * 100:.4f} % (point {c['freq'][1]}), levels within "
              f"{c['level'][0]:.3f} dB (point {c['level'][1]}); {len(c['over'])} beyond 0.1 % "
              f"or 0.2 dB" + "".join(f"\n  {pid}: frequency {df * 100:.3f} %, levels {dl:.2f} dB "
                                     f"(settled run ended by {rule} at {t:.3f} s)"
                                     for pid, df, dl, rule, t in c["over"]))
        for name, (median, kernel_s, point_s) in c["walls"].items():
            print(f"  {name}: point wall time {median:.2f} s median, summed over the points "
                  f"{point_s:.0f} s, of which the time-domain kernel {kernel_s:.0f} s")
        for rule, times in sorted(c["rules"].items()):
            print(f"  ended by {rule}: {len(times)} points, at {statistics.median(times):.3f} s "
                  f"median ({min(times):.3f}-{max(times):.3f} s)")
        walls = {}
        for jobs in (1, 2):
            s = run_sweep(plans["a"], Path(tmp) / f"a{jobs}.h5", jobs, progress=False)
            walls[jobs] = s.wall_s
            print(f"case a, {len(plans['a'].points)} points, stop: settled, {jobs} worker(s): "
                  f"{s.wall_s:.1f} s; {overhead_line(s, jobs)}")
        print(f"parallel efficiency 1 -> 2 workers: {walls[1] / (2 * walls[2]) * 100:.0f} % "
              f"(target >= 90 %)")


def overhead_line(s, jobs: int) -> str:
    """A sweep summary's per-point costs: end to end per worker (wall time x workers /
    points), CEA and time-domain kernel per point, the per-point overhead (the rest) and
    the share of the wall time the parent spent storing."""
    n = max(s.ran, 1)
    per_point = s.wall_s * jobs / n
    return (f"end to end {per_point * 1e3:.1f} ms per point and worker, CEA "
            f"{s.cea_s / n * 1e3:.1f} ms, time domain {s.td_s / n * 1e3:.1f} ms, overhead "
            f"{per_point * 1e3 - (s.cea_s + s.td_s) / n * 1e3:.1f} ms per point (a point's CPU "
            f"time {s.cpu_s / n * 1e3:.1f} ms of its {s.point_s / n * 1e3:.1f} ms wall time); "
            f"store "
            f"{s.store_s:.2f} s ({100 * s.store_s / s.wall_s:.1f} % of the wall time, "
            f"{s.writes} writes of the results file)")


def _rss_mb() -> float:
    import psutil
    return psutil.Process().memory_info().rss / 2 ** 20


def bench_scale(counts=(500, 2000, 3000), jobs=2, repeats=1):
    """A CEA-only Monte-Carlo sweep (``tests/data/montecarlo.yaml``: Polach, random
    friction and tread position, two contact points) of each of ``counts`` points on
    ``jobs`` workers, each from scratch into a fresh output, the pool started by an
    untimed sweep before: wall time, the throughput over the first and the last tenth of
    the points (from the first chunk that came back to the last: start-up left out),
    per-point costs (``overhead_line``), the parent's memory (resident set before and
    after, the peak so far), the ``2000 / 500`` wall-time ratio when both are run, and
    the planning time (not part of the sweep's wall time). With ``repeats`` the counts
    run that many times, interleaved, and the medians are compared (the machine is
    shared: a single run's per-point CEA time varies by 10-20 %). Targets (issue 22): last tenth
    >= 90 % of the first, 2000/500 within 10 % of 4, overhead <= 5 ms, <= 25 ms per point
    and worker, store <= 5 % at 30 000 points, the parent's memory not growing with the
    points beyond the results table."""
    import resource
    import tempfile

    from squeal_cli.plan import load_plan
    from squeal_cli.sweep.runner import run_sweep
    repo = Path(__file__).resolve().parent.parent
    table = str(repo / "configs" / "steady_states_tramcar.csv")
    text = (repo / "tests" / "data" / "montecarlo.yaml").read_text(encoding="utf-8").replace(
        "../../configs/steady_states_tramcar.csv", table)
    walls: dict[int, list] = {}
    cea_ms: dict[int, list] = {}
    with tempfile.TemporaryDirectory() as tmp:
        def plan_of(n):
            case = Path(tmp) / f"mc{n}.yaml"
            case.write_text(text.replace("n: 24", f"n: {n}"), encoding="utf-8")
            start = time.perf_counter()
            plan = load_plan(case)
            return plan, time.perf_counter() - start
        warm, _ = plan_of(4 * jobs)
        run_sweep(warm, Path(tmp) / "warm.h5", jobs, progress=False)
        print(f"CEA-only Monte-Carlo sweeps (montecarlo.yaml, Polach), {jobs} workers, pool "
              f"started before")
        for k, n in enumerate(n for _ in range(repeats) for n in counts):
            plan, plan_s = plan_of(n)
            marks = []
            rss_before = _rss_mb()
            began = time.perf_counter()
            s = run_sweep(plan, Path(tmp) / f"mc{n}-{k}.h5", jobs, progress=False,
                          observe=lambda done: marks.append((time.perf_counter(), done)))
            times = np.array([t for t, _ in marks])
            done = np.array([d for _, d in marks])
            tenth = n / 10

            def rate(lo, hi):
                i, j = np.searchsorted(done, lo), np.searchsorted(done, hi)
                return (done[j] - done[i]) / max(times[j] - times[i], 1e-9)
            first, last = rate(done[0], done[0] + tenth), rate(n - tenth, n)
            walls.setdefault(n, []).append(s.wall_s)
            cea_ms.setdefault(n, []).append(s.cea_s / n * 1e3)
            ended = began + s.wall_s
            peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            print(f"  {n:>6} points: {s.wall_s:7.1f} s, {n / s.wall_s:5.1f} points/s; first "
                  f"tenth {first:5.1f}/s, last tenth {last:5.1f}/s ({100 * last / first:.0f} %); "
                  f"{s.tasks} chunks, at most {s.max_in_flight} in flight; plan {plan_s:.1f} s")
            print(f"          first chunk back after {times[0] - began:.2f} s, the last "
                  f"{ended - times[-1]:.2f} s before the end; the chunk that came back first "
                  f"holds {done[0]} points")
            print(f"          {overhead_line(s, jobs)}")
            print(f"          parent memory {rss_before:.0f} -> {_rss_mb():.0f} MB resident "
                  f"(peak so far {peak:.0f} MB)")
    if 500 in walls and 2000 in walls:
        wall = {n: statistics.median(walls[n]) for n in (500, 2000)}
        cea = {n: statistics.median(cea_ms[n]) for n in (500, 2000)}
        print(f"wall time 2000 / 500 points: {wall[2000] / wall[500]:.2f} (target 4 +- 10 %; "
              f"medians of {len(walls[500])}); per-point CEA time 2000 / 500: "
              f"{cea[2000] / cea[500]:.2f}, so at equal CEA time "
              f"{wall[2000] / wall[500] * cea[500] / cea[2000]:.2f}")


def bench_dynamics(n_exact=32):
    """Transient FASTSIM (25 x 25) against exact transient theory (n_exact^2), the paper's
    tread (case a's patch), V0 10 km/h, dt 5 us: the first harmonic of the lateral force's
    response to a sinusoidal lateral creepage (5 % of its steady value) and to a sinusoidal
    normal load (5 %), at 200, 535, 1600 and 3900 Hz, from partial slip to deep sliding
    (eta 0.002-0.2, spin -0.07 1/m, xi 0), with constant friction (mu 0.45) and Polach's
    falling friction (Eq. 21: A 0.4, B 0.6 s/m): amplitude and phase errors, the error on
    the natural scale (``contact.compare.HarmonicComparison``), the steady error, and each
    law's cost per step in this run (``contact.compare.compare_harmonic``); then the CEA's
    memoryless laws against the same exact responses (``_quasi_static_errors``)."""
    from squeal_cli.contact.compare import compare_harmonic
    patch = PATCH
    print(f"transient FASTSIM 25x25 against exact transient {n_exact}x{n_exact}: tread "
          f"a {patch.a * 1e3:.2f} mm, b {patch.b * 1e3:.2f} mm, F3 {patch.F3 / 1e3:.1f} kN; "
          f"amplitude error |H_fast|/|H_exact| - 1, phase error [deg], |H_fast - H_exact| "
          f"over mu F3 / eta (creepage) or mu F3 (load), steady error over mu F3")
    print(f"{'friction':<10}{'input':<7}{'eta':>7}" + "".join(
        f"{f'{f:.0f} Hz':>26}" for f in (200, 535, 1600, 3900)) + f"{'steady':>9}")
    cost = {"fastsim-transient": [0.0, 0], "exact-transient": [0.0, 0]}
    worst = {}
    exact_transfer = {}
    for friction in (FrictionLaw("constant", 0.45), FrictionLaw("falling", 0.45, 0.4, 0.6)):
        for signal in ("eta", "load"):
            for eta in (0.002, 0.005, 0.01, 0.05, 0.2):
                cells, steady = [], 0.0
                for f in (200.0, 535.0, 1600.0, 3900.0):
                    c = compare_harmonic(patch, 0.0, eta, -0.07, friction, V0, f, signal,
                                         n_exact=n_exact)
                    exact_transfer[(friction.kind, signal, eta, f)] = c.exact.transfer
                    for r in (c.fast, c.exact):
                        cost[r.law][0] += r.wall_s
                        cost[r.law][1] += r.steps
                    cells.append(f"{c.amplitude_error * 100:+7.1f}% {c.phase_error_deg:+6.1f}° "
                                 f"{c.scale_error:6.3f}")
                    steady = c.steady_error
                    key = (friction.kind, signal, "sliding" if eta >= 0.05 else "onset")
                    worst[key] = max(worst.get(key, 0.0), c.scale_error)
                print(f"{friction.kind:<10}{signal:<7}{eta:>7}" + "".join(f"{x:>26}" for x in cells)
                      + f"{steady * 100:>8.2f}%")
    print("largest error on the natural scale: " + ", ".join(
        f"{k[0]} {k[1]} {k[2]} {v:.3f}" for k, v in worst.items()))
    print("cost per driven step (wall, each through its Python wrapper's step()): " + ", ".join(
        f"{law} {t / n * 1e6:.0f} us" for law, (t, n) in cost.items()))
    _quasi_static_errors(patch, exact_transfer)


def _quasi_static_errors(patch, exact_transfer):
    """The CEA's memoryless laws (their steady slopes at every frequency: FASTSIM on 400
    elements per strip as ``analysis.cea`` linearises it, and Polach) against the exact
    transient responses of ``bench_dynamics``, falling friction: amplitude and phase errors."""
    from squeal_cli.analysis.cea import LINEARISATION_ELEMENTS
    from squeal_cli.contact.tangential import creep_forces
    friction = FrictionLaw("falling", 0.45, 0.4, 0.6)

    def f2(law, eta, load):
        p = patch.at_load(load)
        grid = FastsimGrid(25, LINEARISATION_ELEMENTS) if law == "fastsim" else None
        return creep_forces(law, p, 0.0, eta, -0.07, friction, V0, grid).F2
    print("the CEA's steady slopes (no memory) against exact transient theory, falling "
          "friction: amplitude error, phase error")
    print(f"{'law':<10}{'input':<7}{'eta':>7}" + "".join(
        f"{f'{f:.0f} Hz':>19}" for f in (200, 535, 1600, 3900)))
    for law in ("fastsim", "polach"):
        for signal in ("eta", "load"):
            for eta in (0.002, 0.005, 0.01, 0.05, 0.2):
                if signal == "eta":
                    h = 1e-3 * eta
                    slope = (f2(law, eta + h, patch.F3) - f2(law, eta - h, patch.F3)) / (2 * h)
                else:
                    h = 1e-3 * patch.F3
                    slope = patch.F3 * (f2(law, eta, patch.F3 + h)
                                        - f2(law, eta, patch.F3 - h)) / (2 * h)
                cells = []
                for f in (200.0, 535.0, 1600.0, 3900.0):
                    ratio = slope / exact_transfer[("falling", signal, eta, f)]
                    cells.append(f"{(abs(ratio) - 1) * 100:+8.1f}% {math.degrees(np.angle(ratio)):+7.1f}°")
                print(f"{law:<10}{signal:<7}{eta:>7}" + "".join(f"{x:>19}" for x in cells))


BENCHMARKS = {"contact": bench_contact, "exact": bench_exact, "cea": bench_cea, "td": bench_td,
              "sweep": bench_sweep, "scale": bench_scale, "dynamics": bench_dynamics}

if __name__ == "__main__":
    args = sys.argv[1:]
    points, repeats = None, 1
    if "--points" in args:                 # scale --points 500,2000,3000,30000 [--repeat 3]
        k = args.index("--points")
        points = tuple(int(v) for v in args[k + 1].split(","))
        del args[k:k + 2]
    if "--repeat" in args:
        k = args.index("--repeat")
        repeats = int(args[k + 1])
        del args[k:k + 2]
    names = args or [n for n in BENCHMARKS if n not in ("scale", "dynamics")]
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        sys.exit(f"unknown benchmark {unknown}; choose from {sorted(BENCHMARKS)}")
    for name in names:
        if name == "scale":
            bench_scale(points or (500, 2000, 3000), repeats=repeats)
        else:
            BENCHMARKS[name]()
