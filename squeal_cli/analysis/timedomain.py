"""Time-domain simulation of one point: the driver around the RK4 kernel (Eqs. 4, 17-21).

Starts from the steady curving state (all modal coordinates zero, the contact at its
steady penetration and forces), applies the perturbation (paper: 100 N in the
transverse contact force) and integrates with fixed-step RK4. The steady forces f0 are
the law's own steady value, so that the dynamic force is zero at rest (Eq. 20): for
transient FASTSIM the patch is first rolled at the steady creepage until its memory is
settled, and f0 is its force then.

Perturbation directions map to the contact frame of the chosen contact point:
longitudinal 1, lateral (transverse) 2, vertical (normal) 3.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from squeal_cli.analysis.model import PointModel
from squeal_cli.contact.tangential import ContactPatch, FastsimGrid, TransientFastsim
from squeal_cli.kernels import timedomain as kernel

_LAWS = {"fastsim": kernel.STEADY_FASTSIM, "polach": kernel.POLACH,
         "fastsim-transient": kernel.TRANSIENT_FASTSIM}
_DIRECTIONS = {"longitudinal": 0, "lateral": 1, "vertical": 2}
STATUS = {kernel.STABLE_RUN: "ran", kernel.DIVERGED_NAN: "diverged",
          kernel.DIVERGED_RUNAWAY: "diverged", kernel.LOST_CONTACT: "diverged"}
REASONS = {kernel.DIVERGED_NAN: "the state became NaN",
           kernel.DIVERGED_RUNAWAY: "the wheel velocity ran away (> 10 m/s)",
           kernel.LOST_CONTACT: "every contact point lost contact for more than 50 ms"}


@dataclass(frozen=True)
class Trace:
    """Decimated traces of one simulation (SI units)."""

    time: np.ndarray            # [s]
    wheel_velocity: np.ndarray  # (t, 3) x, y, z at contact point I [m/s]
    rail_velocity: np.ndarray   # (t, 3)
    normal_force: np.ndarray    # (t, n_c) [N]
    creepage: np.ndarray        # (t, n_c, 2)
    penetration: np.ndarray     # (t, n_c) [m]
    contact_force: np.ndarray   # (t, n_c, 3) F1, F2, F3 in the contact frames [N]
    wheel_velocity_all: np.ndarray  # (t, n_c, 3) at every contact point [m/s]
    rail_velocity_all: np.ndarray   # (t, n_c, 3)
    status_code: int
    steps: int
    dt: float
    wall_s: float
    warning: str | None = None
    # channels kept at every time step (analysis.time_domain.full_rate_channels):
    # "time" and each channel by the name of its decimated field, e.g. "wheel_velocity_all"
    full_rate: dict = field(default_factory=dict)

    @property
    def axial(self) -> np.ndarray:
        """Axial wheel velocity (along the axle: y) [m/s]."""
        return self.wheel_velocity[:, 1]

    @property
    def radial(self) -> np.ndarray:
        """Radial wheel velocity at the contact (-z, outwards at the bottom) [m/s]."""
        return -self.wheel_velocity[:, 2]


RK4_LIMIT = 2.6          # |lambda dt| inside RK4's stability region (2.785 on the real axis)


def rk4_step_warning(point: PointModel, dt: float) -> str | None:
    """A warning when dt is beyond RK4's stability limit for the stiffest state of the
    model: the contact stuck (creep slopes of Kalker's linear theory, G ab C_jj / V0),
    reached whenever a creepage passes through zero in a cycle. Then RK4 is unstable for
    a moment in each cycle and the limit-cycle levels come out wrong (20-30 % low on the
    paper's cases at 5e-6 s)."""
    from squeal_cli.analysis.cea import ContactLinearisation, feedback_matrix
    from squeal_cli.contact.kalker import creep_coefficients
    lins = []
    for c in point.contacts:
        k = creep_coefficients(c.at_load.a / c.at_load.b, point.nu)
        beta = -point.G * c.at_load.a * c.at_load.b * np.diag([k.C11, k.C22]) / point.V0
        lins.append(ContactLinearisation(np.zeros(2), c.at_load.k_H, np.zeros(2), beta))
    A, B = point.coupled.matrices()
    fastest = float(np.max(np.abs(np.linalg.eigvals(A + B @ feedback_matrix(point, lins)))))
    if fastest * dt <= RK4_LIMIT:
        return None
    return (f"RK4 time step beyond its stability limit with the contact stuck (|lambda| dt = "
            f"{fastest * dt:.1f} > {RK4_LIMIT}, an upper bound): limit-cycle levels may be "
            f"wrong; use integrator exact-modal, or a smaller dt_s (certainly safe: "
            f"{RK4_LIMIT / fastest:.2g} s)")


def modal_discretisation(omega: np.ndarray, zeta: np.ndarray, dt: float):
    """Exact discretisation of each mass-normalised mode q'' + 2 zeta w q' + w^2 q = g with
    g linear over the step (Van Loan's augmented exponential): (Phi (n, 2, 2), G0, G1 (n, 2))
    with x+ = Phi x + G0 g_n + G1 (g_n+1 - g_n), x = (q, q')."""
    from scipy.linalg import expm
    n = len(omega)
    Phi, G0, G1 = np.zeros((n, 2, 2)), np.zeros((n, 2)), np.zeros((n, 2))
    for m, (w, z) in enumerate(zip(omega, zeta)):
        M = np.zeros((4, 4))
        M[:2, :2] = [[0.0, 1.0], [-w * w, -2 * z * w]]
        M[:2, 2] = [0.0, 1.0]
        M[2, 3] = 1.0 / dt
        E = expm(M * dt)
        Phi[m], G0[m], G1[m] = E[:2, :2], E[:2, 2], E[:2, 3]
    return Phi, G0, G1


def _packed_grid(grid: FastsimGrid):
    return (np.ascontiguousarray(grid.yn), np.ascontiguousarray(grid.x0n),
            np.ascontiguousarray(grid.xn), np.ascontiguousarray(grid.wn),
            np.ascontiguousarray(grid.shape), float(grid.shape_integral))


def simulate(point: PointModel, case, duration: float | None = None,
             perturbation_scale: float = 1.0) -> Trace:
    """Integrate one point as its case's ``analysis.time_domain`` says."""
    td = case.analysis.time_domain
    law_name = case.creep_force.law
    cf = case.creep_force
    grid = FastsimGrid(cf.n_strips, cf.n_elements, cf.traction_bound)
    c = point.coupled
    R = c.R
    Crel = np.hstack([R @ c.Phi_w, -R @ c.Phi_r])
    omega = np.concatenate([c.omega_w, c.omega_r])
    zeta = np.concatenate([c.zeta_w, c.zeta_r])
    n_w = c.n_wheel
    nc = len(point.contacts)
    Cw_out = np.zeros((3 * nc, len(omega)))
    Cw_out[:, :n_w] = c.Phi_w
    Cr_out = np.zeros((3 * nc, len(omega)))
    Cr_out[:, n_w:] = c.Phi_r
    contact = np.zeros((nc, 12))
    law = np.zeros((nc, 4))
    fr = point.friction
    friction = np.array([fr.code, fr.mu0, fr.A, fr.B], dtype=float)
    code = _LAWS[law_name]
    if code == kernel.POLACH and fr.kind == "falling-local":
        raise ValueError("local falling friction needs FASTSIM")
    patches = [ContactPatch(s.at_load.a, s.at_load.b, s.normal_load, point.G, point.nu)
               for s in point.contacts]
    for i, (s, patch) in enumerate(zip(point.contacts, patches)):
        coeffs = patch.coefficients
        contact[i] = [s.at_load.approach, s.at_load.C_H, s.normal_load, s.xi, s.eta, s.phi,
                      s.at_load.a, s.at_load.b, 0.0, 0.0, point.G, point.V0]
        law[i] = [code, coeffs.C11, coeffs.C22, coeffs.C23]
    # the law's own steady forces, so that the dynamic force is zero at rest
    f = np.zeros(3 * nc)
    aux = np.zeros((nc, 6))
    work = np.zeros((grid.n_strips, grid.n_elements, 3))
    packed = _packed_grid(grid)
    kernel.contact_forces(np.zeros(len(omega)), np.zeros(len(omega)), Crel, contact, law,
                          friction, packed, work, f, aux)
    contact[:, 8], contact[:, 9] = f[0::3], f[1::3]
    transients = [TransientFastsim(grid, fr, point.V0, s.at_load.a) for s in point.contacts]
    n_lattice = max(t.traction.shape[1] for t in transients)
    traction = np.zeros((nc, grid.n_strips, n_lattice, 2))
    slip = np.zeros((nc, grid.n_strips, n_lattice))
    memory = np.zeros((nc, 3))
    spec = np.zeros((nc, 2))
    if code == kernel.TRANSIENT_FASTSIM:
        for i, (s, patch, contact_t) in enumerate(zip(point.contacts, patches, transients)):
            spec[i] = [contact_t.spacing, 1.0 if grid.bound == "parabolic" else 0.0]
            # one lattice length for all contact points: the kernel takes one array
            contact_t.traction = traction[i]
            contact_t.slip = slip[i]
            contact_t.memory = memory[i]
            steps = int(np.ceil(3 * 2 * s.at_load.a / (point.V0 * td.dt_s)))
            period = max(1, int(np.ceil(contact_t.spacing / (point.V0 * td.dt_s))))  # one shift
            history = np.zeros((period, 2))
            for k in range(steps):
                forces = contact_t.step(patch, s.xi, s.eta, s.phi, td.dt_s)
                history[k % period] = forces.F1, forces.F2
            # f0: the mean over a lattice period, so the ripple averages out of the offset
            contact[i, 8], contact[i, 9] = history.mean(axis=0)
    p = td.perturbation
    perturb = np.array([0 if p.contact_point == "I" or nc == 1 else 1, _DIRECTIONS[p.direction],
                        p.force_N * perturbation_scale, p.start_s, p.duration_s,
                        0.0 if p.shape == "half-sine" else 1.0])
    total = td.duration_s if duration is None else duration
    n_steps = int(round(total / td.dt_s))
    full_rate = tuple(td.full_rate_channels)
    every = 1 if full_rate else td.decimation     # full rate: decimate afterwards, identically
    n_out = n_steps // every + 1
    traces = np.full((n_out, 1 + 12 * nc), np.nan)
    start = time.perf_counter()
    if td.integrator == "exact-modal":
        Phi, G0, G1 = modal_discretisation(omega, zeta, td.dt_s)
        status, steps = kernel.integrate_exact_modal(Phi, G0, G1, Crel, Cw_out, Cr_out, contact,
                                                     law, friction, packed, spec, traction, slip,
                                                     memory, td.dt_s, n_steps, every,
                                                     perturb, 10.0, traces)
    else:
        status, steps = kernel.integrate(omega, zeta, Crel, Cw_out, Cr_out, contact, law, friction,
                                         packed, spec, traction, slip, memory, td.dt_s, n_steps,
                                         every, perturb, td.contact_update == "step", 10.0, traces)
    wall = time.perf_counter() - start
    kept = traces[~np.isnan(traces[:, 0])]
    channels = _channels(kept, nc)
    warning = rk4_step_warning(point, td.dt_s) if td.integrator == "rk4" else None
    full = {}
    if full_rate:
        full = {"time": kept[:, 0], **{name: channels[name] for name in full_rate}}
        kept = kept[::td.decimation]
        channels = _channels(kept, nc)
    c = channels
    return Trace(kept[:, 0], c["wheel_velocity_all"][:, 0], c["rail_velocity_all"][:, 0],
                 c["normal_force"], c["creepage"], c["penetration"], c["contact_force"],
                 c["wheel_velocity_all"], c["rail_velocity_all"], int(status), int(steps),
                 td.dt_s, wall, warning, full)


def _channels(rows: np.ndarray, nc: int) -> dict[str, np.ndarray]:
    """The kernel's trace rows split into named channels (see Trace)."""
    n = len(rows)
    per = rows[:, 1 + 6 * nc:].reshape(n, nc, 6)   # F3, creepages (2), penetration, F1, F2
    return {"wheel_velocity_all": rows[:, 1:1 + 3 * nc].reshape(n, nc, 3),
            "rail_velocity_all": rows[:, 1 + 3 * nc:1 + 6 * nc].reshape(n, nc, 3),
            "normal_force": per[:, :, 0], "creepage": per[:, :, 1:3], "penetration": per[:, :, 3],
            "contact_force": np.stack([per[:, :, 4], per[:, :, 5], per[:, :, 0]], axis=2)}
