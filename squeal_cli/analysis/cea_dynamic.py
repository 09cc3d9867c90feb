"""Complex eigenvalue analysis with the transient patch's frequency response (issue 16).

The CEA of Eqs. 22-31 linearises the contact with the steady creep-force slopes: the
patch answers a change of creepage or load at once. A rolling patch has a memory: its
tractions build up over the rolling distance 2a, which at squeal frequencies is longer
than a period (at 10 km/h the paper's tread rolls its length in 3 ms). Here each contact's
linear coefficients at the angular frequency w of a mode are the first harmonics of the
transient law's response (``contact.compare.harmonic_response``: a settled memory driven
by a small sinusoidal creepage xi, eta or normal load, the force fitted over whole
periods):

    beta_jk(w) = H_j,gamma_k(w) / V0,     alpha_j(w) = H_j,load(w) / F30

complex, in place of the real slopes of Eq. 23 (k_H stays Hertz's: the normal contact has
no memory). A~(w) = A + B Gamma(w) then depends on the frequency, and each mode's
eigenvalue is found by a fixed-point iteration from the steady CEA's: w <- Im lambda of
the eigenvalue of A~(w) whose eigenvector correlates best (MAC) with the previous one,
until the frequency changes by less than ``tol`` relative. At w -> 0 the coefficients
tend to the steady slopes (the responses are the settled memory's), so the steady CEA is
this analysis' quasi-static limit. The harmonic response uses lambda's frequency on the
imaginary axis (|Re lambda| << Im lambda for squeal modes).

Cost: per contact and iteration, three driven runs of the transient law (about 2a/V0 to
forget the start, rounded to whole periods, plus three periods and at least 10 ms,
``contact.compare.MIN_RECORD_S``, at the time domain's dt): for exact transient theory on
16^2 a few seconds per contact, so this is an analysis of single points (``squeal cea
--transient-patch``), not of sweeps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from squeal_cli.analysis.cea import (CEAResult, ContactLinearisation, feedback_matrix,
                                     modal_assurance)
from squeal_cli.analysis.model import ContactState, PointModel
from squeal_cli.contact.compare import harmonic_response
from squeal_cli.contact.exact import TransientExact
from squeal_cli.contact.tangential import ContactPatch, FastsimGrid, TransientFastsim

TRANSIENT_LAWS = ("exact-transient", "fastsim-transient")
AMPLITUDE = 0.02          # the inputs' amplitude, relative to the creepage magnitude / load


@dataclass(frozen=True)
class TransientEigenvalue:
    """A mode's eigenvalue with the transient patch's response at its frequency, from
    the steady CEA's ``steady`` eigenvalue: ``value`` [1/s], its frequency [Hz] and
    growth rate [1/s], the fixed-point iterations taken and whether they converged."""

    steady: complex
    value: complex
    freq_hz: float
    growth_rate: float
    iterations: int
    converged: bool


def settled_contact(point: PointModel, contact: ContactState, law: str, dt: float,
                    exact_grid: int = 12, n_strips: int = 25, bound: str = "elliptic",
                    n_elements: int = 25) -> tuple:
    """The transient law's memory for one contact point settled at its steady state
    (``exact-transient`` on exact_grid^2, capacity 1.1; ``fastsim-transient`` on
    n_strips x n_elements, capacity 1.3), rolled at dt [s]: (solver, its snapshot, the
    steady forces). It does not depend on the frequency, so a caller settles it once."""
    if law not in TRANSIENT_LAWS:
        raise ValueError(f"law must be one of {TRANSIENT_LAWS}, not {law!r}")
    patch = ContactPatch(contact.at_load.a, contact.at_load.b, contact.normal_load, point.G,
                         point.nu)
    if law == "exact-transient":
        solver = TransientExact(point.friction, point.V0, patch.a, patch.b, n=exact_grid,
                                capacity=1.1)
    else:
        solver = TransientFastsim(FastsimGrid(n_strips, n_elements, bound), point.friction,
                                  point.V0, patch.a, capacity=1.3)
    steady = solver.settle(patch, contact.xi, contact.eta, contact.phi, dt)
    return solver, solver.snapshot(), steady


def transient_linearisation(point: PointModel, contact: ContactState, frequency: float,
                            law: str, dt: float, exact_grid: int = 12, n_strips: int = 25,
                            bound: str = "elliptic", n_elements: int = 25,
                            settled: tuple | None = None) -> ContactLinearisation:
    """Complex alpha, beta of Eq. 23 for one contact point at ``frequency`` [Hz]: the
    first harmonics of the transient law's forces (``settled_contact``; ``settled``: its
    result, when the caller has it already) driven at dt [s] by a creepage of AMPLITUDE
    times max(|gamma|, 1e-3) and a load of AMPLITUDE times F30, one at a time from the
    same settled memory."""
    solver, snapshot, steady = settled or settled_contact(point, contact, law, dt, exact_grid,
                                                          n_strips, bound, n_elements)
    F30 = contact.normal_load
    patch = ContactPatch(contact.at_load.a, contact.at_load.b, F30, point.G, point.nu)
    args = (patch, contact.xi, contact.eta, contact.phi)
    creepage = AMPLITUDE * max(math.hypot(contact.xi, contact.eta), 1e-3)

    def response(signal, amplitude):
        solver.restore(snapshot)
        r = harmonic_response(solver, law, *args, point.V0, dt, frequency, signal, amplitude,
                              steady=steady)
        return np.array(r.transfers)

    beta = np.column_stack([response("xi", creepage), response("eta", creepage)]) / point.V0
    alpha = response("load", AMPLITUDE) / F30
    return ContactLinearisation(np.array(steady), contact.at_load.k_H, alpha, beta)


def transient_eigenvalues(point: PointModel, steady: CEAResult, law: str, dt: float,
                          modes: int = 3, tol: float = 1e-4, max_iterations: int = 8,
                          exact_grid: int = 12, n_strips: int = 25, bound: str = "elliptic",
                          n_elements: int = 25) -> list[TransientEigenvalue]:
    """The ``modes`` least stable eigenvalues of the steady CEA ``steady`` (positive
    frequency) recomputed with each contact's transient response at the mode's
    frequency (``transient_linearisation``), by fixed-point iteration on the frequency
    (see the module notes); each contact's memory is settled once."""
    A, B = point.coupled.matrices()
    grid = (exact_grid, n_strips, bound, n_elements)
    settled = [settled_contact(point, c, law, dt, *grid) for c in point.contacts]
    out = []
    chosen = [k for k, e in enumerate(steady.eigenvalues) if e.freq_hz > 0][:modes]
    for k in chosen:
        e = steady.eigenvalues[k]
        lam, vec = e.value, steady.eigenvectors[:, k:k + 1]
        converged = False
        for iteration in range(1, max_iterations + 1):
            f = lam.imag / (2 * math.pi)
            lins = [transient_linearisation(point, c, f, law, dt, *grid, settled=m)
                    for c, m in zip(point.contacts, settled)]
            values, vectors = np.linalg.eig(A + B @ feedback_matrix(point, lins))
            near = np.abs(values - lam) < 0.1 * abs(lam)
            if not near.any():
                break
            candidates = np.nonzero(near)[0]
            pick = candidates[np.argmax(modal_assurance(vec, vectors[:, candidates])[0])]
            new, vec = complex(values[pick]), vectors[:, pick:pick + 1]
            change = abs(new.imag - lam.imag) / abs(lam.imag)
            lam = new
            if change < tol:
                converged = True
                break
        out.append(TransientEigenvalue(e.value, lam, lam.imag / (2 * math.pi), lam.real,
                                       iteration, converged))
    return out
