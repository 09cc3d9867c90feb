"""Every creep-force law on the same contact patch, with its error against Kalker's exact
theory (``contact/exact.py``): what a fast law costs in accuracy.

* :func:`compare_steady`: steady forces of ``fastsim``, ``fastsim-transient`` (rolled to its
  settled memory), ``polach`` and ``exact``; errors |F_law - F_exact| over mu F3.
* :func:`compare_step`: the response to a step of creepage from a traction-free patch,
  ``fastsim-transient`` against ``exact-transient``: the force after the first step and the
  rolled distance to 95 % of the final force.
* :func:`compare_harmonic`: the dynamic response about a steady state to a small
  sinusoidal creepage or normal load, ``fastsim-transient`` against ``exact-transient``:
  the first harmonic's amplitude and phase (the frequency-dependent creep-force transfer
  that the CEA's steady slopes leave out), and the steady forces' error.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from squeal_cli.contact.exact import (DEFAULT_GRID, ExactSolution, TransientExact,
                                      steady_rolling)
from squeal_cli.contact.friction import FrictionLaw
from squeal_cli.contact.tangential import (ContactPatch, FastsimGrid, TransientFastsim,
                                           creep_forces)


@dataclass(frozen=True)
class LawResult:
    """One law's steady forces F1, F2 [N] and its error against the exact theory:
    |F - F_exact| / (mu F3) [-] and |F| / |F_exact| - 1 [-] (None where the law does not
    apply to the friction law)."""

    law: str
    F1: float | None
    F2: float | None
    error_over_muF3: float | None
    magnitude_error: float | None


def compare_steady(patch: ContactPatch, xi: float, eta: float, phi: float,
                   friction: FrictionLaw, V0: float, n_exact: int = DEFAULT_GRID,
                   fastsim_grid: FastsimGrid | None = None,
                   dt: float = 5e-6) -> tuple[ExactSolution, list[LawResult]]:
    """Steady creep forces of every law for one patch and creepage [-, -, 1/m], friction,
    V0 [m/s]; exact on n_exact x n_exact, FASTSIM on ``fastsim_grid`` (25 x 25), the
    transient FASTSIM settled with steps of dt [s]. Returns the exact solution and one
    LawResult per law (exact first, error 0)."""
    exact = steady_rolling(patch, xi, eta, phi, friction, V0, n=n_exact)
    grid = fastsim_grid or FastsimGrid(25, 25)
    mu = friction.coefficient(V0 * math.hypot(xi, eta))
    mu_f3 = mu * patch.F3
    exact_magnitude = math.hypot(exact.F1, exact.F2)

    def result(law, F1, F2):
        if F1 is None:
            return LawResult(law, None, None, None, None)
        error = math.hypot(F1 - exact.F1, F2 - exact.F2) / mu_f3
        magnitude = math.hypot(F1, F2) / exact_magnitude - 1 if exact_magnitude > 0 else 0.0
        return LawResult(law, F1, F2, error, magnitude)

    rows = [result("exact", exact.F1, exact.F2)]
    f = creep_forces("fastsim", patch, xi, eta, phi, friction, V0, grid)
    rows.append(result("fastsim", f.F1, f.F2))
    transient = TransientFastsim(grid, friction, V0, patch.a)
    rows.append(result("fastsim-transient", *transient.settle(patch, xi, eta, phi, dt)))
    if friction.kind == "falling-local":
        rows.append(result("polach", None, None))
    else:
        f = creep_forces("polach", patch, xi, eta, phi, friction, V0)
        rows.append(result("polach", f.F1, f.F2))
    return exact, rows


@dataclass(frozen=True)
class StepResponse:
    """Response of a transient law to a step of creepage from a traction-free patch:
    |F| after the first step and at the end [N], the rolled distance to 95 % of the end
    value [m], and the history (rolled distance [m], F1 [N], F2 [N])."""

    law: str
    first_step: float
    final: float
    distance_95: float
    history: tuple[np.ndarray, np.ndarray, np.ndarray]


def _response(law, distance, F1, F2) -> StepResponse:
    magnitude = np.hypot(F1, F2)
    reached = np.nonzero(magnitude >= 0.95 * magnitude[-1])[0]
    d95 = float(distance[reached[0]]) if reached.size and magnitude[-1] > 0 else 0.0
    return StepResponse(law, float(magnitude[0]), float(magnitude[-1]), d95,
                        (distance, F1, F2))


def compare_step(patch: ContactPatch, xi: float, eta: float, phi: float,
                 friction: FrictionLaw, V0: float, dq: float, n_exact: int = DEFAULT_GRID,
                 fastsim_grid: FastsimGrid | None = None,
                 rolled_lengths: float = 2.0) -> list[StepResponse]:
    """Step responses of ``fastsim-transient`` and ``exact-transient`` rolling dq [m] per
    step over ``rolled_lengths`` patch lengths 2a."""
    if not dq > 0:
        raise ValueError("rolled distance per step must be > 0")
    steps = max(1, int(math.ceil(rolled_lengths * 2.0 * patch.a / dq)))
    distance = dq * np.arange(1, steps + 1)
    dt = dq / V0
    exact = TransientExact(friction, V0, patch.a, patch.b, n=n_exact)
    fast = TransientFastsim(fastsim_grid or FastsimGrid(25, 25), friction, V0, patch.a)
    out = []
    for law, contact in (("fastsim-transient", fast), ("exact-transient", exact)):
        F1 = np.empty(steps)
        F2 = np.empty(steps)
        for k in range(steps):
            f = contact.step(patch, xi, eta, phi, dt)
            F1[k], F2[k] = f.F1, f.F2
        out.append(_response(law, distance, F1, F2))
    return out


HARMONIC_INPUTS = ("eta", "xi", "load")
# The shortest record a harmonic fit takes, whatever the number of periods: transient
# FASTSIM's lattice shifts by one element every spacing / V0 (8.3 kHz on the paper's tread at
# 10 km/h), so that its response to an input at f carries, beside f, components at that
# shift frequency minus f (4.4 kHz for 3.9 kHz); three periods of 3.9 kHz (0.77 ms) cannot
# tell the two apart. On case a point 10 at lateral creepage 0.005 the transient CEA with
# fastsim-transient found the 3.9 kHz mode stable (-2.7 1/s) from three periods, 10.6 1/s
# from 30, and the time domain grows it at 11-14 1/s (docs/dynamics.md). Exact theory's grid
# is fixed in the patch and has no such ripple (3 and 30 periods within 0.1 %).
MIN_RECORD_S = 0.01


@dataclass(frozen=True)
class HarmonicResult:
    """A transient law's response at one frequency [Hz] to a sinusoidal input about a steady
    state: ``transfers`` the first harmonics of F1 and F2 over the input's amplitude (a
    creepage, or the load's relative amplitude) [N per unit], each the complex number whose
    modulus is the amplitude ratio and whose angle is the force's phase against the input
    (negative: a lag); ``column`` the input's own component (F1 for xi, F2 for eta and the
    load; ``transfer``); ``steady`` the settled memory's forces (F1, F2) [N]; ``steps`` the
    driven time steps and ``wall_s`` their wall time [s] (the settling not included)."""

    law: str
    frequency: float
    transfers: tuple[complex, complex]
    column: int                  # 0: F1 (input xi), 1: F2 (eta, load)
    steady: tuple[float, float]
    steps: int
    wall_s: float

    @property
    def transfer(self) -> complex:
        """The transfer of the input's own force component."""
        return self.transfers[self.column]


def harmonic_response(contact, law: str, patch: ContactPatch, xi: float, eta: float,
                      phi: float, V0: float, dt: float, frequency: float, signal: str,
                      amplitude: float, periods: int = 3,
                      steady: tuple[float, float] | None = None) -> HarmonicResult:
    """Settle ``contact`` (a TransientFastsim or TransientExact) at the steady creepages
    xi, eta [-], phi [1/m] and patch, then drive it with signal = eta, xi or load:
    eta(t) = eta + amplitude sin(2 pi f t) (or xi), or F3(t) = F3 (1 + amplitude sin),
    the semi-axes as (F3(t) / F3)^(1/3) (Hertz, Eq. 18); each step of dt [s] takes a
    creepage at mid-step, the load at the step's end, and the force at its end. After the
    patch has forgotten the start (two patch lengths 2a rolled, rounded up to whole
    periods), the force over ``periods`` periods, and at least MIN_RECORD_S (whole periods), is
    fitted with a constant and the sine and cosine at f (least squares).
    ``steady``: the forces of a memory the caller has settled already (then no settling)."""
    if signal not in HARMONIC_INPUTS:
        raise ValueError(f"signal must be one of {HARMONIC_INPUTS}, not {signal!r}")
    if not (frequency > 0 and dt > 0 and amplitude > 0 and periods >= 1):
        raise ValueError("frequency, dt, amplitude and periods must be > 0")
    if steady is None:
        steady = contact.settle(patch, xi, eta, phi, dt)
    per_period = 1.0 / (frequency * dt)
    forget = 4.0 * patch.a / V0
    lead = int(math.ceil(math.ceil(forget * frequency) * per_period))
    record = int(math.ceil(max(periods, math.ceil(MIN_RECORD_S * frequency)) * per_period))
    omega = 2.0 * math.pi * frequency
    t_end = np.empty(record)
    force = np.empty((record, 2))
    column = 0 if signal == "xi" else 1
    start = time.perf_counter()
    for k in range(lead + record):
        # a creepage at mid-step (the rate over the step), the load at its end (the bound
        # there), as the time-domain integrators pass them
        s = amplitude * math.sin(omega * (k + (1.0 if signal == "load" else 0.5)) * dt)
        if signal == "load":
            f = contact.step(patch.at_load(patch.F3 * (1.0 + s)), xi, eta, phi, dt)
        else:
            f = contact.step(patch, xi + (s if signal == "xi" else 0.0),
                             eta + (s if signal == "eta" else 0.0), phi, dt)
        if k >= lead:
            t_end[k - lead] = (k + 1) * dt
            force[k - lead] = f.F1, f.F2
    wall = time.perf_counter() - start
    basis = np.column_stack([np.ones(record), np.sin(omega * t_end), np.cos(omega * t_end)])
    _, c_sin, c_cos = np.linalg.lstsq(basis, force, rcond=None)[0]
    transfers = (complex(c_sin[0], c_cos[0]) / amplitude, complex(c_sin[1], c_cos[1]) / amplitude)
    return HarmonicResult(law, frequency, transfers, column, tuple(steady), lead + record, wall)


@dataclass(frozen=True)
class HarmonicComparison:
    """transient FASTSIM against exact transient theory at one state and frequency:
    both responses, the amplitude error |H_fast| / |H_exact| - 1 [-], the phase error
    angle(H_fast / H_exact) [deg], the error on the natural scale |H_fast - H_exact| /
    scale [-] (scale = mu F3 / |creepage| for a creepage input, mu F3 for the load: where
    the exact response is small against it, as for a creepage change in full sliding at
    constant friction, the relative errors mean little and this one counts), and the
    steady error |F_fast - F_exact| / (mu F3) [-]."""

    fast: HarmonicResult
    exact: HarmonicResult
    amplitude_error: float
    phase_error_deg: float
    scale_error: float
    steady_error: float


def compare_harmonic(patch: ContactPatch, xi: float, eta: float, phi: float,
                     friction: FrictionLaw, V0: float, frequency: float, signal: str = "eta",
                     amplitude: float | None = None, dt: float = 5e-6, n_exact: int = 32,
                     fastsim_grid: FastsimGrid | None = None,
                     periods: int = 3) -> HarmonicComparison:
    """``fastsim-transient`` (25 x 25) against ``exact-transient`` (n_exact^2 on the patch
    enlarged 1.1 times, room for the load's swing) driven alike (``harmonic_response``);
    amplitude: of the creepage (default 5 % of its steady value, at least 1e-5) or of the
    load (relative, default 0.05)."""
    creepage = {"eta": abs(eta), "xi": abs(xi)}.get(signal)     # None for the load
    if amplitude is None:
        amplitude = max(0.05 * (1.0 if creepage is None else creepage), 1e-5)
    fast = harmonic_response(TransientFastsim(fastsim_grid or FastsimGrid(25, 25), friction,
                                              V0, patch.a, capacity=1.3),
                             "fastsim-transient", patch, xi, eta, phi, V0, dt, frequency,
                             signal, amplitude, periods)
    exact = harmonic_response(TransientExact(friction, V0, patch.a, patch.b, n=n_exact,
                                             capacity=1.1),
                              "exact-transient", patch, xi, eta, phi, V0, dt, frequency,
                              signal, amplitude, periods)
    ratio = fast.transfer / exact.transfer
    mu_f3 = friction.coefficient(V0 * math.hypot(xi, eta)) * patch.F3
    steady = math.hypot(fast.steady[0] - exact.steady[0],
                        fast.steady[1] - exact.steady[1]) / mu_f3
    scale = mu_f3 / creepage if creepage else mu_f3
    return HarmonicComparison(fast, exact, abs(ratio) - 1.0, math.degrees(np.angle(ratio)),
                              abs(fast.transfer - exact.transfer) / scale, steady)
