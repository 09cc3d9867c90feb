"""Fixed-step RK4 integration of the coupled wheel/rail model with nonlinear contact
(paper Eqs. 4, 17-21).

All modes, wheel and rail, are mass-normalised modal oscillators; with
Crel = [R Phi_w, -R Phi_r] the relative displacement of wheel and rail in the contact
frames is u = Crel q, and the generalised forces of the contact forces f (on the wheel;
-f on the rail, Eq. 3) are Crel^T f, so

    q'' = -2 zeta w q' - w^2 q + Crel^T (f(q, q') + f_ext(t))

For each contact point: penetration delta = delta0 - u3 (Eq. 17), normal force
F3 = C_H delta^1.5, zero without contact (Eq. 18), creepages gamma_j = gamma_j0 + v_j / V0
(Eq. 19), the patch a, b scaled as (F3 / F30)^(1/3), creep forces from the law, and the
dynamic force f = F - f0 (Eq. 20) with f0 the law's own steady value.

Laws: 0 steady FASTSIM, 1 Polach, both evaluated at every RK stage (or once per step when
``per_step``); 2 transient FASTSIM, its memory advanced once per step, second order in dt
(see ``_transient_step``): the normal force and creepages at every stage, and the creep
forces F_n at the step's start, F_n+1 from the memory advanced to its end, (F_n + F_n+1) / 2
at mid-step. RK4 advances the memory after its first stage, from the mid-step creepage of
that stage's slopes (the second stage's state) with the traction bound at the end of the
step extrapolated from them; exact-modal after its predictor, from the mean of the step's
start and predicted end, with the bound at the predicted end.

Law 3, exact transient (Kalker's theory, ``kernels.exact.transient_step``; the optional
trailing argument ``exact``, packed as ``kernels.layout`` says): coupled as transient
FASTSIM is, its memory (tractions, local friction coefficients) advanced once per step at
the same point of the step, from the creepages at mid-step (their value over the step)
with the Hertz patch (a, b, F3) predicted at the step's end, on a grid fixed in the contact
frame whose capacity the patch may not outgrow (status EXACT_PATCH_OUTGREW; a solver that
does not converge: EXACT_FAILED); the patch may lose contact (no element centre inside:
zero forces, the memory cleared). Friction: mu0, Polach's Eq. 21 on the total creepage at
mid-step (one mu for the patch), or the local law per element.

With the early stop (``stop``), every ``STOP_EVERY`` steps the integrators hand the axial
and radial wheel velocity at contact point I to ``kernels.earlystop.watch``, which may end
the run (STOPPED_SETTLED, STOPPED_DECAYED, STOPPED_NO_GROWTH) at that step, a trace
row.

Tuned absorbers (``dynamics.absorber``; optional arguments, omitted without absorbers,
which compiles them out): each is one more mass-normalised coordinate s, its own
oscillator at its fixed-base tuning in omega and zeta, plus the coupling of
``absorber_forces``, evaluated wherever the contact forces are: the spring and dashpot
force F = k (u - s / sqrt(m)) + c (u' - s' / sqrt(m)) across it, u = psi^T q the wheel's
displacement at its attachment point, on the wheel's modes (-psi F) and on s (the part
k u + c u' beyond its fixed-base oscillator, over sqrt(m)). The exact-modal integrator
thus treats the coupling as it treats the contact forces (linear over the step).

The packed arrays' columns are named in ``kernels.layout``. The two integrators write
their steps out in full (docs/dynamics.md, "Speed of the kernels", says why);
``contact_forces`` is the same contact law as a function, for the driver and the tests.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from squeal_cli.kernels import exact as kx
from squeal_cli.kernels.earlystop import DECAYED, NO_GROWTH, SETTLED, new_watch, watch
from squeal_cli.kernels.fastsim import (fastsim_forces, fastsim_transient_midpoint,
                                       patch_friction)
from squeal_cli.kernels.friction import FALLING_LOCAL
from squeal_cli.kernels.layout import (ABS_C, ABS_INDEX, ABS_INV_SQRT_M, ABS_K, AUX_DELTA, AUX_ETA, AUX_F1, AUX_F2, AUX_F3, AUX_XI, COL_A0,
                                      COL_B0, COL_C_H, COL_DELTA0, COL_ETA0, COL_F10, COL_F20,
                                      COL_F30, COL_G, COL_PHI0, COL_V0, COL_XI0, EX_DIAG,
                                      EX_DX, EX_DY, EX_HALF_LENGTH, EX_HALF_WIDTH, EX_L_REG,
                                      EX_MAX_LINEAR, EX_MAX_NEWTON, EX_TOL, EX_UPSTREAM,
                                      EXACT_NOT_CONVERGED, EXACT_PATCH_TOO_LARGE, EXS_FAILURE,
                                      EXS_LARGEST, EXS_LINEAR, EXS_NEWTON, EXS_STEPS,
                                      FRICTION_CURVE, FRICTION_KIND, LAW_C11, LAW_C22,
                                      LAW_C23, LAW_CODE, N_AUX, PERTURB_CONTACT,
                                      PERTURB_DIRECTION, PERTURB_DURATION, PERTURB_FORCE,
                                      PERTURB_SHAPE, PERTURB_START, SPEC_PARABOLIC,
                                      SPEC_SPACING, STOP_EVERY, STOP_RULE)
from squeal_cli.kernels.polach import polach_forces
from squeal_cli.kernels.stack import align_stack

STEADY_FASTSIM = 0
POLACH = 1
TRANSIENT_FASTSIM = 2
EXACT_TRANSIENT = 3

STABLE_RUN = 0                 # the whole record integrated
DIVERGED_NAN = 1
DIVERGED_RUNAWAY = 2
LOST_CONTACT = 3
STOPPED_SETTLED = 4            # ended early by the stop rule (kernels.earlystop)
STOPPED_DECAYED = 5
EXACT_PATCH_OUTGREW = 6        # exact-transient: the patch outgrew its grid
EXACT_FAILED = 7               # exact-transient: the solver did not converge
STOPPED_NO_GROWTH = 8          # ended early: settled not above its level after the perturbation


@njit(cache=True, error_model="numpy")
def contact_forces(q, qd, Crel, contact, law, friction, grid, work, out_f, out_aux):
    """Dynamic contact forces f (3 n_c) in the contact frames for state (q, q').

    contact, law, friction: packed as ``kernels.layout`` says; grid: FASTSIM arrays packed
    by the driver; out_aux (n_c, N_AUX): F3, xi, eta, delta, F1, F2 (total forces).
    Transient-FASTSIM points get F1 = F2 = 0 (their forces come from the patch memory, see
    ``_transient_step``).
    """
    patch_scale = _patch_scales(contact)
    for i in range(contact.shape[0]):
        F3, xi, eta, delta, a, b, F1, F2 = _point(i, q, qd, Crel, contact, law, friction,
                                                  patch_scale)
        if F3 > 0.0 and int(law[i, LAW_CODE]) == STEADY_FASTSIM:
            F1, F2 = _steady_fastsim(i, a, b, F3, xi, eta, contact, law, friction, grid, work)
        _store(i, F3, xi, eta, delta, F1, F2, contact, out_f, out_aux)


@njit(cache=True, error_model="numpy")
def absorber_forces(q, qd, shape, absorber, g):
    """Add the tuned absorbers' coupling forces to the generalised forces g (n) at state
    (q, q'): shape (n_a, n), absorber (n_a, N_ABSORBER) as ``kernels.layout`` says (see
    the module notes). With the absorbers' fixed-base oscillators on the diagonal this
    makes q'' = -D q' - K q + g of ``dynamics.absorber.linear_matrices``."""
    n = q.shape[0]
    for a in range(absorber.shape[0]):
        u = 0.0
        ud = 0.0
        for m in range(n):
            u += shape[a, m] * q[m]
            ud += shape[a, m] * qd[m]
        j = int(absorber[a, ABS_INDEX])
        k = absorber[a, ABS_K]
        c = absorber[a, ABS_C]
        w = absorber[a, ABS_INV_SQRT_M]
        force = k * (u - w * q[j]) + c * (ud - w * qd[j])
        for m in range(n):
            g[m] -= shape[a, m] * force
        g[j] += (k * u + c * ud) * w


@njit(cache=True, error_model="numpy")
def _patch_scales(contact):
    """(C_H / F30)^(1/3) per contact point: the semi-axes scale as (F3 / F30)^(1/3) =
    (C_H / F30)^(1/3) sqrt(delta) (Hertz), without a power per evaluation."""
    out = np.empty(contact.shape[0])
    for i in range(contact.shape[0]):
        out[i] = (contact[i, COL_C_H] / contact[i, COL_F30]) ** (1.0 / 3.0)
    return out


@njit(cache=True, error_model="numpy")
def _point(i, q, qd, Crel, contact, law, friction, patch_scale):
    """Kinematics, Hertz and, for Polach's law, the creep forces at contact point i:
    (F3, xi, eta, delta, a, b, F1, F2) with F1 = F2 = 0 for the FASTSIM laws (a leaf but
    for the scalar Polach kernel: no reference counting)."""
    r = 3 * i
    u3 = 0.0
    v1 = 0.0
    v2 = 0.0
    for m in range(q.shape[0]):            # only the rows needed: no temporaries
        u3 += Crel[r + 2, m] * q[m]
        v1 += Crel[r, m] * qd[m]
        v2 += Crel[r + 1, m] * qd[m]
    V0 = contact[i, COL_V0]
    xi = contact[i, COL_XI0] + v1 / V0
    eta = contact[i, COL_ETA0] + v2 / V0
    delta = contact[i, COL_DELTA0] - u3
    F3, a, b = _hertz(delta, contact[i, COL_C_H], contact[i, COL_A0], contact[i, COL_B0],
                      patch_scale[i])
    F1 = 0.0
    F2 = 0.0
    if F3 > 0.0 and int(law[i, LAW_CODE]) == POLACH:
        F1, F2 = _polach(i, a, b, F3, xi, eta, contact, law, friction)
    return F3, xi, eta, delta, a, b, F1, F2


@njit(cache=True, error_model="numpy")
def _steady_fastsim(i, a, b, F3, xi, eta, contact, law, friction, grid, work):
    """Steady FASTSIM forces (F1, F2) at contact point i."""
    yn, x0n, xn, wn, shape, integral = grid
    F1, F2, M3 = fastsim_forces(a, b, F3, contact[i, COL_G], law[i, LAW_C11], law[i, LAW_C22],
                                law[i, LAW_C23], xi, eta, contact[i, COL_PHI0],
                                int(friction[FRICTION_KIND]), friction[FRICTION_CURVE:],
                                contact[i, COL_V0],
                                yn, x0n, xn, wn, shape, integral, 4, work)
    return F1, F2


@njit(cache=True, error_model="numpy")
def _polach(i, a, b, F3, xi, eta, contact, law, friction):
    """Polach's creep forces (F1, F2) at contact point i (scalar kernel, Eqs. 19-21)."""
    return polach_forces(a, b, F3, contact[i, COL_G], law[i, LAW_C11], law[i, LAW_C22],
                         law[i, LAW_C23], xi, eta, contact[i, COL_PHI0],
                         int(friction[FRICTION_KIND]), friction[FRICTION_CURVE:],
                         contact[i, COL_V0], 1.0, 1.0)


@njit(cache=True, error_model="numpy")
def _transient_step(i, u3, v1, v2, u3_mid, v1_mid, v2_mid, contact, law, friction, grid,
                    transient_spec, traction, slip, memory, patch_scale, dt):
    """Advance the transient-FASTSIM memory of contact point i over the step [t, t + dt];
    the creep forces (F1, F2) at t + dt.

    u3, v1, v2 (rows 3, 1, 2 of Crel q, Crel q'): the relative motion at t + dt, for the
    patch and its traction bound there; u3_mid, v1_mid, v2_mid: at t + dt / 2, for the
    traction rate (``kernels.fastsim.fastsim_transient_midpoint``). Both are predictions
    to O(dt^2), so the forces are second order in dt. Penetration, Hertz and creepages as
    Eqs. 17-19, the patch scaled as (F3 / F30)^(1/3).
    """
    V0 = contact[i, COL_V0]
    C_H, a0, b0 = contact[i, COL_C_H], contact[i, COL_A0], contact[i, COL_B0]
    xi0, eta0 = contact[i, COL_XI0], contact[i, COL_ETA0]
    F3, a, b = _hertz(contact[i, COL_DELTA0] - u3, C_H, a0, b0, patch_scale[i])
    F3_mid, a_mid, b_mid = _hertz(contact[i, COL_DELTA0] - u3_mid, C_H, a0, b0, patch_scale[i])
    F1, F2, M3 = fastsim_transient_midpoint(
        a, b, F3, xi0 + v1 / V0, eta0 + v2 / V0, a_mid, b_mid, F3_mid, xi0 + v1_mid / V0,
        eta0 + v2_mid / V0, contact[i, COL_G], law[i, LAW_C11], law[i, LAW_C22],
        law[i, LAW_C23], contact[i, COL_PHI0], int(friction[FRICTION_KIND]),
        friction[FRICTION_CURVE:], V0, grid[0],
        transient_spec[i, SPEC_PARABOLIC] > 0.5, transient_spec[i, SPEC_SPACING], dt,
        traction[i], slip[i], memory[i], False)      # slip rates: read by the local law only
    return F1, F2


@njit(cache=True, error_model="numpy")
def _exact_step(i, u3, v1, v2, contact, friction, patch_scale, dt, exact):
    """Advance the exact-transient memory of contact point i over the step [t, t + dt];
    the creep forces (F1, F2) at t + dt.

    u3 (row 3 of Crel q): at t + dt, for the patch (Hertz, Eq. 18, scaled as
    (F3 / F30)^(1/3)); v1, v2 (rows 1, 2 of Crel q'): at t + dt / 2, the creepages over
    the step (Eq. 19). Records the iterations and any failure in ``exact_stats``
    (``kernels.layout``); a failed step returns zero forces and leaves the memory."""
    (x, y, params, spectra, previous, inverse, traction, mu_memory, increment, pn, S, mu,
     state, stats) = exact
    V0 = contact[i, COL_V0]
    F3, a, b = _hertz(contact[i, COL_DELTA0] - u3, contact[i, COL_C_H], contact[i, COL_A0],
                      contact[i, COL_B0], patch_scale[i])
    xi = contact[i, COL_XI0] + v1 / V0
    eta = contact[i, COL_ETA0] + v2 / V0
    ratio = max(a / params[i, EX_HALF_LENGTH], b / params[i, EX_HALF_WIDTH])
    stats[i, EXS_LARGEST] = max(stats[i, EXS_LARGEST], ratio)
    if ratio > 1.0 + 1e-12:
        stats[i, EXS_FAILURE] = EXACT_PATCH_TOO_LARGE
        return 0.0, 0.0
    curve = friction[FRICTION_CURVE:]
    kind = int(friction[FRICTION_KIND])
    law = kx.FALLING_LOCAL if kind == FALLING_LOCAL else kx.COULOMB
    mu_patch = patch_friction(kind, curve, V0, xi, eta)
    F1, F2, M3, newton, linear, residual, n_in = kx.transient_step(
        x[i], y[i], params[i, EX_DX], params[i, EX_DY], a, b, F3, xi, eta,
        contact[i, COL_PHI0], V0 * dt, V0, spectra[i], previous[i], inverse[i],
        params[i, EX_DIAG:EX_DIAG + 2], params[i, EX_UPSTREAM:EX_UPSTREAM + 2], law,
        mu_patch, curve, params[i, EX_L_REG], params[i, EX_TOL],
        int(params[i, EX_MAX_NEWTON]), int(params[i, EX_MAX_LINEAR]), traction[i],
        mu_memory[i], increment[i], pn[i], S[i], mu[i], state[i])
    stats[i, EXS_STEPS] += 1.0
    stats[i, EXS_NEWTON] += newton
    stats[i, EXS_LINEAR] += linear
    if residual < 0.0:
        stats[i, EXS_FAILURE] = EXACT_NOT_CONVERGED
        return 0.0, 0.0
    return F1, F2


@njit(cache=True, error_model="numpy")
def _exact_status(exact):
    """STABLE_RUN, or the status of an exact-transient step that failed (``_exact_step``)."""
    stats = exact[13]
    for i in range(stats.shape[0]):
        if stats[i, EXS_FAILURE] == EXACT_PATCH_TOO_LARGE:
            return EXACT_PATCH_OUTGREW
        if stats[i, EXS_FAILURE] == EXACT_NOT_CONVERGED:
            return EXACT_FAILED
    return STABLE_RUN


@njit(cache=True, error_model="numpy")
def _hertz(delta, C_H, a0, b0, patch_scale):
    """Hertz (Eq. 18) at penetration delta: (F3, a, b), zero without contact."""
    F3 = 0.0
    scale = 0.0
    if delta > 0.0:
        root = math.sqrt(delta)
        F3 = C_H * (delta * root)                    # C_H delta^1.5
        scale = patch_scale * root                   # (F3 / F30)^(1/3)
    return F3, a0 * scale, b0 * scale


@njit(cache=True, error_model="numpy")
def _store(i, F3, xi, eta, delta, F1, F2, contact, out_f, out_aux):
    """The dynamic forces f = F - f0 (Eq. 20) and the auxiliary row of contact point i."""
    out_f[3 * i] = F1 - contact[i, COL_F10]
    out_f[3 * i + 1] = F2 - contact[i, COL_F20]
    out_f[3 * i + 2] = F3 - contact[i, COL_F30]
    out_aux[i, AUX_F3] = F3
    out_aux[i, AUX_XI] = xi
    out_aux[i, AUX_ETA] = eta
    out_aux[i, AUX_DELTA] = delta
    out_aux[i, AUX_F1] = F1
    out_aux[i, AUX_F2] = F2


@njit(cache=True, error_model="numpy", fastmath={"reassoc", "nsz"})
def integrate(omega, zeta, Crel, Cw_out, Cr_out, contact, law, friction, grid, transient_spec,
              traction, slip, memory, dt, n_steps, decimation, perturb, per_step,
              runaway, traces, stop, absorber_shape=None, absorber=None, exact=None):
    """RK4 from rest (q = q' = 0). Returns (status, steps done).

    Cw_out, Cr_out (3 n_c, n): wheel and rail velocity at every contact point in the track
    frame from q'; contact, law, friction, perturb, transient_spec: packed as
    ``kernels.layout`` says; traces (n_out, ``layout.trace_width(n_c, k)``): one row per
    ``decimation`` steps, its last k columns the first k modal velocities q' (k = 0 or
    more: the columns the caller allocated); runaway: |velocity| [m/s] of the wheel at
    contact I at which the run is declared diverged; stop: the early-stop rule
    (``kernels.earlystop``), which watches the wheel velocity at contact I every
    ``STOP_EVERY`` steps and may end the run (status STOPPED_SETTLED, STOPPED_DECAYED or
    STOPPED_NO_GROWTH) at a trace row; absorber_shape, absorber: the tuned absorbers
    (``kernels.layout``; omitted: none), whose coordinates are the last of omega, zeta;
    exact: the exact-transient contact (``kernels.layout``; omitted without it).

    Transient FASTSIM and exact transient (see the module notes): the memory is advanced
    once per step, at the second stage, from the relative motion there (mid-step) and
    extrapolated to the step's end from the first stage's slopes; the first step starts
    from the steady force (f = 0).

    The step is written out in this one function; ``contact_forces`` is the same contact
    law as a function.
    """
    align_stack()                          # its spills aligned (kernels.stack)
    n = omega.shape[0]
    nc = contact.shape[0]
    q = np.zeros(n)
    qd = np.zeros(n)
    X = np.zeros((2, n))                   # stage state: coordinates, velocities
    kq = np.zeros((4, n))                  # stage slopes
    kv = np.zeros((4, n))
    g = np.zeros(n)
    damping = np.empty(n)
    stiffness = np.empty(n)
    for m in range(n):                     # the same products as -2 zeta w q' - w^2 q
        damping[m] = -2.0 * zeta[m] * omega[m]
        stiffness[m] = omega[m] * omega[m]
    f = np.zeros(3 * nc)
    aux = np.zeros((nc, N_AUX))
    codes, patch_scale, work, any_transient = _setup(contact, law, grid)
    p_row = 3 * int(perturb[PERTURB_CONTACT]) + int(perturb[PERTURB_DIRECTION])
    p_start, p_length = perturb[PERTURB_START], perturb[PERTURB_DURATION]
    vw = np.zeros(3 * nc)
    vr = np.zeros(3 * nc)
    tangential = _steady_tangential(contact)
    watching, every, state, windows, blocks = _watching(stop)
    out = 0
    no_contact = 0
    fp = np.zeros(6)                       # f + perturbation, as six scalars below
    rows = _contact_rows(Crel)
    c0 = rows[0]
    c1 = rows[1]
    c2 = rows[2]
    c3 = rows[3]
    c4 = rows[4]
    c5 = rows[5]
    for step in range(n_steps):
        t = step * dt
        for stage in range(4):
            if stage == 0:
                ts = t
                h = 0.0
                km = 0
            else:
                h = 0.5 * dt if stage < 3 else dt
                ts = t + h
                km = stage - 1
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            s3 = 0.0
            s4 = 0.0
            s5 = 0.0
            e0 = 0.0
            e1 = 0.0
            e2 = 0.0
            e3 = 0.0
            e4 = 0.0
            e5 = 0.0
            # the pass written twice, with and without the step's end (extrapolated from
            # the first slopes, for the transient laws): one loop with the test inside it
            # cost a Polach step 5 % (LLVM did not unswitch it)
            if stage == 1 and any_transient:
                half_dt2 = 0.5 * dt * dt
                for m in range(n):
                    x0 = q[m] + h * kq[0, m]
                    x1 = qd[m] + h * kv[0, m]
                    X[0, m] = x0
                    X[1, m] = x1
                    s0 += c0[m] * x1
                    s1 += c1[m] * x1
                    s2 += c2[m] * x0
                    s3 += c3[m] * x1
                    s4 += c4[m] * x1
                    s5 += c5[m] * x0
                    xe = q[m] + dt * qd[m] + half_dt2 * kv[0, m]
                    ve = qd[m] + dt * kv[0, m]
                    e0 += c0[m] * ve
                    e1 += c1[m] * ve
                    e2 += c2[m] * xe
                    e3 += c3[m] * ve
                    e4 += c4[m] * ve
                    e5 += c5[m] * xe
            else:
                for m in range(n):
                    x0 = q[m] + h * kq[km, m]
                    x1 = qd[m] + h * kv[km, m]
                    X[0, m] = x0
                    X[1, m] = x1
                    s0 += c0[m] * x1
                    s1 += c1[m] * x1
                    s2 += c2[m] * x0
                    s3 += c3[m] * x1
                    s4 += c4[m] * x1
                    s5 += c5[m] * x0
            # contact forces at every stage, or once per step at its start, held over it;
            # transient FASTSIM: Hertz and creepages at every stage, its memory advanced once
            for i in range(nc):
                transient = codes[i] == TRANSIENT_FASTSIM or codes[i] == EXACT_TRANSIENT
                if stage > 0 and per_step and not transient:
                    continue
                r = 3 * i
                if i == 0:
                    v1 = s0
                    v2 = s1
                    u3 = s2
                else:
                    v1 = s3
                    v2 = s4
                    u3 = s5
                V0 = contact[i, COL_V0]
                xi = contact[i, COL_XI0] + v1 / V0
                eta = contact[i, COL_ETA0] + v2 / V0
                delta = contact[i, COL_DELTA0] - u3
                F3, a, b = _hertz(delta, contact[i, COL_C_H], contact[i, COL_A0],
                                  contact[i, COL_B0], patch_scale[i])
                F1 = 0.0
                F2 = 0.0
                if codes[i] == POLACH and F3 > 0.0:
                    F1, F2 = polach_forces(a, b, F3, contact[i, COL_G], law[i, LAW_C11],
                                           law[i, LAW_C22], law[i, LAW_C23], xi, eta,
                                           contact[i, COL_PHI0], int(friction[FRICTION_KIND]),
                                           friction[FRICTION_CURVE:], V0, 1.0, 1.0)
                elif codes[i] == STEADY_FASTSIM and F3 > 0.0:
                    F1, F2 = _steady_fastsim(i, a, b, F3, xi, eta, contact, law, friction,
                                             grid, work)
                elif transient:
                    if stage == 1:             # X: mid-step; the end from the first slopes
                        if i == 0:
                            v1e = e0
                            v2e = e1
                            u3e = e2
                        else:
                            v1e = e3
                            v2e = e4
                            u3e = e5
                        if codes[i] == TRANSIENT_FASTSIM:
                            tangential[1, i, 0], tangential[1, i, 1] = _transient_step(
                                i, u3e, v1e, v2e, u3, v1, v2, contact, law, friction, grid,
                                transient_spec, traction, slip, memory, patch_scale, dt)
                        elif exact is not None:
                            tangential[1, i, 0], tangential[1, i, 1] = _exact_step(
                                i, u3e, v1, v2, contact, friction, patch_scale, dt, exact)
                    if F3 > 0.0:               # F_n, (F_n + F_n+1) / 2 at mid-step, F_n+1
                        if stage == 0:
                            F1 = tangential[0, i, 0]
                            F2 = tangential[0, i, 1]
                        elif stage == 3:
                            F1 = tangential[1, i, 0]
                            F2 = tangential[1, i, 1]
                        else:
                            F1 = 0.5 * (tangential[0, i, 0] + tangential[1, i, 0])
                            F2 = 0.5 * (tangential[0, i, 1] + tangential[1, i, 1])
                f[r] = F1 - contact[i, COL_F10]
                f[r + 1] = F2 - contact[i, COL_F20]
                f[r + 2] = F3 - contact[i, COL_F30]
                aux[i, AUX_F3] = F3
                aux[i, AUX_XI] = xi
                aux[i, AUX_ETA] = eta
                aux[i, AUX_DELTA] = delta
                aux[i, AUX_F1] = F1
                aux[i, AUX_F2] = F2
            # the slopes, the generalised forces Crel^T (f + perturbation) from six scalars
            for r in range(3 * nc):
                fp[r] = f[r]
                if r == p_row and p_length > 0.0 and p_start <= ts <= p_start + p_length:
                    fp[r] += _perturbation_level(perturb, ts)
            f0 = fp[0]
            f1 = fp[1]
            f2 = fp[2]
            f3 = fp[3]
            f4 = fp[4]
            f5 = fp[5]
            if absorber is None:
                for m in range(n):
                    kq[stage, m] = X[1, m]
                    kv[stage, m] = (damping[m] * X[1, m] - stiffness[m] * X[0, m]
                                    + c0[m] * f0 + c1[m] * f1 + c2[m] * f2 + c3[m] * f3
                                    + c4[m] * f4 + c5[m] * f5)
            else:
                for m in range(n):
                    g[m] = (c0[m] * f0 + c1[m] * f1 + c2[m] * f2 + c3[m] * f3 + c4[m] * f4
                            + c5[m] * f5)
                absorber_forces(X[0], X[1], absorber_shape, absorber, g)
                for m in range(n):
                    kq[stage, m] = X[1, m]
                    kv[stage, m] = damping[m] * X[1, m] - stiffness[m] * X[0, m] + g[m]
        for m in range(n):
            q[m] += dt / 6.0 * (kq[0, m] + 2.0 * kq[1, m] + 2.0 * kq[2, m] + kq[3, m])
            qd[m] += dt / 6.0 * (kv[0, m] + 2.0 * kv[1, m] + 2.0 * kv[2, m] + kv[3, m])
        if any_transient:
            _next_step(tangential)
        if exact is not None:
            status = _exact_status(exact)
            if status != STABLE_RUN:
                return status, step + 1
        if step % decimation == 0:
            status, out = _record(step, dt, qd, aux, Cw_out, Cr_out, runaway, traces, out, vw, vr)
            if status != STABLE_RUN:
                return status, step + 1
        no_contact = _contact_lost(aux, no_contact)
        if no_contact * dt > 0.05:
            return LOST_CONTACT, step + 1
        if watching and step % every == 0:
            status = _watch_step((step + 1) * dt, Cw_out, qd, stop, state, windows, blocks)
            if status != STABLE_RUN:
                return status, step + 1
    return STABLE_RUN, n_steps


@njit(cache=True, error_model="numpy")
def _contact_rows(Crel):
    """Crel's 3 n_c rows (one or two contact points) as a (6, n) copy, zero-padded for one.

    ``integrate`` sums over the six rows with six scalar forces in one pass over the modes,
    and the relative motion's six rows in the same pass that forms a stage's state (one
    pass each instead of one per row: LLVM vectorises both; the rows-outer loop it did
    not); ``integrate_exact_modal`` likewise. More than two contact points is an error.
    """
    if Crel.shape[0] > 6:
        raise ValueError("time-domain kernels: at most two contact points")
    rows = np.zeros((6, Crel.shape[1]))
    for r in range(Crel.shape[0]):
        for m in range(Crel.shape[1]):
            rows[r, m] = Crel[r, m]
    return rows


@njit(cache=True, error_model="numpy")
def _watching(stop):
    """Whether the run watches for its early stop, every how many steps, and the
    statistics (``kernels.earlystop.new_watch``)."""
    state, windows, blocks = new_watch()
    return stop[STOP_RULE] > 0.5, max(int(stop[STOP_EVERY]), 1), state, windows, blocks


@njit(cache=True, error_model="numpy")
def _watch_step(t, Cw_out, qd, stop, state, windows, blocks):
    """Hand the early-stop rule the axial and radial wheel velocity at contact I at time t;
    STABLE_RUN to go on, else the status that ends the run."""
    axial = 0.0
    vz = 0.0
    for m in range(qd.shape[0]):
        axial += Cw_out[1, m] * qd[m]
        vz += Cw_out[2, m] * qd[m]
    verdict = watch(t, axial, -vz, stop, state, windows, blocks)
    if verdict == SETTLED:
        return STOPPED_SETTLED
    if verdict == DECAYED:
        return STOPPED_DECAYED
    if verdict == NO_GROWTH:
        return STOPPED_NO_GROWTH
    return STABLE_RUN


@njit(cache=True, error_model="numpy")
def _setup(contact, law, grid):
    """Per-run constants: law codes, patch scales, FASTSIM work array, any transient law."""
    nc = contact.shape[0]
    codes = np.empty(nc, dtype=np.int64)
    any_transient = False
    for i in range(nc):
        codes[i] = int(law[i, LAW_CODE])
        if codes[i] == TRANSIENT_FASTSIM or codes[i] == EXACT_TRANSIENT:
            any_transient = True
    work = np.zeros((grid[0].shape[0], grid[2].shape[0], 3))
    return codes, _patch_scales(contact), work, any_transient


@njit(cache=True, error_model="numpy")
def _steady_tangential(contact):
    """(2, n_c, 2) creep forces (F1, F2) of the transient law at the step's start and end,
    both the steady f0 at rest (the dynamic force f = 0 at the first step)."""
    nc = contact.shape[0]
    out = np.zeros((2, nc, 2))
    for k in range(2):
        for i in range(nc):
            out[k, i, 0] = contact[i, COL_F10]
            out[k, i, 1] = contact[i, COL_F20]
    return out


@njit(cache=True, error_model="numpy")
def _next_step(tangential):
    """The step's end becomes the next step's start."""
    for i in range(tangential.shape[1]):
        tangential[0, i, 0] = tangential[1, i, 0]
        tangential[0, i, 1] = tangential[1, i, 1]


@njit(cache=True, error_model="numpy")
def _perturbation_level(perturb, t):
    """The perturbation force at time t inside its window [N]."""
    level = perturb[PERTURB_FORCE]
    if perturb[PERTURB_SHAPE] == 0.0:
        level *= math.sin(math.pi * (t - perturb[PERTURB_START]) / perturb[PERTURB_DURATION])
    return level


@njit(cache=True, error_model="numpy")
def _record(step, dt, qd, aux, Cw_out, Cr_out, runaway, traces, out, vw, vr):
    """Record a decimated trace row after a step and check for NaN or a runaway wheel;
    vw, vr: work arrays (3 n_c). Returns (status, next trace row)."""
    nc = aux.shape[0]
    _velocities(Cw_out, qd, vw)
    speed = 0.0
    for c in range(3):
        if math.isnan(vw[c]):
            return DIVERGED_NAN, out
        speed = max(speed, abs(vw[c]))
    if speed > runaway:
        return DIVERGED_RUNAWAY, out
    if out < traces.shape[0]:
        _velocities(Cr_out, qd, vr)
        traces[out, 0] = (step + 1) * dt
        for c in range(3 * nc):
            traces[out, 1 + c] = vw[c]
            traces[out, 1 + 3 * nc + c] = vr[c]
        for i in range(nc):
            for c in range(N_AUX):
                traces[out, 1 + 6 * nc + N_AUX * i + c] = aux[i, c]
        base = 1 + 6 * nc + N_AUX * nc
        for m in range(traces.shape[1] - base):             # modal velocities, if wanted
            traces[out, base + m] = qd[m]
        out += 1
    return STABLE_RUN, out


@njit(cache=True, error_model="numpy")
def _contact_lost(aux, no_contact):
    """Steps in a row without contact at any point, after this one."""
    for i in range(aux.shape[0]):
        if aux[i, AUX_F3] > 0.0:
            return 0
    return no_contact + 1


@njit(cache=True, error_model="numpy")
def _velocities(C, qd, out):
    """out = C q' without a temporary."""
    for r in range(C.shape[0]):
        v = 0.0
        for m in range(qd.shape[0]):
            v += C[r, m] * qd[m]
        out[r] = v


@njit(cache=True, error_model="numpy", fastmath={"reassoc", "nsz"})
def integrate_exact_modal(Phi, G0, G1, Crel, Cw_out, Cr_out, contact, law, friction, grid,
                          transient_spec, traction, slip, memory, dt, n_steps, decimation,
                          perturb, runaway, traces, stop, absorber_shape=None, absorber=None,
                          exact=None):
    """Exact per-mode discretisation with the contact forces interpolated linearly over
    the step (predictor-corrector): x+ = Phi x + G0 g_n + G1 (g_n+1 - g_n), g = Crel^T f.
    Two contact evaluations per step instead of RK4's four. Arguments as ``integrate``;
    Phi (n, 2, 2), G0, G1 (n, 2) from ``modal_discretisation``. The absorbers' coupling
    (``absorber_forces``) is part of g, like the contact forces.

    Transient FASTSIM: the creep forces are F_n at the step's start (the steady force at
    the first step) and F_n+1 at the predicted end, from the memory advanced once per step
    with the traction rate at the mean of the start and the prediction (mid-step) and the
    bound at the prediction; the normal force is Hertz's at both. Exact transient
    likewise: the creepages at the mean, the patch at the prediction."""
    align_stack()                          # its spills aligned (kernels.stack)
    n = Phi.shape[0]
    nc = contact.shape[0]
    X = np.zeros((4, n))                   # q, q' at the step's start; predicted at its end
    f = np.zeros((2, 3 * nc))              # contact forces at the start and the end
    g = np.zeros((2, n))                   # their generalised forces (with the perturbation)
    aux = np.zeros((nc, N_AUX))
    codes, patch_scale, work, any_transient = _setup(contact, law, grid)
    p_row = 3 * int(perturb[PERTURB_CONTACT]) + int(perturb[PERTURB_DIRECTION])
    p_start, p_length = perturb[PERTURB_START], perturb[PERTURB_DURATION]
    vw = np.zeros(3 * nc)
    vr = np.zeros(3 * nc)
    qd = np.zeros(n)
    tangential = _steady_tangential(contact)
    at_start = np.zeros((nc, 3))           # transient: u3, v1, v2 at the step's start
    watching, every, state, windows, blocks = _watching(stop)
    out = 0
    no_contact = 0
    fp = np.zeros(6)                       # as in ``integrate``: six rows, six scalars
    rows = _contact_rows(Crel)
    c0 = rows[0]
    c1 = rows[1]
    c2 = rows[2]
    c3 = rows[3]
    c4 = rows[4]
    c5 = rows[5]
    for step in range(n_steps):
        t = step * dt
        for phase in range(2):             # 0: at (q, q'); 1: predicted (memory advanced)
            s = 2 * phase
            tp = t + dt if phase == 1 else t
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            s3 = 0.0
            s4 = 0.0
            s5 = 0.0
            for m in range(n):
                x0 = X[s, m]
                x1 = X[s + 1, m]
                s0 += c0[m] * x1
                s1 += c1[m] * x1
                s2 += c2[m] * x0
                s3 += c3[m] * x1
                s4 += c4[m] * x1
                s5 += c5[m] * x0
            for i in range(nc):
                r = 3 * i
                if i == 0:
                    v1 = s0
                    v2 = s1
                    u3 = s2
                else:
                    v1 = s3
                    v2 = s4
                    u3 = s5
                V0 = contact[i, COL_V0]
                xi = contact[i, COL_XI0] + v1 / V0
                eta = contact[i, COL_ETA0] + v2 / V0
                delta = contact[i, COL_DELTA0] - u3
                F3, a, b = _hertz(delta, contact[i, COL_C_H], contact[i, COL_A0],
                                  contact[i, COL_B0], patch_scale[i])
                F1 = 0.0
                F2 = 0.0
                if codes[i] == POLACH and F3 > 0.0:
                    F1, F2 = polach_forces(a, b, F3, contact[i, COL_G], law[i, LAW_C11],
                                           law[i, LAW_C22], law[i, LAW_C23], xi, eta,
                                           contact[i, COL_PHI0], int(friction[FRICTION_KIND]),
                                           friction[FRICTION_CURVE:], V0, 1.0, 1.0)
                elif codes[i] == STEADY_FASTSIM and F3 > 0.0:
                    F1, F2 = _steady_fastsim(i, a, b, F3, xi, eta, contact, law, friction,
                                             grid, work)
                elif codes[i] == TRANSIENT_FASTSIM or codes[i] == EXACT_TRANSIENT:
                    if phase == 0:
                        at_start[i, 0] = u3
                        at_start[i, 1] = v1
                        at_start[i, 2] = v2
                    elif codes[i] == TRANSIENT_FASTSIM:    # the end predicted; mid-step: the mean
                        tangential[1, i, 0], tangential[1, i, 1] = _transient_step(
                            i, u3, v1, v2, 0.5 * (at_start[i, 0] + u3),
                            0.5 * (at_start[i, 1] + v1), 0.5 * (at_start[i, 2] + v2), contact,
                            law, friction, grid, transient_spec, traction, slip, memory,
                            patch_scale, dt)
                    elif exact is not None:
                        tangential[1, i, 0], tangential[1, i, 1] = _exact_step(
                            i, u3, 0.5 * (at_start[i, 1] + v1), 0.5 * (at_start[i, 2] + v2),
                            contact, friction, patch_scale, dt, exact)
                    if F3 > 0.0:               # F_n at the start, F_n+1 at the end
                        F1 = tangential[phase, i, 0]
                        F2 = tangential[phase, i, 1]
                f[phase, r] = F1 - contact[i, COL_F10]
                f[phase, r + 1] = F2 - contact[i, COL_F20]
                f[phase, r + 2] = F3 - contact[i, COL_F30]
                if phase == 0:
                    aux[i, AUX_F3] = F3
                    aux[i, AUX_XI] = xi
                    aux[i, AUX_ETA] = eta
                    aux[i, AUX_DELTA] = delta
                    aux[i, AUX_F1] = F1
                    aux[i, AUX_F2] = F2
            for r in range(3 * nc):
                fp[r] = f[phase, r]
                if r == p_row and p_length > 0.0 and p_start <= tp <= p_start + p_length:
                    fp[r] += _perturbation_level(perturb, tp)
            f0 = fp[0]
            f1 = fp[1]
            f2 = fp[2]
            f3 = fp[3]
            f4 = fp[4]
            f5 = fp[5]
            for m in range(n):
                g[phase, m] = (c0[m] * f0 + c1[m] * f1 + c2[m] * f2 + c3[m] * f3 + c4[m] * f4
                               + c5[m] * f5)
            if absorber is not None:
                absorber_forces(X[s], X[s + 1], absorber_shape, absorber, g[phase])
            if phase == 0:                 # predictor: the forces held over the step
                for m in range(n):
                    X[2, m] = Phi[m, 0, 0] * X[0, m] + Phi[m, 0, 1] * X[1, m] + G0[m, 0] * g[0, m]
                    X[3, m] = Phi[m, 1, 0] * X[0, m] + Phi[m, 1, 1] * X[1, m] + G0[m, 1] * g[0, m]
        for m in range(n):                 # corrector: the forces linear over the step
            dg = g[1, m] - g[0, m]
            X[0, m] = X[2, m] + G1[m, 0] * dg
            X[1, m] = X[3, m] + G1[m, 1] * dg
        if any_transient:
            _next_step(tangential)
        if exact is not None:
            status = _exact_status(exact)
            if status != STABLE_RUN:
                return status, step + 1
        if step % decimation == 0 or (watching and step % every == 0):
            for m in range(n):
                qd[m] = X[1, m]
        if step % decimation == 0:
            status, out = _record(step, dt, qd, aux, Cw_out, Cr_out, runaway, traces, out, vw, vr)
            if status != STABLE_RUN:
                return status, step + 1
        no_contact = _contact_lost(aux, no_contact)
        if no_contact * dt > 0.05:
            return LOST_CONTACT, step + 1
        if watching and step % every == 0:
            status = _watch_step((step + 1) * dt, Cw_out, qd, stop, state, windows, blocks)
            if status != STABLE_RUN:
                return status, step + 1
    return STABLE_RUN, n_steps
