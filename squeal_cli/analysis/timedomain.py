"""Time-domain simulation of one point: the driver around the RK4 kernel (Eqs. 4, 17-21).

Starts from the steady curving state (all modal coordinates zero, the contact at its
steady penetration and forces), applies the perturbation (paper: 100 N in the
transverse contact force) and integrates with fixed-step RK4. The steady forces f0 are
the law's own steady value, so that the dynamic force is zero at rest (Eq. 20): for
transient FASTSIM and exact transient the patch is first rolled at the steady creepage
until its memory is settled, and f0 is its force then.

Exact transient (``creep_force.law: exact-transient``, ``kernels.timedomain``): each
contact point's grid is ``exact_grid`` squared elements on the bounding box of its steady
ellipse enlarged ``exact_capacity`` times (``contact.exact.TransientExact``); a patch that
outgrows it during the run is a ValueError naming that key.

Tuned absorbers on the wheel (``dynamics.absorber``) are handed to the kernels as extra
coordinates with their coupling (``kernels.timedomain.absorber_forces``); without them
the kernels are called exactly as before.

Perturbation directions map to the contact frame of the chosen contact point:
longitudinal 1, lateral (transverse) 2, vertical (normal) 3.

With ``stop: settled`` (the default) the kernel ends the run once its limit cycle has
settled or its vibration has decayed (``kernels.earlystop``, STOP_SETTINGS below),
cross-checked with the point's CEA: no decay ends a run the CEA calls unstable, and no
limit cycle is settled while another unstable CEA frequency still grows under it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.linalg import expm

from squeal_cli.analysis.cea import (CEAResult, ContactLinearisation, complex_eigenvalue_analysis,
                                     feedback_matrix, linearise_contact)
from squeal_cli.analysis.model import PointModel
from squeal_cli.config import CreepForce
from squeal_cli.contact.exact import TransientExact, minimum_regularisation
from squeal_cli.contact.kalker import creep_coefficients
from squeal_cli.contact.tangential import ContactPatch, FastsimGrid, TransientFastsim
from squeal_cli.kernels import layout
from squeal_cli.kernels import timedomain as kernel
from squeal_cli.kernels.fastsim import transient_memory_size

_LAWS = {"fastsim": kernel.STEADY_FASTSIM, "polach": kernel.POLACH,
         "fastsim-transient": kernel.TRANSIENT_FASTSIM, "exact-transient": kernel.EXACT_TRANSIENT}
_DIRECTIONS = {"longitudinal": 0, "lateral": 1, "vertical": 2}
REASONS = {kernel.DIVERGED_NAN: "the state became NaN",
           kernel.DIVERGED_RUNAWAY: "the wheel velocity ran away (> 10 m/s)",
           kernel.LOST_CONTACT: "every contact point lost contact for more than 50 ms",
           kernel.EXACT_FAILED: "the exact contact solver did not converge"}
# what ended a run (Trace.stop_rule): its whole record, a settled limit cycle, a decay,
# a steady vibration not above its level after the perturbation (stop: settled), or a
# divergence
STOP_RULES = {kernel.STABLE_RUN: "end", kernel.STOPPED_SETTLED: "limit cycle",
              kernel.STOPPED_DECAYED: "decay", kernel.STOPPED_NO_GROWTH: "no growth",
              **{code: "divergence" for code in REASONS}}
EARLY_STOPS = (kernel.STOPPED_SETTLED, kernel.STOPPED_DECAYED, kernel.STOPPED_NO_GROWTH)

# The level after the perturbation is the RMS over [end + 5 ms, end + 15 ms); a record
# whose level has grown beyond GROWN times it is growing (analysis.limitcycle, and the
# early stop's settled rule).
EARLY_WINDOW_S = (0.005, 0.015)
GROWN = 1.5
# The early stop (analysis.time_domain.stop: settled; kernels.earlystop, docs/dynamics.md
# "Early stop"): levels over whole periods in windows of at least 2 ms and 4 periods; a
# limit cycle has settled when over the last half of the run (at least 40 ms and 50
# periods) the levels of the span's two halves agree within 0.1 dB for both components
# and their drift, extrapolated to the end of the record, stays within 0.1 dB, the larger
# one's windows within 1 dB, and no other unstable CEA frequency grew by more than 2 dB
# (10 ms blocks) nor, growing on at its rate to the end of the record, would add more
# than 0.1 dB to a level; a decay when the last 10 windows of both components are below
# half their level after the perturbation and not above (0.1 dB) the 10 before them; no
# growth (CEA stable) when both are flat over the span's thirds, not above that level and
# would not rise above it by the end of the record.
STOP_SETTINGS = {layout.STOP_TOLERANCE: 10 ** (0.1 / 20), layout.STOP_SPREAD: 10 ** (1 / 20),
                 layout.STOP_WINDOW: 2e-3, layout.STOP_WINDOW_PERIODS: 4,
                 layout.STOP_SPAN_FRACTION: 0.5, layout.STOP_SPAN_PERIODS: 50,
                 layout.STOP_SPAN_MIN: 0.04, layout.STOP_GROWN: GROWN,
                 layout.STOP_DECAYED: 0.5, layout.STOP_DECAY_WINDOWS: 10,
                 layout.STOP_BLOCK: 0.01, layout.STOP_SECONDARY_GROWTH: 10 ** (2 / 20),
                 layout.STOP_DRIFT_DB: 0.1, layout.STOP_SECONDARY_DB: 0.1}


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
    status_code: int            # kernels.timedomain: 0 ran (to its end or stopped early), else diverged
    steps: int
    dt: float
    wall_s: float
    warning: str | None = None
    stop_rule: str = "end"      # what ended the run (STOP_RULES); at steps * dt
    # channels kept at every time step (analysis.time_domain.full_rate_channels):
    # "time" and each channel by the name of its decimated field, e.g. "wheel_velocity_all"
    full_rate: dict = field(default_factory=dict)
    # (t, n_wheel_modes) wheel modal velocities q' [kg^1/2 m/s] (sensors, sound radiation)
    wheel_modal_velocity: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def axial(self) -> np.ndarray:
        """Axial wheel velocity (along the axle: y) [m/s]."""
        return self.wheel_velocity[:, 1]

    @property
    def radial(self) -> np.ndarray:
        """Radial wheel velocity at the contact (-z, outwards at the bottom) [m/s]."""
        return -self.wheel_velocity[:, 2]


# The exact-transient solver's tolerance in the time domain (max |Phi| over the largest
# traction bound, kernels.exact): 1e-6 instead of the library's 1e-8 makes a step 1.8
# times cheaper (case b point 100, 12^2 and 32^2) and moves the force by 1.6e-4 of its
# dynamic swing over 20 ms (docs/dynamics.md, "Exact transient contact").
EXACT_TOLERANCE = 1e-6
# The largest creep_force.exact_capacity and exact_grid the case schema takes
# (_outgrown's suggestion stays within them).
_CAPACITY_MAX, _GRID_MAX = (
    next(m.le for m in CreepForce.model_fields[key].metadata if getattr(m, "le", None))
    for key in ("exact_capacity", "exact_grid"))

RK4_LIMIT = 2.6          # |lambda dt| inside RK4's stability region (2.616 at worst with
                         # Re <= 0; 2.785 on the real axis, 2.828 on the imaginary axis)


def rk4_step_warning(point: PointModel, dt: float, trace: Trace | None = None,
                     law: str = "polach", n_strips: int = 25,
                     bound: str = "elliptic") -> str | None:
    """A warning when dt is beyond RK4's stability limit (|lambda| dt > RK4_LIMIT) for the
    stiffest state of the contact the run reaches; law: the case's creep-force law.

    The stiffest state is the contact stuck. For Polach and steady FASTSIM the creep force
    is then a damper with Kalker's linear creep slopes G ab C_jj / V0 (Eqs. 22-24 with no
    load coupling): an upper bound, which a run reaches only if a creepage passes close to
    zero. So when it is exceeded and the trace of the run at dt is given, the warning is
    decided on the largest |lambda| of A + B Gamma (Eq. 29) linearised as the CEA does
    (the case's law) at the rows of the trace where each contact was stiffest
    (``_creep_slope_estimate``). Transient FASTSIM stuck is a spring: a relative
    displacement u moves the traction of every element in the patch by -u / L_j, so
    F_j = -pi ab u_j / L_j = -(3 pi / 8) G b C_jj u_j (Kalker's flexibilities), relaxing
    only as the elements roll out (over about 2a / V0, far beyond a step). On the paper's
    cases at 5e-6 s: damper bound 2.5 (case a) and 3.9 (case b), reached at most 0.9 in
    the runs (case b, point 100, Polach); spring 0.18; every limit cycle converged
    (docs/dynamics.md). Each bound is first tried as a norm bound (``_fastest_bound``), which
    needs no eigenvalues."""
    gamma = _stuck(point, law)
    if _fastest_bound(point, gamma) * dt <= RK4_LIMIT:
        return None                         # certainly within (no eigenvalue problem)
    stuck = _fastest(point, gamma)
    if stuck * dt <= RK4_LIMIT:
        return None
    if law in ("fastsim-transient", "exact-transient") or trace is None:
        kind = "spring" if law in ("fastsim-transient", "exact-transient") else "damper"
        return (f"RK4 time step beyond its stability limit with the contact stuck (a {kind}: "
                f"|lambda| dt = {stuck * dt:.1f} > {RK4_LIMIT}, an upper bound; certainly safe: "
                f"{RK4_LIMIT / stuck:.2g} s)")
    fastest, when = _stiffest_state(point, trace, law, n_strips, bound)
    if fastest * dt <= RK4_LIMIT:
        return None
    return (f"RK4 time step beyond its stability limit at the stiffest contact state of this run "
            f"(|lambda| dt = {fastest * dt:.1f} > {RK4_LIMIT}, linearised at t = {when:.4g} s): "
            f"limit-cycle levels may be wrong; use integrator exact-modal, or a smaller dt_s "
            f"(for that state: {RK4_LIMIT / fastest:.2g} s)")


def _stuck(point: PointModel, law: str) -> np.ndarray:
    """Gamma (Eq. 24) of the contacts stuck at their steady load: Hertz's k_H normal, and
    tangentially Kalker's creep slopes as a damper or, for transient FASTSIM, the stiffness
    of its memory as a spring (see ``rk4_step_warning``; for exact transient the elastic
    shift stiffness 4 G sqrt(ab) / (2 - nu) of the patch stuck, Mindlin's, issue 15)."""
    n = len(point.contacts)
    beta = np.zeros((3 * n, 3 * n))                  # on the relative velocities
    alpha = np.zeros((3 * n, 3 * n))                 # on the relative displacements
    for i, c in enumerate(point.contacts):
        k = creep_coefficients(c.at_load.a / c.at_load.b, point.nu)
        for j, C in enumerate((k.C11, k.C22)):
            if law == "fastsim-transient":
                alpha[3 * i + j, 3 * i + j] = -3.0 * np.pi / 8.0 * point.G * c.at_load.b * C
            elif law == "exact-transient":           # the elastic shift (Mindlin) stiffness
                alpha[3 * i + j, 3 * i + j] = (-4.0 * point.G * np.sqrt(c.at_load.a * c.at_load.b)
                                               / (2.0 - point.nu))
            else:
                beta[3 * i + j, 3 * i + j] = -point.G * c.at_load.a * c.at_load.b * C / point.V0
        alpha[3 * i + 2, 3 * i + 2] = -c.at_load.k_H
    return np.hstack([beta, alpha]) @ point.coupled.relative_output()


def _fastest_bound(point: PointModel, Gamma: np.ndarray) -> float:
    """An upper bound of the largest |lambda| of A + B Gamma [1/s] without its eigenvalues:
    the row-sum norm of D (A + B Gamma) D^-1 (similar, so the same eigenvalues, each at most
    any induced norm), D scaling every coordinate state by its mode's omega so that an
    oscillator's block has entries of order omega rather than omega^2. On the paper's cases
    with transient FASTSIM stuck it is 1.6-2.0 / dt at 5e-6 s (the eigenvalues: 0.18 / dt),
    which spares the eigenvalue problem of every point (about 6 ms)."""
    A, B = point.coupled.matrices()
    vel, pos = point.coupled.state_indices()
    scale = np.ones(A.shape[0])
    scale[pos] = np.sqrt(np.maximum(np.abs(A[vel, pos]), 1e-300))   # omega of each mode
    S = scale[:, None] * (A + B @ Gamma) / scale[None, :]
    return float(np.max(np.sum(np.abs(S), axis=1)))


def _fastest(point: PointModel, feedback) -> float:
    """The largest |lambda| of A + B Gamma [1/s]; feedback: Gamma, or the contact
    linearisations to build it from (``analysis.cea.feedback_matrix``)."""
    A, B = point.coupled.matrices()
    Gamma = feedback if isinstance(feedback, np.ndarray) else feedback_matrix(point, feedback)
    return float(np.max(np.abs(np.linalg.eigvals(A + B @ Gamma))))


def _creep_slope_estimate(point: PointModel, trace: Trace) -> np.ndarray:
    """(t, n_c) estimate of the creep slope of each contact along the run [N s/m]: Kalker's
    G ab C / V0 of the patch at the traced load (C the larger of C11, C22), times the
    secant slope of Polach's adhesion curve relative to its initial slope,
    (eps / (1 + eps^2) + atan eps) / (2 eps) with eps = pi G ab C' |gamma| / (4 mu0 F3)
    (C' the smaller: the steeper estimate); zero without contact."""
    out = np.zeros(trace.normal_force.shape)
    for i, c in enumerate(point.contacts):
        k = creep_coefficients(c.at_load.a / c.at_load.b, point.nu)
        F3 = trace.normal_force[:, i]
        touching = F3 > 0.0
        area = c.at_load.a * c.at_load.b * (np.where(touching, F3, 0.0) / c.normal_load) ** (2 / 3)
        s = np.hypot(trace.creepage[:, i, 0], trace.creepage[:, i, 1])
        eps = np.pi * point.G * area * min(k.C11, k.C22) * s / (
            4.0 * point.friction.mu0 * np.where(touching, F3, 1.0))
        secant = np.ones_like(eps)
        big = eps > 1e-6
        e = eps[big]
        secant[big] = (e / (1.0 + e * e) + np.arctan(e)) / (2.0 * e)
        out[:, i] = np.where(touching, point.G * area * max(k.C11, k.C22) * secant / point.V0, 0.0)
    return out


def _stiffest_state(point: PointModel, trace: Trace, law: str, n_strips: int,
                    bound: str) -> tuple[float, float]:
    """The largest |lambda| [1/s] of the run's linearisations at the trace rows where each
    contact's creep slope estimate peaks, and the time of the stiffest."""
    rows = sorted(set(int(r) for r in np.argmax(_creep_slope_estimate(point, trace), axis=0)))
    fastest, when = 0.0, float(trace.time[0])
    for row in rows:
        lins = []
        for i, c in enumerate(point.contacts):
            F3 = float(trace.normal_force[row, i])
            if F3 <= 0.0:
                lins.append(ContactLinearisation(np.zeros(2), 0.0, np.zeros(2), np.zeros((2, 2))))
                continue
            state = replace(c, normal_load=F3, xi=float(trace.creepage[row, i, 0]),
                            eta=float(trace.creepage[row, i, 1]), at_load=c.hertz.at_load(F3))
            lins.append(linearise_contact(point, state, law, n_strips, bound))
        value = _fastest(point, lins)
        if value > fastest:
            fastest, when = value, float(trace.time[row])
    return fastest, when


def modal_discretisation(omega: np.ndarray, zeta: np.ndarray, dt: float):
    """Exact discretisation of each mass-normalised mode q'' + 2 zeta w q' + w^2 q = g with
    g linear over the step (Van Loan's augmented exponential): (Phi (n, 2, 2), G0, G1 (n, 2))
    with x+ = Phi x + G0 g_n + G1 (g_n+1 - g_n), x = (q, q')."""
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
             perturbation_scale: float = 1.0, cea: CEAResult | None = None) -> Trace:
    """Integrate one point as its case's ``analysis.time_domain`` says. With ``stop:
    settled`` the run ends once its limit cycle has settled or its vibration decayed
    (``kernels.earlystop``), cross-checked with the point's CEA where the case runs one:
    no decay ends a run that the CEA calls unstable, and no limit cycle is settled while
    another of its unstable modes still grows. cea: the point's CEA when the caller has
    it (else computed here, if the case enables the CEA and the run may stop early)."""
    td = case.analysis.time_domain
    law_name = case.creep_force.law
    cf = case.creep_force
    grid = FastsimGrid(cf.n_strips, cf.n_elements, cf.traction_bound)
    c = point.coupled
    R = c.R
    Crel = np.hstack([R @ c.Phi_w, -R @ c.Phi_r])
    omega = np.concatenate([c.omega_w, c.omega_r])
    zeta = np.concatenate([c.zeta_w, c.zeta_r])
    absorbers = ()                         # the kernels' optional absorber arguments
    if c.absorbers:
        omega, zeta, Crel, absorbers = _with_absorbers(c, omega, zeta, Crel)
    n_w = c.n_wheel
    nc = len(point.contacts)
    Cw_out = np.zeros((3 * nc, len(omega)))
    Cw_out[:, :n_w] = c.Phi_w
    Cr_out = np.zeros((3 * nc, len(omega)))
    Cr_out[:, n_w:n_w + c.n_rail] = c.Phi_r
    contact = np.zeros((nc, layout.N_CONTACT_COLS))
    law = np.zeros((nc, layout.N_LAW_COLS))
    fr = point.friction
    friction = np.concatenate(([float(fr.code)], fr.curve))
    code = _LAWS[law_name]
    if code == kernel.POLACH and fr.kind == "falling-local":
        raise ValueError("local falling friction needs FASTSIM")
    patches = [ContactPatch(s.at_load.a, s.at_load.b, s.normal_load, point.G, point.nu)
               for s in point.contacts]
    for i, (s, patch) in enumerate(zip(point.contacts, patches)):
        coeffs = patch.coefficients
        row = contact[i]
        row[layout.COL_DELTA0], row[layout.COL_C_H] = s.at_load.approach, s.at_load.C_H
        row[layout.COL_F30] = s.normal_load
        row[layout.COL_XI0], row[layout.COL_ETA0], row[layout.COL_PHI0] = s.xi, s.eta, s.phi
        row[layout.COL_A0], row[layout.COL_B0] = s.at_load.a, s.at_load.b
        row[layout.COL_G], row[layout.COL_V0] = point.G, point.V0   # f10, f20: below
        law[i, layout.LAW_CODE] = code
        law[i, [layout.LAW_C11, layout.LAW_C22, layout.LAW_C23]] = (coeffs.C11, coeffs.C22,
                                                                  coeffs.C23)
    # the law's own steady forces, so that the dynamic force is zero at rest
    f = np.zeros(3 * nc)
    aux = np.zeros((nc, layout.N_AUX))
    work = np.zeros((grid.n_strips, grid.n_elements, 3))
    packed = _packed_grid(grid)
    kernel.contact_forces(np.zeros(len(omega)), np.zeros(len(omega)), Crel, contact, law,
                          friction, packed, work, f, aux)
    contact[:, layout.COL_F10], contact[:, layout.COL_F20] = f[0::3], f[1::3]
    exact = ()                             # the kernels' optional exact-transient argument
    if code == kernel.EXACT_TRANSIENT:
        exact, f0 = exact_operands(point, cf, td.dt_s)
        contact[:, layout.COL_F10], contact[:, layout.COL_F20] = f0[:, 0], f0[:, 1]
    # the lattice (TransientFastsim's default capacity 1.6, plus the kernel's VECTOR_BLOCK
    # elements) holds a patch up to about 1.9 times the steady one (7 times the load); a
    # larger one stops the run with the kernel's ValueError
    transients = [TransientFastsim(grid, fr, point.V0, s.at_load.a) for s in point.contacts]
    n_lattice = max(t.slip.shape[1] for t in transients)
    traction = np.zeros((nc, 2, grid.n_strips, n_lattice))
    slip = np.zeros((nc, grid.n_strips, n_lattice))
    memory = np.zeros((nc, transient_memory_size(grid.n_strips, n_lattice)))
    spec = np.zeros((nc, layout.N_SPEC))
    if code == kernel.TRANSIENT_FASTSIM:
        for i, (s, patch, contact_t) in enumerate(zip(point.contacts, patches, transients)):
            spec[i, layout.SPEC_SPACING] = contact_t.spacing
            spec[i, layout.SPEC_PARABOLIC] = 1.0 if grid.bound == "parabolic" else 0.0
            # one lattice length for all contact points: the kernel takes one array
            contact_t.traction = traction[i]
            contact_t.slip = slip[i]
            contact_t.memory = memory[i]
            # f0: the settled memory's mean over a lattice period (the ripple averages out)
            contact[i, layout.COL_F10], contact[i, layout.COL_F20] = contact_t.settle(
                patch, s.xi, s.eta, s.phi, td.dt_s)
    p = td.perturbation
    perturb = np.zeros(layout.N_PERTURB)
    perturb[layout.PERTURB_CONTACT] = 0 if p.contact_point == "I" or nc == 1 else 1
    perturb[layout.PERTURB_DIRECTION] = _DIRECTIONS[p.direction]
    perturb[layout.PERTURB_FORCE] = p.force_N * perturbation_scale
    perturb[layout.PERTURB_START], perturb[layout.PERTURB_DURATION] = p.start_s, p.duration_s
    perturb[layout.PERTURB_SHAPE] = 0.0 if p.shape == "half-sine" else 1.0
    total = td.duration_s if duration is None else duration
    n_steps = int(round(total / td.dt_s))
    full_rate = tuple(td.full_rate_channels)
    every = 1 if full_rate else td.decimation     # full rate: decimate afterwards, identically
    n_out = n_steps // every + 1
    traces = np.empty((n_out, layout.trace_width(nc, n_w)))   # + wheel modal velocities
    traces[:, 0] = np.nan              # the kernel fills rows 0, 1, ... with their times
    if cea is None and td.stop == "settled" and case.analysis.cea.enabled:
        cea = complex_eigenvalue_analysis(point, cf.cea_law, case.analysis.cea.max_freq_hz,
                                          cf.n_strips, cf.traction_bound, cf.exact_grid)
    stop = _stop_rule(td, p.start_s + p.duration_s, cea, n_steps * td.dt_s)
    optional = absorbers
    if exact:                                  # after the absorbers' places (None: none)
        optional = (absorbers or (None, None)) + (exact,)
    start = time.perf_counter()
    if td.integrator == "exact-modal":
        Phi, G0, G1 = modal_discretisation(omega, zeta, td.dt_s)
        status, steps = kernel.integrate_exact_modal(Phi, G0, G1, Crel, Cw_out, Cr_out, contact,
                                                     law, friction, packed, spec, traction, slip,
                                                     memory, td.dt_s, n_steps, every,
                                                     perturb, 10.0, traces, stop, *optional)
    else:
        status, steps = kernel.integrate(omega, zeta, Crel, Cw_out, Cr_out, contact, law, friction,
                                         packed, spec, traction, slip, memory, td.dt_s, n_steps,
                                         every, perturb, td.contact_update == "step", 10.0, traces,
                                         stop, *optional)
    wall = time.perf_counter() - start
    if status == kernel.EXACT_PATCH_OUTGREW:
        raise ValueError(_outgrown(cf.exact_capacity, cf.exact_grid, steps * td.dt_s))
    written = int(np.count_nonzero(~np.isnan(traces[:, 0])))      # rows 0 .. written - 1
    kept = traces[:written] if 2 * written > n_out else traces[:written].copy()  # not all rows
    channels = _channels(kept, nc)
    full = {}
    if full_rate:
        full = {"time": kept[:, 0], **{name: channels[name] for name in full_rate}}
        kept = kept[::td.decimation]
        channels = _channels(kept, nc)
    c = channels
    trace = Trace(kept[:, 0], c["wheel_velocity_all"][:, 0], c["rail_velocity_all"][:, 0],
                  c["normal_force"], c["creepage"], c["penetration"], c["contact_force"],
                  c["wheel_velocity_all"], c["rail_velocity_all"],
                  0 if status in EARLY_STOPS else int(status),
                  int(steps), td.dt_s, wall, warning=None, full_rate=full,
                  stop_rule=STOP_RULES[int(status)],
                  wheel_modal_velocity=c["wheel_modal_velocity"])
    if td.integrator == "rk4":              # no rows (stopped at once): the bound alone
        warning = rk4_step_warning(point, td.dt_s, trace if len(trace.time) else None, law_name,
                                   cf.n_strips, cf.traction_bound)
        if warning:
            trace = replace(trace, warning=warning)
    return trace


def exact_operands(point: PointModel, cf, dt: float) -> tuple[tuple, np.ndarray]:
    """The packed exact-transient argument of the kernels (``kernels.layout``) for the
    contact points of ``point`` with the case's ``creep_force`` settings cf at time step dt
    [s], each patch's memory settled at its steady creepages, and its mean forces then f0
    (n_c, 2) [N] (``TransientExact.settle``; near saturation the settled force ripples
    about its mean, by about 0.05 % of mu0 F3 on 16^2 at eta = 0.003). Raises ValueError
    for settings the solver cannot use (local falling friction too steep for the grid)."""
    n, nc = cf.exact_grid, len(point.contacts)
    fr = point.friction
    solvers, patches = [], []
    for s in point.contacts:
        patch = ContactPatch(s.at_load.a, s.at_load.b, s.normal_load, point.G, point.nu)
        solver = TransientExact(fr, point.V0, s.at_load.a, s.at_load.b, n=n,
                                capacity=cf.exact_capacity, tol=EXACT_TOLERANCE)
        if fr.kind == "falling-local":
            # the element problems unique up to the largest pressure the grid holds
            top = ContactPatch(solver.grid.half_length, solver.grid.half_width,
                               s.normal_load * cf.exact_capacity ** 3, point.G, point.nu)
            needed = minimum_regularisation(top, solver.grid, fr, steady=False)
            if solver.regularisation_m < needed:
                raise ValueError(f"creep_force.exact_grid: local falling friction on {n} x {n} "
                                 f"elements needs a relaxation length of {needed:.3g} m, above "
                                 f"the solver's {solver.regularisation_m:.3g} m: use a coarser "
                                 f"grid")
        solvers.append(solver)
        patches.append(patch)
    ops = [t.operands(p, dt) for t, p in zip(solvers, patches)]
    params = np.zeros((nc, layout.N_EXACT))
    f0 = np.zeros((nc, 2))
    for i, (s, solver, patch, op) in enumerate(zip(point.contacts, solvers, patches, ops)):
        g = solver.grid
        params[i, [layout.EX_DX, layout.EX_DY, layout.EX_HALF_LENGTH, layout.EX_HALF_WIDTH]] = (
            g.dx, g.dy, g.half_length, g.half_width)
        params[i, layout.EX_DIAG:layout.EX_DIAG + 2] = op[7]
        params[i, layout.EX_UPSTREAM:layout.EX_UPSTREAM + 2] = op[8]
        params[i, [layout.EX_L_REG, layout.EX_TOL, layout.EX_MAX_NEWTON, layout.EX_MAX_LINEAR]] = (
            solver.regularisation_m, solver.tol, solver.max_newton, solver.max_linear)
        f0[i] = solver.settle(patch, s.xi, s.eta, s.phi, dt)
    stack = lambda k: np.ascontiguousarray(np.stack([op[k] for op in ops]))  # noqa: E731
    memory = [np.ascontiguousarray(np.stack([getattr(t, name) for t in solvers]))
              for name in ("traction", "mu_memory", "increment")]
    exact = (stack(0), stack(1), params, stack(4), stack(5), stack(6), *memory,
             np.zeros((nc, n, n)), np.zeros((nc, 2, n, n)), np.zeros((nc, n, n)),
             np.zeros((nc, n, n), dtype=np.int64), np.zeros((nc, layout.N_EXACT_STATS)))
    return exact, f0


def _outgrown(capacity: float, grid: int, when: float) -> str:
    """The error of a run whose patch outgrew the exact-transient grid (the run stops at
    the first step whose patch does not fit, so the load it would have reached is not
    known): what to set next, exact_capacity one step up (+0.4, up to the schema's
    largest) with exact_grid raised in proportion, which keeps the steady patch on the
    same number of elements (12 on 1.3 -> 16 on 1.7: 9.2 and 9.4 per axis)."""
    message = (f"creep_force.exact_capacity: the contact patch outgrew the exact-transient "
               f"grid at t = {when:.4g} s: its normal load passed {capacity ** 3:.3g} times the "
               f"steady load (the grid's half-axes are {capacity:g} times the steady "
               f"semi-axes, and the patch grows as the load^(1/3))")
    if capacity >= _CAPACITY_MAX:
        return (f"{message}; {capacity:g} is the largest exact_capacity (the patch on "
                f"{grid / capacity:.2g} of the grid's {grid} elements per axis)")
    bigger = min(_CAPACITY_MAX, round(capacity + 0.4, 2))
    n = min(_GRID_MAX, int(np.ceil(grid * bigger / capacity - 1e-9)))
    return (f"{message}: raise exact_capacity, e.g. to {bigger:g} (room for {bigger ** 3:.3g} "
            f"times the steady load), and exact_grid with it, to {n} (now {grid}), to keep the "
            f"steady patch on about as many elements per axis ({n / bigger:.2g}; now "
            f"{grid / capacity:.2g})")


def _with_absorbers(c, omega: np.ndarray, zeta: np.ndarray, Crel: np.ndarray):
    """The kernels' coordinates with the tuned absorbers of model ``c`` appended (their
    fixed-base oscillators; no contact force acts on them) and their packed arguments
    (absorber_shape (n_a, n), absorber (n_a, N_ABSORBER), ``kernels.layout``)."""
    n_modes, n_a = len(omega), c.n_absorbers
    shape = np.zeros((n_a, n_modes + n_a))
    packed = np.zeros((n_a, layout.N_ABSORBER))
    for k, a in enumerate(c.absorbers):
        shape[k, :c.n_wheel] = a.shape
        packed[k, [layout.ABS_K, layout.ABS_C, layout.ABS_INV_SQRT_M, layout.ABS_INDEX]] = (
            a.stiffness, a.dashpot, 1.0 / np.sqrt(a.mass), n_modes + k)
    omega = np.concatenate([omega, [a.omega for a in c.absorbers]])
    zeta = np.concatenate([zeta, [a.damping_ratio for a in c.absorbers]])
    Crel = np.hstack([Crel, np.zeros((Crel.shape[0], n_a))])
    return omega, zeta, Crel, (shape, packed)


def _stop_rule(td, perturbation_end: float, cea: CEAResult | None,
               end: float | None = None) -> np.ndarray:
    """The packed early-stop rule of a run (``kernels.layout`` STOP_*): the case's rule,
    STOP_SETTINGS, the samples of the decimated trace, the window after the perturbation,
    the end of the record [s] (end; default the case's duration_s), and from the CEA (where
    it ran) whether a decay may end the run (not when an eigenvalue is unstable) and the
    frequencies of the unstable eigenvalues (the largest growth first)."""
    stop = np.zeros(layout.N_STOP)
    stop[layout.STOP_RULE] = 1.0 if td.stop == "settled" else 0.0
    stop[layout.STOP_EVERY] = td.decimation
    for column, value in STOP_SETTINGS.items():
        stop[column] = value
    stop[layout.STOP_EARLY_START] = perturbation_end + EARLY_WINDOW_S[0]
    stop[layout.STOP_EARLY_END] = perturbation_end + EARLY_WINDOW_S[1]
    stop[layout.STOP_END] = td.duration_s if end is None else end
    unstable = [e.freq_hz for e in (cea.unstable if cea is not None else ()) if e.freq_hz > 0]
    unstable = unstable[:layout.MAX_STOP_FREQUENCIES]
    stop[layout.STOP_DECAY_ALLOWED] = 0.0 if cea is not None and cea.unstable else 1.0
    stop[layout.STOP_N_FREQUENCIES] = len(unstable)
    stop[layout.STOP_FREQUENCIES:layout.STOP_FREQUENCIES + len(unstable)] = unstable
    return stop


def _channels(rows: np.ndarray, nc: int) -> dict[str, np.ndarray]:
    """The kernel's trace rows split into named channels (see Trace)."""
    n = len(rows)
    base = layout.trace_width(nc)
    per = rows[:, 1 + 6 * nc:base].reshape(n, nc, layout.N_AUX)
    F3 = per[:, :, layout.AUX_F3]
    return {"wheel_modal_velocity": rows[:, base:],
            "wheel_velocity_all": rows[:, 1:1 + 3 * nc].reshape(n, nc, 3),
            "rail_velocity_all": rows[:, 1 + 3 * nc:1 + 6 * nc].reshape(n, nc, 3),
            "normal_force": F3,
            "creepage": per[:, :, [layout.AUX_XI, layout.AUX_ETA]],
            "penetration": per[:, :, layout.AUX_DELTA],
            "contact_force": np.stack([per[:, :, layout.AUX_F1], per[:, :, layout.AUX_F2], F3],
                                      axis=2)}
