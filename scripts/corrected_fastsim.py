"""A third candidate fast transient law (issue 16, item 4): transient FASTSIM plus a linear
correction identified from exact transient theory, measured against it.

At a contact's steady state (creepages xi0, eta0, spin phi, load F30) the law is

    F(n) = F_FASTSIM(n) + (F_exact,steady - F_FASTSIM,steady) + sum_k g[k] u[n - k]

F_FASTSIM from transient FASTSIM's lattice (``kernels.fastsim.fastsim_transient_midpoint``);
u = (xi - xi0, eta - eta0, F3 / F30 - 1) per step (the creepages over the step, the load at
its end, as exact theory's step takes them); g (taps, 3 inputs, F1 and F2) the impulse
response of the difference between exact transient theory's and transient FASTSIM's step
responses, per unit input, from the settled memories (an identified reduced model, issue
16's fourth direction). The steps are +-2 % of the creepage and +-0.5 % of the load (a 2 %
load step is not linear in exact theory: its first step is 27 % short, the patch's edge
elements switching), their difference halved; FASTSIM's are averaged over 8 start phases of
its lattice shift (its response depends on where in the shift a step falls); the taps span
two rolling times 2a / V0. So the law has exact theory's steady forces and, to the
identification's accuracy, its small-signal dynamics about that state; its large-signal
behaviour is transient FASTSIM's plus that fixed linear term. Cost per step: FASTSIM's
plus 6 dot products of the taps' length (1181 on the paper's tread at 10 km/h); the
identification rolls exact theory 6 x 1181 steps (5-15 s per contact in Python, 32^2).

Not in the time-domain kernels, not a law of the product: tried in a Python RK4 (``limit-cycle``
below, the kernel's coupling), at case a point 10 with lateral creepage 0.005 (partial slip)
it grows the 535 Hz mode as exact theory does (transient FASTSIM damps it) and the 3.9 kHz
mode at 15.4 against 17.7 1/s (FASTSIM 13.2), 3898.9 against 3901.0 Hz (FASTSIM 3920.7),
but its limit cycle is 8.9 dB above exact theory's, as FASTSIM's is 7.5 dB: the limit
cycle's creepage swing (37 % of eta0, near saturation) changes exact theory's response far
from its small-signal one, which a fixed correction keeps. At the deep-sliding points it
is transient FASTSIM (within 0.2 dB). docs/dynamics.md has the numbers.

    python scripts/corrected_fastsim.py map [--etas 0.002,0.005,0.01,0.05,0.2]
        [--freqs 200,535,1600,3900] [--inputs eta,load]
    python scripts/corrected_fastsim.py limit-cycle configs/cases/paper_case_a.yaml 10
        --set contact.I.creepage_lat=0.005 --duration 1.5
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench import PATCH, V0  # noqa: E402  (the tread of bench.py dynamics)

from squeal_cli.config import parse_set_overrides  # noqa: E402
from squeal_cli.contact.compare import harmonic_response  # noqa: E402
from squeal_cli.contact.exact import TransientExact  # noqa: E402
from squeal_cli.contact.friction import FrictionLaw  # noqa: E402
from squeal_cli.contact.tangential import (ContactPatch, CreepForces, FastsimGrid,  # noqa: E402
                                           TransientFastsim)
from squeal_cli.kernels.fastsim import fastsim_transient_midpoint  # noqa: E402
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.reference.timedomain_numpy import _rk4_with_memory  # noqa: E402

CREEPAGE_STEP = 0.02      # of the creepage's magnitude
LOAD_STEP = 0.005         # of the load
PHASES = 8                # start phases of FASTSIM's lattice shift averaged
TAPS_LENGTHS = 2.0        # the taps' span in rolling times 2a / V0


class CorrectedFastsim:
    """Transient FASTSIM plus exact theory's identified linear correction (module notes);
    ``settle`` identifies it at the steady state, ``step`` (a patch, creepages) and
    ``advance`` (the time domain's patch at the step's end and mid-step) roll it."""

    def __init__(self, grid: FastsimGrid, friction: FrictionLaw, V0: float, a_ref: float,
                 b_ref: float, exact_grid: int = 32, capacity: float = 1.3,
                 exact_capacity: float = 1.1, exact_tol: float = 1e-8, correct: bool = True):
        self.correct = correct          # False: transient FASTSIM alone (no identification)
        self.fast = TransientFastsim(grid, friction, V0, a_ref, capacity=capacity)
        self.exact = TransientExact(friction, V0, a_ref, b_ref, n=exact_grid,
                                    capacity=exact_capacity, tol=exact_tol) if correct else None
        self.grid, self.friction, self.V0 = grid, friction, V0
        self.identify_s = 0.0

    def _fastsim(self, end, mid, dt):
        a, b, F3, xi, eta = end
        a_m, b_m, F3_m, xi_m, eta_m = mid
        c, fr, lattice = self.coefficients, self.friction, self.fast
        F1, F2, _ = fastsim_transient_midpoint(
            a, b, F3, xi, eta, a_m, b_m, F3_m, xi_m, eta_m, self.patch.G, c.C11, c.C22, c.C23,
            self.phi, fr.code, fr.curve, self.V0, self.grid.yn, self.grid.bound == "parabolic",
            lattice.spacing, dt, lattice.traction, lattice.slip, lattice.memory, False)
        return F1, F2

    def _step_response(self, law, snapshot, j, eps, dt, offsets):
        """(F(+eps) - F(-eps)) / (2 eps) over the taps after a step of input j, averaged
        over the start offsets (steps rolled at the steady state first)."""
        patch, xi, eta, phi = self.patch, self.xi0, self.eta0, self.phi
        out = np.zeros((self.n_taps, 2))
        steady = (patch.a, patch.b, patch.F3, xi, eta)
        for offset in offsets:
            for sign in (1.0, -1.0):
                law.restore(snapshot)
                for _ in range(offset):
                    self._fastsim(steady, steady, dt)
                p = patch.at_load(patch.F3 * (1.0 + sign * eps)) if j == 2 else patch
                x = xi + (sign * eps if j == 0 else 0.0)
                y = eta + (sign * eps if j == 1 else 0.0)
                for k in range(self.n_taps):
                    if law is self.fast:
                        F = self._fastsim((p.a, p.b, p.F3, x, y), (p.a, p.b, p.F3, x, y), dt)
                    else:
                        f = law.step(p, x, y, phi, dt)
                        F = (f.F1, f.F2)
                    out[k] += sign * np.asarray(F) / (2.0 * eps * len(offsets))
        return out

    def settle(self, patch: ContactPatch, xi: float, eta: float, phi: float, dt: float,
               rolled_lengths: float = 3.0) -> tuple[float, float]:
        """Settle both memories at the steady state and identify the correction; returns
        the law's steady forces (exact theory's; without ``correct``, FASTSIM's)."""
        start = time.perf_counter()
        self.patch, self.xi0, self.eta0, self.phi = patch, xi, eta, phi
        self.coefficients = patch.coefficients
        steady_fast = self.fast.settle(patch, xi, eta, phi, dt, rolled_lengths)
        if not self.correct:
            self.n_taps, self.offset = 1, np.zeros(2)
            self.taps, self.history = np.zeros((1, 3, 2)), np.zeros((1, 3))
            return steady_fast
        fast_snapshot = self.fast.snapshot()
        steady_exact = self.exact.settle(patch, xi, eta, phi, dt)
        exact_snapshot = self.exact.snapshot()
        self.offset = np.array(steady_exact) - np.array(steady_fast)
        self.n_taps = int(math.ceil(TAPS_LENGTHS * 2.0 * patch.a / (self.V0 * dt)))
        period = max(1, int(round(self.fast.spacing / (self.V0 * dt))))
        offsets = sorted({int(round(q * period / PHASES)) for q in range(PHASES)})
        creepage = max(CREEPAGE_STEP * math.hypot(xi, eta), 1e-6)
        difference = np.zeros((self.n_taps, 3, 2))
        for j, eps in enumerate((creepage, creepage, LOAD_STEP)):
            difference[:, j] = (self._step_response(self.exact, exact_snapshot, j, eps, dt, [0])
                                - self._step_response(self.fast, fast_snapshot, j, eps, dt,
                                                      offsets))
        self.taps = np.diff(difference, axis=0, prepend=0.0)        # (taps, input, force)
        self.exact.restore(exact_snapshot)
        self.fast.restore(fast_snapshot)
        self.history = np.zeros((self.n_taps, 3))                   # u[n], u[n - 1], ...
        self.identify_s = time.perf_counter() - start
        return tuple(float(x) for x in np.array(steady_fast) + self.offset)

    def advance(self, end, mid, dt) -> tuple[float, float]:
        """One step; end, mid: (a, b, F3, xi, eta) at the step's end and mid-step; the
        forces (F1, F2) at the end (zero without contact)."""
        F1, F2 = self._fastsim(end, mid, dt)
        self.history[1:] = self.history[:-1]
        self.history[0] = (mid[3] - self.xi0, mid[4] - self.eta0, end[2] / self.patch.F3 - 1.0)
        if end[2] <= 0.0:
            return 0.0, 0.0
        correction = self.offset + np.einsum("kj,kjo->o", self.history, self.taps)
        return F1 + correction[0], F2 + correction[1]

    def step(self, patch: ContactPatch, xi: float, eta: float, phi: float,
             dt: float) -> CreepForces:
        """One step at a patch and creepages (``contact.compare.harmonic_response``)."""
        state = (patch.a, patch.b, patch.F3, xi, eta)
        return CreepForces(*self.advance(state, state, dt), 0.0)

    def snapshot(self):
        """The lattice and the input history."""
        return self.fast.snapshot(), self.history.copy()

    def restore(self, snapshot) -> None:
        """Put back a ``snapshot``."""
        self.fast.restore(snapshot[0])
        self.history[...] = snapshot[1]


def error_map(etas, freqs, inputs, friction) -> None:
    """The law against exact transient theory (32^2) on bench.py dynamics' cells."""
    dt = 5e-6
    print("transient FASTSIM 25x25 + exact theory's identified correction against exact "
          "transient 32x32 (falling friction): amplitude error, phase error [deg]")
    for signal in inputs:
        for eta in etas:
            amplitude = max(0.05 * (eta if signal == "eta" else 1.0), 1e-5)
            law = CorrectedFastsim(FastsimGrid(25, 25), friction, V0, PATCH.a, PATCH.b)
            steady = law.settle(PATCH, 0.0, eta, -0.07, dt)
            kept = law.snapshot()
            exact = TransientExact(friction, V0, PATCH.a, PATCH.b, n=32, capacity=1.1)
            exact_steady = exact.settle(PATCH, 0.0, eta, -0.07, dt)
            exact_kept = exact.snapshot()
            cells = []
            for f in freqs:
                law.restore(kept)
                exact.restore(exact_kept)
                run = (PATCH, 0.0, eta, -0.07, V0, dt, f, signal, amplitude)
                ratio = (harmonic_response(law, "corrected", *run, steady=steady).transfer
                         / harmonic_response(exact, "exact", *run, steady=exact_steady).transfer)
                cells.append(f"{f:.0f} Hz {abs(ratio) * 100 - 100:+6.1f}% "
                             f"{math.degrees(np.angle(ratio)):+6.1f}°")
            print(f"{signal:<5} eta {eta:<6g} " + " | ".join(cells)
                  + f"   (identified in {law.identify_s:.1f} s, {law.n_taps} taps)", flush=True)


def limit_cycle(case_file, index, sets, duration, corrected=True, trace_file=None) -> None:
    """One point in the Python RK4 of tests/reference/timedomain_numpy (the kernel's
    coupling: the memory advanced once per step from the mid-step creepages, the patch at
    the step's end; forces F_n, (F_n + F_n+1) / 2, F_n+1 at the stages), the
    corrected law (or, corrected=False, plain transient FASTSIM, to check the harness
    against the kernel); prints the limit-cycle analysis; trace_file: the time and the
    wheel velocity (x, y, z) at contact I, decimated, saved there (NumPy .npy)."""
    import squeal_cli.analysis.timedomain as td
    from squeal_cli.analysis.limitcycle import analyse
    from squeal_cli.analysis.model import build_point_model
    from squeal_cli.config import load_case
    from squeal_cli.plan import build_plan
    plan = build_plan(load_case(case_file, sets))
    point = plan.points[index]
    model = build_point_model(plan.loaded, point.case)
    captured = {}
    integrate = td.kernel.integrate

    def spy(*args):                     # the kernel's operands, from a run of a few steps
        captured["args"] = [a.copy() if isinstance(a, np.ndarray) else a for a in args]
        return integrate(*args)
    td.kernel.integrate = spy
    try:
        td.simulate(model, point.case, duration=20 * point.case.analysis.time_domain.dt_s)
    finally:
        td.kernel.integrate = integrate
    (omega, zeta, Crel, Cw, _, contact, _, _, _, _, _, _, _, dt, _, decimation,
     perturb) = captured["args"][:17]
    cf = point.case.creep_force
    laws = []
    for i, c in enumerate(model.contacts):
        law = CorrectedFastsim(FastsimGrid(cf.n_strips, cf.n_elements, cf.traction_bound),
                               model.friction, model.V0, c.at_load.a, c.at_load.b,
                               correct=corrected)
        patch = ContactPatch(c.at_load.a, c.at_load.b, c.normal_load, model.G, model.nu)
        contact[i, 8:10] = law.settle(patch, c.xi, c.eta, c.phi, dt)
        laws.append(law)
    start = time.perf_counter()
    qd, _ = _rk4_with_memory(omega, zeta, Crel, contact,
                             lambda i, end, mid: laws[i].advance(end, mid, dt), dt,
                             int(round(duration / dt)), perturb)
    kept = np.arange(decimation - 1, len(qd), decimation)
    rows = np.column_stack([(kept + 1) * dt, qd[kept] @ Cw[0:3].T])
    if trace_file:
        np.save(trace_file, rows)
    nc, steps = contact.shape[0], len(qd)
    m = len(rows)
    trace = td.Trace(rows[:, 0], rows[:, 1:4], np.zeros((m, 3)), np.zeros((m, nc)),
                     np.zeros((m, nc, 2)), np.zeros((m, nc)), np.zeros((m, nc, 3)),
                     np.zeros((m, nc, 3)), np.zeros((m, nc, 3)), 0, steps, dt,
                     time.perf_counter() - start)
    lc = analyse(trace, model.V0, perturb[3] + perturb[4])
    print(f"{'corrected' if corrected else 'transient FASTSIM'} (identified in "
          f"{sum(law.identify_s for law in laws):.1f} s): {lc.status} ({lc.reason}), "
          f"{lc.freq_hz:.2f} Hz, growth {lc.growth_rate_per_s:.2f} 1/s, axial "
          f"{lc.axial_db:.2f} dB, radial {lc.radial_db:.2f} dB; {trace.wall_s:.0f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    m = sub.add_parser("map")
    m.add_argument("--etas", default="0.002,0.005,0.01,0.05,0.2")
    m.add_argument("--freqs", default="200,535,1600,3900")
    m.add_argument("--inputs", default="eta,load")
    lc = sub.add_parser("limit-cycle")
    lc.add_argument("case")
    lc.add_argument("point", type=int)
    lc.add_argument("--set", action="append", default=[])
    lc.add_argument("--duration", type=float, default=0.5)
    lc.add_argument("--plain", action="store_true", help="transient FASTSIM alone")
    lc.add_argument("--trace", help="save the time and wheel velocity at contact I (.npy)")
    args = parser.parse_args()
    if args.command == "map":
        error_map([float(x) for x in args.etas.split(",")],
                  [float(x) for x in args.freqs.split(",")], args.inputs.split(","),
                  FrictionLaw("falling", 0.45, 0.4, 0.6))
    else:
        limit_cycle(args.case, args.point, parse_set_overrides(args.set), args.duration,
                    not args.plain, args.trace)


if __name__ == "__main__":
    main()
