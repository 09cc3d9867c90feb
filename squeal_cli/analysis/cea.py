"""Complex eigenvalue analysis (paper Section 3.5, Eqs. 22-31).

Linearised contact forces of each contact point about its steady state:

    f3 = -k_H (u3_w - u3_r)                                                 (Eq. 22)
    f_j = alpha_j f3 + sum_k beta_jk (v_k,w - v_k,r),  j, k = 1, 2           (Eq. 23)

with k_H = 1.5 F30 / delta0 (Hertz), alpha_j = dF_j/dF3 (the patch growing with the
load as F^(1/3)) and beta_jk = (1/V0) dF_j/d gamma_k, by central differences of the
steady creep-force law, with steps of 1e-3 of the load and of the creepage magnitude
(checked against the exact derivatives of Polach's closed form to 1e-4). The feedback f = Gamma z with Gamma = [beta alpha] C (Eq. 24),
C the relative velocity and displacement in the contact frames, closes the loop:
A~ = A + B Gamma (Eq. 29). An eigenvalue with a positive real part is an unstable mode:
the wheel can squeal at its frequency.

The law used for the derivatives is the steady one: FASTSIM with the case's strips and
traction bound on 400 elements per strip (where the sliding slope has converged to
about 3 %, see docs/contact.md) for the FASTSIM laws, Polach's formula for ``polach``,
and for ``exact`` (``creep_force.linearisation: exact``) Kalker's exact steady theory on
``exact_grid`` elements per axis of the patch (contact/exact.py; with the same spin and
friction curve; a fresh Hertz patch for each load), the reference the fast laws' slopes
near saturation are measured against (issue 16).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from squeal_cli.analysis.model import ContactState, PointModel
from squeal_cli.contact.exact import DEFAULT_GRID, steady_rolling
from squeal_cli.contact.tangential import ContactPatch, FastsimGrid, creep_forces
from squeal_cli.dynamics.absorber import coupling_vectors

LINEARISATION_ELEMENTS = 400      # elements per strip (strips and bound: the case's)
CREEPAGE_STEP = 1e-3        # central-difference step relative to the creepage magnitude
LOAD_STEP = 1e-3            # relative step in normal load [-]


@dataclass(frozen=True)
class ContactLinearisation:
    """Steady forces and linear coefficients of one contact point (alpha, beta complex:
    a transient patch's response at one frequency, ``analysis.cea_dynamic``)."""

    f0: np.ndarray           # steady creep forces F1, F2 [N] (contact frame)
    k_H: float               # [N/m]
    alpha: np.ndarray        # (2,) dF_j/dF3 [-]
    beta: np.ndarray         # (2, 2) (1/V0) dF_j/d gamma_k [N s/m]


def _forces(point: PointModel, contact: ContactState, law: str, load: float, xi: float,
            eta: float, n_strips: int = 25, bound: str = "elliptic",
            exact_grid: int = DEFAULT_GRID) -> np.ndarray:
    scale = (load / contact.normal_load) ** (1.0 / 3.0)
    patch = ContactPatch(contact.at_load.a * scale, contact.at_load.b * scale, load, point.G,
                         point.nu)
    if law == "exact":
        s = steady_rolling(patch, xi, eta, contact.phi, point.friction, point.V0, n=exact_grid)
        return np.array([s.F1, s.F2])
    grid = FastsimGrid(n_strips, LINEARISATION_ELEMENTS, bound) if law != "polach" else None
    f = creep_forces("polach" if law == "polach" else "fastsim", patch, xi, eta, contact.phi,
                     point.friction, point.V0, grid)
    return np.array([f.F1, f.F2])


def linearise_contact(point: PointModel, contact: ContactState, law: str, n_strips: int = 25,
                      bound: str = "elliptic",
                      exact_grid: int = DEFAULT_GRID) -> ContactLinearisation:
    """k_H, alpha and beta of Eqs. 22-23 for one contact point, by central differences
    (FASTSIM with the case's strips and traction bound and 400 elements per strip; law
    ``exact``: Kalker's exact theory on exact_grid elements per axis)."""
    F30 = contact.normal_load
    h = CREEPAGE_STEP * max(float(np.hypot(contact.xi, contact.eta)), 1e-3)
    grid = {"n_strips": n_strips, "bound": bound, "exact_grid": exact_grid}
    f0 = _forces(point, contact, law, F30, contact.xi, contact.eta, **grid)
    dF = LOAD_STEP * F30
    alpha = (_forces(point, contact, law, F30 + dF, contact.xi, contact.eta, **grid)
             - _forces(point, contact, law, F30 - dF, contact.xi, contact.eta, **grid)) / (2 * dF)
    beta = np.empty((2, 2))
    for k, (dxi, deta) in enumerate(((h, 0.0), (0.0, h))):
        plus = _forces(point, contact, law, F30, contact.xi + dxi, contact.eta + deta, **grid)
        minus = _forces(point, contact, law, F30, contact.xi - dxi, contact.eta - deta, **grid)
        beta[:, k] = (plus - minus) / (2 * h) / point.V0
    return ContactLinearisation(f0, contact.at_load.k_H, alpha, beta)


def feedback_matrix(point: PointModel, lins: list[ContactLinearisation]) -> np.ndarray:
    """Gamma of Eq. 24 (with Eqs. 25, 26, 30, 31): f = Gamma z."""
    n = len(lins)
    dtype = np.result_type(*(lin.beta for lin in lins), *(lin.alpha for lin in lins))
    beta = np.zeros((3 * n, 3 * n), dtype)          # complex for a transient patch's
    alpha = np.zeros((3 * n, 3 * n), dtype)         # response at one frequency
    for i, lin in enumerate(lins):
        s = slice(3 * i, 3 * i + 2)
        beta[s, 3 * i:3 * i + 2] = lin.beta
        alpha[3 * i:3 * i + 2, 3 * i + 2] = -lin.k_H * lin.alpha
        alpha[3 * i + 2, 3 * i + 2] = -lin.k_H
    return np.hstack([beta, alpha]) @ point.coupled.relative_output()


@dataclass(frozen=True)
class Eigenvalue:
    """One eigenvalue of A~ with its attribution to wheel modes."""

    value: complex
    freq_hz: float
    growth_rate: float           # Re lambda [1/s]
    damping_ratio: float         # -Re lambda / |lambda|
    label: str                   # dominant wheel mode (or "rail")
    participation: tuple         # ((label, fraction), ...) of the largest wheel-mode shares


@dataclass(frozen=True)
class CEAResult:
    """Eigen-analysis of one point."""

    eigenvalues: tuple[Eigenvalue, ...]    # least stable first, positive frequencies only
    A: np.ndarray
    B: np.ndarray
    Gamma: np.ndarray
    A_tilde: np.ndarray
    linearisations: tuple[ContactLinearisation, ...]
    eigenvectors: np.ndarray               # columns, same order as eigenvalues

    @property
    def unstable(self) -> tuple[Eigenvalue, ...]:
        return tuple(e for e in self.eigenvalues if e.growth_rate > 0)


def complex_eigenvalue_analysis(point: PointModel, law: str, max_freq_hz: float = 5000.0,
                                n_strips: int = 25, bound: str = "elliptic",
                                exact_grid: int = DEFAULT_GRID) -> CEAResult:
    """Linearise, assemble A~ = A + B Gamma (Eq. 29) and find its eigenvalues: those of
    positive frequency up to max_freq_hz, and any real positive one (a static
    divergence, reported at 0 Hz). law: a creep-force law, or ``exact``."""
    lins = [linearise_contact(point, c, law, n_strips, bound, exact_grid)
            for c in point.contacts]
    A, B = point.coupled.matrices()
    Gamma = feedback_matrix(point, lins)
    A_tilde = A + B @ Gamma
    values, vectors = np.linalg.eig(A_tilde)
    keep = (((values.imag > 0) & (values.imag / (2 * np.pi) <= max_freq_hz))
            | ((np.abs(values.imag) < 1e-9 * np.abs(values)) & (values.real > 0)))
    values, vectors = values[keep], vectors[:, keep]
    order = np.argsort(-values.real)
    values, vectors = values[order], vectors[:, order]
    eigen = [Eigenvalue(complex(lam), float(lam.imag / (2 * np.pi)), float(lam.real),
                        float(-lam.real / abs(lam)), label, top)
             for lam, (label, top) in zip(values, mode_attribution(point, vectors))]
    return CEAResult(tuple(eigen), A, B, Gamma, A_tilde, tuple(lins), vectors)


def mode_attribution(point: PointModel, vectors: np.ndarray) -> list[tuple[str, tuple]]:
    """For each eigenvector (a column of ``vectors``): the wheel mode label with the
    largest share of its modal energy (kinetic + potential, |q'|^2 + w^2 |q|^2, summed
    over the modes of a label; the total includes the rail modes and the absorbers), or
    "rail" when the rail modes hold more than any label; and the three largest label
    shares, rounded to 4 digits. All eigenvectors at once (the labels of a point cost
    less than its eigen-solution); each share is summed in the order of the wheel's
    modes, as one vector at a time would."""
    nw, nr = point.coupled.n_wheel, point.coupled.n_rail
    energy_w = np.abs(vectors[:nw]) ** 2 + (point.coupled.omega_w[:, None]
                                           * np.abs(vectors[nw:2 * nw])) ** 2
    energy_r = (np.abs(vectors[2 * nw:2 * nw + nr]) ** 2
                + (point.coupled.omega_r[:, None]
                   * np.abs(vectors[2 * nw + nr:2 * (nw + nr)])) ** 2)
    total_w = np.ascontiguousarray(energy_w.T).sum(axis=1)      # per vector, as a 1-D sum
    total_r = np.ascontiguousarray(energy_r.T).sum(axis=1)
    absorbers = np.array([_absorber_energy(point.coupled, vectors[:, j])
                          for j in range(vectors.shape[1])]) if point.coupled.absorbers \
        else np.zeros(vectors.shape[1])
    total = total_w + total_r + absorbers
    names: dict[str, int] = {}                                  # labels, first seen first
    which = np.array([names.setdefault(str(label), len(names)) for label in point.wheel.label],
                     dtype=np.intp)
    shares = np.zeros((len(names), vectors.shape[1]))
    np.add.at(shares, which, energy_w / total)                  # in the modes' order
    rail_share = total_r / total
    labels = list(names)
    out = []
    for j in range(vectors.shape[1]):
        order = np.argsort(-shares[:, j], kind="stable")[:3]
        top = tuple((labels[k], round(float(shares[k, j]), 4)) for k in order)
        label = top[0][0] if top and shares[order[0], j] >= rail_share[j] else "rail"
        out.append((label, top))
    return out


def _absorber_energy(coupled, vec: np.ndarray) -> float:
    """The absorbers' part of an eigenvector's energy in the units of the modes'
    |q'|^2 + w^2 |q|^2 (twice kinetic plus potential): |s'|^2 + k |d|^2 per absorber, d
    the relative displacement across its spring (0 without absorbers)."""
    if not coupled.absorbers:
        return 0.0
    _, pos = coupled.state_indices()
    n = 2 * (coupled.n_wheel + coupled.n_rail)
    na = coupled.n_absorbers
    d = coupling_vectors(coupled.absorbers, coupled.n_wheel + coupled.n_rail) @ vec[pos]
    k = np.array([a.stiffness for a in coupled.absorbers])
    return float(np.sum(np.abs(vec[n:n + na]) ** 2 + k * np.abs(d) ** 2))


def modal_assurance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC matrix |a_i^H b_j|^2 / (|a_i|^2 |b_j|^2) between the columns of a and b."""
    num = np.abs(a.conj().T @ b) ** 2
    return num / np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))


@dataclass(frozen=True)
class Locus:
    """One eigenvalue followed along a sweep axis."""

    values: tuple          # axis values
    eigenvalues: tuple     # complex, one per axis value
    labels: tuple          # wheel-mode label at each value

    @property
    def max_growth_rate(self) -> float:
        return max(e.real for e in self.eigenvalues)


def track_eigenvalues(axis_values: list, results: list[CEAResult]) -> list[Locus]:
    """Follow each eigenvalue along a sweep by eigenvector correlation (MAC between
    consecutive points, optimal one-to-one assignment) rather than by sorting, so that
    the loci of Re(lambda) against the parameter are continuous. Sorted by their largest
    growth rate."""
    if not results:
        return []
    n = min(len(r.eigenvalues) for r in results)
    tracks = [[i] for i in range(n)]          # index into each result's eigenvalues
    for previous, current in zip(results[:-1], results[1:]):
        last = [t[-1] for t in tracks]
        mac = modal_assurance(previous.eigenvectors[:, last], current.eigenvectors)
        rows, cols = linear_sum_assignment(-mac)
        mapping = dict(zip(rows, cols))
        for k, t in enumerate(tracks):
            t.append(int(mapping[k]))
    loci = [Locus(tuple(axis_values),
                  tuple(r.eigenvalues[i].value for r, i in zip(results, t)),
                  tuple(r.eigenvalues[i].label for r, i in zip(results, t))) for t in tracks]
    return sorted(loci, key=lambda locus: -locus.max_growth_rate)
