"""Tangential creep-force laws behind one interface (paper Eqs. 19-21).

``creep_forces(law, patch, xi, eta, phi, friction, V0)`` gives the forces on the wheel
for the creepages xi = gamma1, eta = gamma2 [-] and spin phi [1/m], with creepage =
(wheel - rail velocity) / V0 as in Eq. 19. Laws:

* ``fastsim``: Kalker's simplified theory, steady state (kernels.fastsim). Against
  Kalker's exact theory (CONTACT), FASTSIM's total forces differ by up to about 10-15 %
  in the transition from adhesion to full slip and agree within a few per cent at small
  and at large creepage, where it tends to mu F3 (Kalker, VSD 11 (1982) 1-13; the
  CONTACT user guide). In adhesion the discretisation error falls as 1/n^2; in sliding
  the slope of the force is set by the thin adhesion zone at the leading edge, which
  the graded elements resolve (measured in the tests).
* ``fastsim-transient``: the same with the memory of the patch (use
  :class:`TransientFastsim`); constant creepage converges to ``fastsim`` within the
  two discretisations' difference (a few 0.1 %), with a ripple of about 1e-3.
* ``polach``: Polach's analytic method with spin and falling friction. Polach reports
  agreement with FASTSIM / CONTACT within about 5-10 % without spin (Polach, VSD 33
  Suppl. (1999) 728-739). With large spin in full sliding it is wrong: its spin term
  vanishes while phi a still enlarges s_C, so |F| falls to 0.66-0.81 mu F3 at the
  paper's flange spin (3 1/m) and the slope dF2/d eta changes sign. Do not use it for
  flange contacts; :func:`polach_spin_warning` says when.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from typing import Literal

import numpy as np

from squeal_cli.contact.friction import FrictionLaw
from squeal_cli.contact.kalker import CreepCoefficients, creep_coefficients
from squeal_cli.kernels.fastsim import (VECTOR_BLOCK, fastsim_forces,
                                        fastsim_transient_forces, fastsim_transient_settle,
                                        transient_memory_size)
from squeal_cli.kernels.friction import FALLING_LOCAL
from squeal_cli.kernels.polach import polach_forces

CreepLaw = Literal["fastsim", "fastsim-transient", "polach"]
LAWS = ("fastsim", "fastsim-transient", "polach")


@dataclass(frozen=True)
class ContactPatch:
    """A Hertz contact patch: semi-axes a (rolling direction), b [m], load F3 [N],
    shear modulus G [Pa] and Poisson's ratio nu [-]."""

    a: float
    b: float
    F3: float
    G: float
    nu: float

    def __post_init__(self):
        if not (self.a > 0 and self.b > 0):
            raise ValueError("semi-axes a and b must be > 0")
        if not self.G > 0:
            raise ValueError("shear modulus must be > 0")
        if not 0.0 <= self.nu <= 0.5:
            raise ValueError("Poisson's ratio must be in [0, 0.5]")

    @cached_property
    def coefficients(self) -> CreepCoefficients:
        """Kalker's creep coefficients of this patch (computed once per patch: a transient
        patch is stepped thousands of times)."""
        return creep_coefficients(self.a / self.b, self.nu)

    def at_load(self, load: float) -> "ContactPatch":
        """The same bodies' Hertz patch at another normal load [N] > 0: the semi-axes scale
        as (load / F3)^(1/3) (Eq. 18)."""
        scale = (load / self.F3) ** (1.0 / 3.0)
        return ContactPatch(self.a * scale, self.b * scale, load, self.G, self.nu)


@dataclass(frozen=True)
class FastsimGrid:
    """FASTSIM discretisation on the unit ellipse: ``n_strips`` across, ``n_elements``
    along each strip, with the traction bound's shape at the element centres."""

    n_strips: int
    n_elements: int
    bound: Literal["elliptic", "parabolic"] = "elliptic"
    yn: np.ndarray = field(init=False, repr=False)
    x0n: np.ndarray = field(init=False, repr=False)
    xn: np.ndarray = field(init=False, repr=False)
    wn: np.ndarray = field(init=False, repr=False)
    shape: np.ndarray = field(init=False, repr=False)
    shape_integral: float = field(init=False)

    def __post_init__(self):
        if self.n_strips < 2 or self.n_elements < 2:
            raise ValueError("FASTSIM needs at least 2 strips and 2 elements per strip")
        if self.bound not in ("elliptic", "parabolic"):
            raise ValueError("traction bound must be 'elliptic' or 'parabolic'")
        yn, x0n, xn, wn, shape, integral = _grid_arrays(self.n_strips, self.n_elements,
                                                        self.bound)
        object.__setattr__(self, "yn", yn)
        object.__setattr__(self, "x0n", x0n)
        object.__setattr__(self, "xn", xn)
        object.__setattr__(self, "wn", wn)
        object.__setattr__(self, "shape", shape)
        object.__setattr__(self, "shape_integral", integral)

    def new_state(self) -> np.ndarray:
        """Work array of the steady kernel: tractions and slip speed per element."""
        return np.zeros((self.n_strips, self.n_elements, 3))


@lru_cache(maxsize=32)
def _grid_arrays(ny: int, nx: int, bound: str):
    yn = -1.0 + (np.arange(ny) + 0.5) * 2.0 / ny
    x0n = np.sqrt(1.0 - yn ** 2)
    edges = np.cos(np.pi * np.arange(nx + 1) / nx)       # graded towards both edges
    xn = 0.5 * (edges[:-1] + edges[1:])                  # element centres, leading edge first
    wn = edges[:-1] - edges[1:]                          # element lengths
    r2 = np.clip(1.0 - (x0n[:, None] * xn[None, :]) ** 2 - yn[:, None] ** 2, 0.0, None)
    shape = np.sqrt(r2) if bound == "elliptic" else r2
    # integral of shape over the unit ellipse on this grid: sum shape dx dy
    integral = float(np.sum(shape * x0n[:, None] * wn[None, :]) * (2.0 / ny))
    for arr in (yn, x0n, xn, wn, shape):
        arr.setflags(write=False)
    return yn, x0n, xn, wn, shape, integral


@dataclass(frozen=True)
class CreepForces:
    """Creep forces on the wheel: F1 (longitudinal), F2 (lateral) [N] in the contact
    plane, and the spin moment M3 [N m] (None where the law has none)."""

    F1: float
    F2: float
    M3: float | None = None


def polach_spin_warning(patch: ContactPatch, xi: float, eta: float, phi: float) -> str | None:
    """A warning when Polach's method is outside its validity: spin large against the
    creepage (|phi| a > 0.1 sqrt(xi^2 + eta^2)) in full sliding."""
    gamma = (xi * xi + eta * eta) ** 0.5
    if abs(phi) * patch.a > 0.1 * gamma and gamma > 0:
        return (f"Polach's method with spin {phi:g} 1/m against creepage {gamma:.3g}: in full "
                f"sliding it underestimates |F| and the sign of its slope can be wrong; use "
                f"fastsim")
    return None


def creep_forces(law: CreepLaw, patch: ContactPatch, xi: float, eta: float, phi: float,
                 friction: FrictionLaw, V0: float, grid: FastsimGrid | None = None,
                 local_passes: int = 4, kA: float = 1.0, kS: float = 1.0) -> CreepForces:
    """Steady creep forces on the wheel for one contact patch.

    xi, eta [-], phi [1/m]: creepages (Eq. 19); V0 [m/s]: rolling speed (> 0).
    ``fastsim-transient`` at constant creepage is ``fastsim``: use
    :class:`TransientFastsim` for the time-stepping version.
    """
    if law not in LAWS:
        raise ValueError(f"creep-force law must be one of {LAWS}")
    if not V0 > 0:
        raise ValueError("rolling speed V0 must be > 0")
    c = patch.coefficients
    if law == "polach":
        if friction.kind == "falling-local":
            raise ValueError("local falling friction needs FASTSIM; Polach has no elements")
        F1, F2 = polach_forces(patch.a, patch.b, patch.F3, patch.G, c.C11, c.C22, c.C23,
                               xi, eta, phi, friction.code, friction.curve, V0, kA, kS)
        return CreepForces(float(F1), float(F2))
    grid = grid or FastsimGrid(25, 25)
    state = grid.new_state()
    F1, F2, M3 = fastsim_forces(patch.a, patch.b, patch.F3, patch.G, c.C11, c.C22, c.C23,
                                xi, eta, phi, friction.code, friction.curve, V0, grid.yn, grid.x0n, grid.xn, grid.wn,
                                grid.shape, grid.shape_integral, local_passes, state)
    return CreepForces(float(F1), float(F2), float(M3))


@dataclass
class TransientFastsim:
    """Non-steady FASTSIM for one contact point (kernels.fastsim.fastsim_transient_forces):
    elements attached to the wheel surface roll through the patch, and their tractions
    are the memory carried from one call of :meth:`step` to the next.

    The lattice spacing is 2 a_ref / n_elements; it is long enough for a patch up to
    ``capacity`` times a_ref (a grows as F3^(1/3): 1.6 covers four times the load), and
    the kernel's VECTOR_BLOCK more elements add room (the kernel raises ValueError for a
    patch beyond 0.5 (n_lattice - 2) spacing: 1.96 a_ref at capacity 1.6 on 25 elements).
    The element positions depend on the parity of n_lattice (an odd one puts an element
    centre at the patch centre), so a result may move by the discretisation between
    capacities.
    Each :meth:`step` advances the memory: call it once per accepted time step; for the
    stages of a multi-stage integrator, or for finite differences, take a
    :meth:`snapshot` and :meth:`restore` it.
    """

    grid: FastsimGrid
    friction: FrictionLaw
    V0: float
    reference_a: float
    capacity: float = 1.6
    spacing: float = field(init=False)
    traction: np.ndarray = field(init=False, repr=False)
    slip: np.ndarray = field(init=False, repr=False)
    memory: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        if not self.reference_a > 0 or not self.capacity >= 1.0:
            raise ValueError("reference semi-axis must be > 0 and capacity >= 1")
        if not self.V0 > 0:
            raise ValueError("rolling speed V0 must be > 0")
        self.spacing = 2.0 * self.reference_a / self.grid.n_elements
        # + 2 for the elements straddling the edges, + VECTOR_BLOCK so that the kernel's
        # whole vector blocks fit in one piece of the ring (kernels.fastsim._rolled)
        n_lattice = (int(np.ceil(2.0 * self.capacity * self.reference_a / self.spacing))
                     + 2 + VECTOR_BLOCK)
        self.traction = np.zeros((2, self.grid.n_strips, n_lattice))
        self.slip = np.zeros((self.grid.n_strips, n_lattice))
        self.memory = np.zeros(transient_memory_size(self.grid.n_strips, n_lattice))

    def step(self, patch: ContactPatch, xi: float, eta: float, phi: float,
             dt: float) -> CreepForces:
        """Advance the patch by dt [s] > 0 at the given creepages; forces at the end."""
        c = self._checked(patch, dt)
        F1, F2, M3 = fastsim_transient_forces(
            patch.a, patch.b, patch.F3, patch.G, c.C11, c.C22, c.C23, xi, eta, phi,
            self.friction.code, self.friction.curve, self.V0,
            self.grid.yn, self.grid.bound == "parabolic", self.spacing, dt, self.traction,
            self.slip, self.memory)
        return CreepForces(float(F1), float(F2), float(M3))

    def settle(self, patch: ContactPatch, xi: float, eta: float, phi: float, dt: float,
               rolled_lengths: float = 3.0) -> tuple[float, float]:
        """Roll the patch ``rolled_lengths`` patch lengths 2a in steps of dt [s] at constant
        creepages (as repeated :meth:`step`, in one compiled loop) and return the mean
        forces (F1, F2) [N] over the last lattice shift, so that the ripple at V0 / spacing
        averages out: the steady forces of a settled memory. The slip rates are rolled
        only for the local friction law, the one that reads them (tractions and forces
        are the same either way)."""
        c = self._checked(patch, dt)
        steps = int(np.ceil(rolled_lengths * 2.0 * patch.a / (self.V0 * dt)))
        period = max(1, int(np.ceil(self.spacing / (self.V0 * dt))))
        F1, F2 = fastsim_transient_settle(
            patch.a, patch.b, patch.F3, patch.G, c.C11, c.C22, c.C23, xi, eta, phi,
            self.friction.code, self.friction.curve, self.V0,
            self.grid.yn, self.grid.bound == "parabolic", self.spacing, dt, steps, period,
            self.traction, self.slip, self.memory, self.friction.code == FALLING_LOCAL)
        return float(F1), float(F2)

    def _checked(self, patch: ContactPatch, dt: float) -> CreepCoefficients:
        """Kalker's coefficients of a patch the lattice can carry, for a step dt > 0."""
        if not dt > 0:
            raise ValueError("time step must be > 0")
        if patch.a > self.capacity * self.reference_a:
            raise ValueError(f"the patch (a = {patch.a * 1e3:.3g} mm) is longer than the lattice "
                             f"({self.capacity:g} x a_ref = {self.capacity * self.reference_a * 1e3:.3g}"
                             f" mm): raise the capacity")
        return patch.coefficients

    def snapshot(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A copy of the patch memory."""
        return self.traction.copy(), self.slip.copy(), self.memory.copy()

    def restore(self, snapshot: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
        """Put back a memory taken by :meth:`snapshot`."""
        self.traction[...], self.slip[...], self.memory[...] = snapshot


def transient_build_up(patch: ContactPatch, xi: float, eta: float, phi: float,
                       friction: FrictionLaw, V0: float, grid: FastsimGrid,
                       dt: float = 5e-6, rolled_lengths: float = 3.0):
    """Step response of transient FASTSIM from a traction-free patch at constant
    creepage: returns (forces after rolling ``rolled_lengths`` patch lengths 2a,
    rolled distance [m] at which |F| first reaches 95 % of that value)."""
    contact = TransientFastsim(grid, friction, V0, patch.a)
    steps = max(1, int(np.ceil(rolled_lengths * 2.0 * patch.a / (V0 * dt))))
    magnitude = np.empty(steps)
    forces = CreepForces(0.0, 0.0, 0.0)
    for i in range(steps):
        forces = contact.step(patch, xi, eta, phi, dt)
        magnitude[i] = np.hypot(forces.F1, forces.F2)
    reached = np.nonzero(magnitude >= 0.95 * magnitude[-1])[0]
    distance = (reached[0] + 1) * V0 * dt if reached.size and magnitude[-1] > 0 else 0.0
    return forces, float(distance)
