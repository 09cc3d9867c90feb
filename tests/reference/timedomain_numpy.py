"""Plain NumPy/Python twin of the RK4 time-domain kernel: the same right-hand side written
out directly, for Polach evaluated at each stage and for transient FASTSIM with its memory
advanced once per step (the mid-step creepage, the bound at the step's end), and for exact
transient contact the same with ``contact.exact.TransientExact`` stepped by hand."""

from __future__ import annotations

import numpy as np

from tests.reference.contact_numpy import TransientFastsimNumpy, polach_numpy


# The twin knows Polach's curve only: friction[1:4] = mu0, A, B (kernels.friction).
def polach_rhs(omega, zeta, Crel, contact, coeffs, friction, perturb):
    """rhs(t, q, q') -> (q', q'') of the coupled model with Polach contact forces."""
    nc = contact.shape[0]

    def forces(q, qd):
        u, v = Crel @ q, Crel @ qd
        f = np.zeros(3 * nc)
        for i in range(nc):
            delta0, C_H, F30, xi0, eta0, phi0, a0, b0, f10, f20, G, V0 = contact[i]
            delta = delta0 - u[3 * i + 2]
            F3 = C_H * delta ** 1.5 if delta > 0 else 0.0
            xi, eta = xi0 + v[3 * i] / V0, eta0 + v[3 * i + 1] / V0
            if F3 > 0:
                s = (F3 / F30) ** (1 / 3)
                F1, F2 = polach_numpy(a0 * s, b0 * s, F3, G, *coeffs[i], xi, eta, phi0,
                                      int(friction[0]), *friction[1:4], V0)
            else:
                F1 = F2 = 0.0
            f[3 * i:3 * i + 3] = [float(F1) - f10, float(F2) - f20, F3 - F30]
        return f

    def rhs(t, q, qd):
        f = forces(q, qd)
        k, d, amp, start, length, shape = perturb
        if length > 0 and start <= t <= start + length:
            f[3 * int(k) + int(d)] += amp * (np.sin(np.pi * (t - start) / length) if shape == 0 else 1)
        return qd, -2 * zeta * omega * qd - omega ** 2 * q + Crel.T @ f
    return rhs


def rk4_polach(omega, zeta, Crel, contact, coeffs, friction, dt, n_steps, perturb):
    """Returns the modal velocities after each step (n_steps, n)."""
    n = len(omega)
    rhs = polach_rhs(omega, zeta, Crel, contact, coeffs, friction, perturb)
    q, qd = np.zeros(n), np.zeros(n)
    out = np.zeros((n_steps, n))
    for step in range(n_steps):
        t = step * dt
        k1 = rhs(t, q, qd)
        k2 = rhs(t + dt / 2, q + dt / 2 * k1[0], qd + dt / 2 * k1[1])
        k3 = rhs(t + dt / 2, q + dt / 2 * k2[0], qd + dt / 2 * k2[1])
        k4 = rhs(t + dt, q + dt * k3[0], qd + dt * k3[1])
        q = q + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        qd = qd + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        out[step] = qd
    return out


def rk4_transient(omega, zeta, Crel, contact, coeffs, friction, spec, traction, slip, memory,
                  dt, n_steps, perturb):
    """RK4 with transient FASTSIM; the memory (traction, slip, memory as the kernel takes
    them: ring buffers) is copied. Stage 1 takes the creep forces F_n of the previous step's
    end (at the first step the steady f0); from its slopes the relative motion at mid-step
    (the second stage's state) and at the end (Taylor to dt^2) give the patch at mid-step
    and at the end, with which the memory is advanced once, to F_n+1; stages 2 and 3 take
    (F_n + F_n+1) / 2 and stage 4 F_n+1. Hertz and the creepages at every stage. Returns the
    modal velocities (n_steps, n) and the creep forces F_n+1 (n_steps, n_c, 2) after each
    step."""
    nc = contact.shape[0]
    patches = []
    for i in range(nc):
        head = int(memory[i, 1])
        twin = TransientFastsimNumpy(slip.shape[1], slip.shape[2], spec[i, 0],
                                      spec[i, 1] > 0.5)
        # the kernel's (2, ny, n) planes as the twin's (ny, n, 2); index 0: most upstream
        twin.p = np.roll(np.moveaxis(traction[i], 0, -1), -head, axis=1).copy()
        twin.speed = np.roll(slip[i], -head, axis=1).copy()
        twin.shift, twin.previous_integral = memory[i, 0], memory[i, 2]
        patches.append(twin)

    def advance(i, end, mid):
        return patches[i].step_midpoint(end, mid, contact[i, 10], *coeffs[i], contact[i, 5],
                                        int(friction[0]), *friction[1:4], contact[i, 11],
                                        dt)[:2]
    return _rk4_with_memory(omega, zeta, Crel, contact, advance, dt, n_steps, perturb)


def rk4_exact(omega, zeta, Crel, contact, solvers, nu, dt, n_steps, perturb):
    """RK4 with exact transient contact, coupled as ``rk4_transient``: the memory of each
    contact point's ``contact.exact.TransientExact`` (solvers, their memory set) advanced
    once per step by its ``step``, at the creepages of mid-step with the Hertz patch at the
    step's end; no loss of contact. Returns as ``rk4_transient``."""
    from squeal_cli.contact.tangential import ContactPatch

    def advance(i, end, mid):
        a, b, F3 = end[:3]
        s = solvers[i].step(ContactPatch(a, b, F3, contact[i, 10], nu), mid[3], mid[4],
                            contact[i, 5], dt)
        return s.F1, s.F2
    return _rk4_with_memory(omega, zeta, Crel, contact, advance, dt, n_steps, perturb)


def _rk4_with_memory(omega, zeta, Crel, contact, advance, dt, n_steps, perturb):
    """The RK4 of ``rk4_transient`` with ``advance(i, patch at the end, patch at
    mid-step)`` -> (F1, F2) at the step's end, each patch (a, b, F3, xi, eta)."""
    n, nc = len(omega), contact.shape[0]

    def patch(i, q, qd):
        delta0, C_H, F30, xi0, eta0, phi0, a0, b0, f10, f20, G, V0 = contact[i]
        u, v = Crel[3 * i + 2] @ q, Crel[3 * i:3 * i + 2] @ qd
        delta = delta0 - u
        F3 = C_H * delta ** 1.5 if delta > 0 else 0.0
        s = (F3 / F30) ** (1 / 3)
        return a0 * s, b0 * s, F3, xi0 + v[0] / V0, eta0 + v[1] / V0

    def rhs(t, q, qd, tangential):
        f = np.zeros(3 * nc)
        for i in range(nc):
            a, b, F3, xi, eta = patch(i, q, qd)
            F1, F2 = tangential[i] if F3 > 0 else (0.0, 0.0)
            f[3 * i:3 * i + 3] = [F1 - contact[i, 8], F2 - contact[i, 9], F3 - contact[i, 2]]
        k, d, amp, start, length, shape = perturb
        if length > 0 and start <= t <= start + length:
            f[3 * int(k) + int(d)] += amp * (np.sin(np.pi * (t - start) / length) if shape == 0 else 1)
        return qd, -2 * zeta * omega * qd - omega ** 2 * q + Crel.T @ f

    q, qd = np.zeros(n), np.zeros(n)
    F_start = contact[:, 8:10].copy()
    out, forces = np.zeros((n_steps, n)), np.zeros((n_steps, nc, 2))
    for step in range(n_steps):
        t = step * dt
        k1 = rhs(t, q, qd, F_start)
        q_mid, qd_mid = q + dt / 2 * k1[0], qd + dt / 2 * k1[1]
        q_end, qd_end = q + dt * qd + dt * dt / 2 * k1[1], qd + dt * k1[1]
        F_end = np.zeros((nc, 2))
        for i in range(nc):
            F_end[i] = advance(i, patch(i, q_end, qd_end), patch(i, q_mid, qd_mid))
        half = 0.5 * (F_start + F_end)
        k2 = rhs(t + dt / 2, q_mid, qd_mid, half)
        k3 = rhs(t + dt / 2, q + dt / 2 * k2[0], qd + dt / 2 * k2[1], half)
        k4 = rhs(t + dt, q + dt * k3[0], qd + dt * k3[1], F_end)
        q = q + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        qd = qd + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        out[step], forces[step] = qd, F_end
        F_start = F_end
    return out, forces
