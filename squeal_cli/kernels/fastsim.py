"""FASTSIM, Kalker's simplified theory of rolling contact, steady state.

One sweep over the contact ellipse, discretised in ``ny`` strips across (y) and ``nx``
elements along each strip (x, the rolling direction; the leading edge is at +x). The
elements are graded towards both edges (boundaries at x0 cos(pi k / nx)); the traction
lives at element centres. In full sliding with spin the slope of the force against the
creepage converges only to first order in nx (the projection onto the bound turns the
traction direction in explicit steps): about +45 % at nx = 25, +14 % at 100, +3 % at 400
for the paper's tread with 3 1/m spin; linearise with a fine grid. Material enters at the leading edge free of
traction and flows towards -x at the rolling speed V0. In adhesion the traction
obeys dp/dt = V0 dp/dx - V0 g with the traction gradient

    g = (xi / L1 - phi y / L3,  eta / L2 + phi x / L3)

from Kalker's three flexibilities (L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G),
L3 = pi a sqrt(a/b) / (4 C23 G)), blended into CONTACT's single creepage-weighted
flexibility as the contact saturates (see the code). In steady rolling dp/dt = 0, so
along a strip p_k = p_up - d g, with d the distance to the upstream node (half an
element for the first): Kalker's FASTSIM recursion, here with tractions at element
centres (second-order accurate in adhesion). Where |p| exceeds the traction bound mu p_n the
traction is scaled onto the bound (slip). The bound (elliptic or parabolic) is
normalised so that it integrates exactly to F3 on the grid, so full sliding gives
|F| = mu F3 (without spin; with spin the Coulomb limit is approached as the adhesion
zone shrinks).

Local falling friction applies the friction curve (Eq. 21 or a table,
``kernels.friction``) to each element's slip speed s = L V0 / d (|p_trial| - mu p_n),
with CONTACT's creepage-weighted single flexibility L, taken from the previous pass
(``local_passes`` passes, starting from the rigid slip). In transient FASTSIM an element's
slip speed in a step is L_eff / dt times its traction's excess over the bound it sat at
(mu of its previous slip speed), and the traction is projected onto mu of that speed: an
excess over the new bound would add L p_n (mu_prev - mu) / dt, a feedback of gain
L p_n |d mu / d w| / dt that keeps the force from converging in dt (docs/contact.md).

Transient FASTSIM (``fastsim_transient_forces``): each strip carries a lattice of elements attached to the wheel surface,
spacing ``spacing``, that moves through the patch at V0 towards -x. An element
accumulates traction only while its centre is inside the ellipse; in adhesion
dp/dt = -V0 g, integrated over the part of the step spent inside the patch (an element
that enters during the step gets only that fraction, with the spin gradient at the
middle of that part), and where |p| exceeds mu p_n it slips onto the bound. Following the
material, there is no advection error: the traction history is exact in time to
O(dt), for any ratio of V0 dt to the spacing. This is CONTACT's non-steady FASTSIM
(Vollebregt, CONTACT user guide: rolled distance per step equal to the element size)
generalised to other ratios. An element straddling the trailing edge keeps its
traction, bounded at the middle of its part still in contact, so it fades out. Over a
time-varying step, ``fastsim_transient_midpoint`` takes the traction rate from the patch
at mid-step and the bound from the patch at the step's end: second order in dt (the
time-domain kernels; with one patch for both it is ``fastsim_transient_forces``). Elements
entering and leaving make the force ripple at V0 / spacing and above, by about 1e-3 of
mu F3 in full sliding (falling as 1 / n_elements); linearise with the steady kernel.
Memory: ``traction`` (2, ny, n_lattice) [Pa] (p_x and p_y apart), ``slip`` (ny, n_lattice)
[m/s] and ``memory`` (``transient_memory_size(ny, n_lattice)``, zeros to start) = [lattice
shift in [0, spacing) [m], index of the most upstream element, discrete integral of the
bound shape of the previous step, then per strip the first and last lattice positions
that touched it, then the step's scratch (strip ranges, sums, lattice positions; its
values mean nothing between steps)]. The lattice must be
longer than the patch (the wrapper checks). Strips scale with b.

Forces are on the body whose creepages are given (the wheel, creepage = (wheel - rail
velocity) / V0, Eq. 19): F = sum p dA, M3 = sum (x p_y - y p_x) dA.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from squeal_cli.kernels.friction import CURVE_MU0, FALLING, FALLING_LOCAL, friction_mu
from squeal_cli.kernels.stack import align_stack


@njit(cache=True)
def patch_friction(friction_kind, curve, V0, xi, eta):
    """mu of the whole patch: mu0, or the friction curve (Eq. 21 or a table,
    ``kernels.friction``) at the slip speed of the total creepage (kind FALLING)."""
    if friction_kind == FALLING:
        return friction_mu(curve, V0 * math.sqrt(xi * xi + eta * eta))
    return curve[CURVE_MU0]


@njit(cache=True)
def flexibilities(a, b, F3, G, C11, C22, C23, xi, eta, phi, mu):
    """FASTSIM flexibilities (L1, L2, L3, L) [m/Pa].

    Kalker's L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G), L3 = pi a sqrt(a/b)/(4 C23 G), blended
    into CONTACT's creepage-weighted single flexibility
    L = (xi^2 + eta^2 + w^2) / (xi^2/L1 + eta^2/L2 + w^2/L3), w = 3 pi a phi / 32, with the
    weight smoothstep(min(1, f/3)), f = |linear-theory force| / (mu F3): a C1-smooth
    variant of CONTACT's blending (Vollebregt 2022, which weighs by the creepage over a
    characteristic creepage): Kalker's slopes at small creepage, and in sliding a force
    along the rigid slip, as Coulomb's law requires.
    """
    L1 = 8.0 * a / (3.0 * C11 * G)
    L2 = 8.0 * a / (3.0 * C22 * G)
    L3 = math.pi * a * math.sqrt(a / b) / (4.0 * C23 * G)
    w3 = phi * 3.0 * math.pi * a / 32.0
    den = xi * xi / L1 + eta * eta / L2 + w3 * w3 / L3
    L = (xi * xi + eta * eta + w3 * w3) / den if den > 0.0 else L1
    fx = C11 * xi
    fy = C22 * eta + math.sqrt(a * b) * C23 * phi
    t = min(1.0, G * a * b * math.sqrt(fx * fx + fy * fy) / (mu * F3) / 3.0)
    blend = t * t * (3.0 - 2.0 * t)          # smoothstep: no kink in the derivatives
    return ((1.0 - blend) * L1 + blend * L, (1.0 - blend) * L2 + blend * L,
            (1.0 - blend) * L3 + blend * L, L)


@njit(cache=True, inline="always")
def _onto_bound(px, py, bound):
    """Scale the traction (px, py) onto the bound where it exceeds it (slip); also return
    the excess |p| - bound, 0 in adhesion."""
    m2 = px * px + py * py
    if m2 > bound * bound:
        m = math.sqrt(m2)
        f = bound / m
        return px * f, py * f, m - bound
    return px, py, 0.0


@njit(cache=True)
def transient_memory_size(n_strips, n_lattice):
    """Length of transient FASTSIM's ``memory`` (module notes): 3 + 2 n_strips of state and
    7 n_strips + n_lattice of scratch, so that a step allocates nothing."""
    return 3 + 9 * n_strips + n_lattice


@njit(cache=True)
def fastsim_forces(a, b, F3, G, C11, C22, C23, xi, eta, phi, friction_kind, curve,
                   V0, yn, x0n, xn, wn, shape, shape_integral, local_passes, state):
    """Steady creep forces (F1, F2, M3) [N, N, N m] on the wheel by FASTSIM.

    a, b: semi-axes [m] (a along rolling); F3 [N]; G [Pa]; C11, C22, C23: Kalker's
    coefficients; xi, eta [-], phi [1/m]: creepages; friction_kind, curve: where friction
    applies and its curve (kernels.friction); V0 [m/s]; yn, x0n: normalised strip centres
    and half-lengths (ny,); xn, wn: element centres and lengths along a strip, normalised to
    its half-length, from the leading edge (nx,); shape: normalised traction bound at the
    element centres (ny, nx); shape_integral: its integral over the unit ellipse;
    local_passes: passes of the local-friction iteration; state: (ny, nx, 3) work array,
    left holding the tractions p_x, p_y [Pa] and slip speeds [m/s] of local friction.
    """
    ny, nx = shape.shape
    if F3 <= 0.0 or a <= 0.0 or b <= 0.0:
        for j in range(ny):
            for k in range(nx):
                state[j, k, 0] = 0.0
                state[j, k, 1] = 0.0
                state[j, k, 2] = 0.0
        return 0.0, 0.0, 0.0
    mu_patch = patch_friction(friction_kind, curve, V0, xi, eta)
    L1, L2, L3, L_eff = flexibilities(a, b, F3, G, C11, C22, C23, xi, eta, phi, mu_patch)
    gx0 = xi / L1
    gy0 = eta / L2
    g3 = phi / L3
    p_scale = F3 / (a * b * shape_integral)
    local = friction_kind == FALLING_LOCAL
    dy = 2.0 * b / ny
    passes = 1
    if local:
        passes = local_passes
        for j in range(ny):
            y = b * yn[j]
            x0 = a * x0n[j]
            for k in range(nx):
                wx = xi - phi * y
                wy = eta + phi * x0 * xn[k]
                state[j, k, 2] = V0 * math.sqrt(wx * wx + wy * wy)
    F1 = 0.0
    F2 = 0.0
    M3 = 0.0
    for _ in range(passes):
        F1 = 0.0
        F2 = 0.0
        M3 = 0.0
        for j in range(ny):
            y = b * yn[j]
            x0 = a * x0n[j]
            gx = gx0 - g3 * y
            scale = mu_patch * p_scale
            px = 0.0
            py = 0.0
            sx = 0.0
            sy = 0.0
            sm = 0.0
            x_up = x0
            for k in range(nx):
                x = x0 * xn[k]
                w = x0 * wn[k]
                d = x_up - x                      # distance to the upstream node
                px -= d * gx
                py -= d * (gy0 + g3 * 0.5 * (x + x_up))
                if local:
                    bound = friction_mu(curve, state[j, k, 2]) * p_scale * shape[j, k]
                else:
                    bound = scale * shape[j, k]
                px, py, excess = _onto_bound(px, py, bound)
                if local:
                    slip = L_eff * V0 / d * excess
                    state[j, k, 0] = px
                    state[j, k, 1] = py
                    state[j, k, 2] = slip
                sx += px * w
                sy += py * w
                sm += (x * py - y * px) * w
                x_up = x
            F1 += sx
            F2 += sy
            M3 += sm
    return F1 * dy, F2 * dy, M3 * dy


@njit(cache=True)
def fastsim_transient_forces(a, b, F3, G, C11, C22, C23, xi, eta, phi, friction_kind, curve,
                             V0, yn, parabolic, spacing, dt, traction, slip, memory):
    """Advance the patch by dt [s] and return the creep forces (F1, F2, M3) on the wheel.

    Arguments as for ``kernels.fastsim.fastsim_forces``; ``parabolic``: True for the
    parabolic traction bound, else elliptic; spacing [m]: lattice spacing; traction,
    slip, memory: the patch memory, updated in place. The inputs are held over the step
    (``fastsim_transient_midpoint`` with the same patch at mid-step and at the end).
    """
    return fastsim_transient_midpoint(a, b, F3, xi, eta, a, b, F3, xi, eta, G, C11, C22, C23,
                                      phi, friction_kind, curve, V0, yn, parabolic,
                                      spacing, dt, traction, slip, memory)


@njit(cache=True)
def fastsim_transient_settle(a, b, F3, G, C11, C22, C23, xi, eta, phi, friction_kind, curve,
                             V0, yn, parabolic, spacing, dt, steps, period,
                             traction, slip, memory, slip_rates=True):
    """Roll the patch ``steps`` steps of dt [s] at constant inputs (arguments as
    ``fastsim_transient_forces``; slip_rates as ``fastsim_transient_midpoint``) and return
    the mean creep forces (F1, F2) over the last ``period`` steps (with fewer steps than
    that, the missing ones count as zero)."""
    history = np.zeros((period, 2))
    for k in range(steps):
        F1, F2, _ = fastsim_transient_midpoint(a, b, F3, xi, eta, a, b, F3, xi, eta, G, C11,
                                               C22, C23, phi, friction_kind, curve, V0, yn,
                                               parabolic, spacing, dt, traction, slip, memory,
                                               slip_rates)
        history[k % period, 0] = F1
        history[k % period, 1] = F2
    return history[:, 0].sum() / period, history[:, 1].sum() / period


@njit(cache=True, inline="always")
def _edge_element(traction, slip, j, here, x, x0, a, yn2, y, half, travel, gx, gy0, g3, local,
                  mu_patch, curve, p_scale, parabolic, L_eff, dt, sx, sy, sm,
                  integral):
    """One lattice element of transient FASTSIM in general position (possibly entering the
    patch during the step, or clipped by its edge): advance its traction, return the
    running sums (sx, sy, sm, integral) with its part added."""
    if x >= x0:                                # centre not yet in contact
        return sx, sy, sm, integral
    lo = max(x - half, -x0)
    hi = min(x + half, x0)
    weight = hi - lo
    x_eff = 0.5 * (lo + hi)                    # where the element touches
    r2 = 1.0 - (x_eff / a) ** 2 - yn2
    if r2 <= 0.0:
        return sx, sy, sm, integral
    shape = r2 if parabolic else math.sqrt(r2)
    integral += shape * weight
    # the part of this step the element spent inside the patch
    inside = 1.0
    if x + travel > x0:
        inside = (x0 - x) / travel
    px = traction[0, j, here] - inside * gx
    py = traction[1, j, here] - inside * (gy0 + g3 * (x + 0.5 * travel * inside))
    if local:                                  # the slip over the bound the traction sat
        bound = friction_mu(curve, slip[j, here]) * p_scale * shape        # at, then mu of it
        excess = math.sqrt(px * px + py * py) - bound
        speed = L_eff * excess / dt if excess > 0.0 else 0.0
        if speed > 0.0:
            px, py, _ = _onto_bound(px, py, friction_mu(curve, speed) * p_scale * shape)
        slip[j, here] = speed
    else:
        px, py, excess = _onto_bound(px, py, mu_patch * p_scale * shape)
        slip[j, here] = L_eff * excess / dt if excess > 0.0 else 0.0
    traction[0, j, here] = px
    traction[1, j, here] = py
    sx += px * weight
    sy += py * weight
    sm += (x_eff * py - y * px) * weight
    return sx, sy, sm, integral


@njit(cache=True, error_model="numpy", fastmath={"reassoc", "nsz", "contract"})
def _patch_update(traction_x, traction_y, slip, work, head, spacing, yn, b, gx0, gy0, g3,
                  travel, inv_travel, inv_a, bound_scale, parabolic, slip_scale, skip,
                  slip_rates):
    """The traction update of every lattice element touching each strip, with one mu for
    the patch (bound_scale = mu p_scale), on the planes of p_x and p_y (``traction_x``,
    ``traction_y``, (n_strips, n_lattice) each; two arrays, not one interleaved: the
    vector loop then loads and stores them without shuffles) and of the slip rates.
    ``work`` (the step's scratch, ``fastsim_transient_midpoint``): strip j's first and last
    lattice positions and its half length x0 at work[3 j:3 j + 3]; the lattice positions
    x_top - i spacing [m] at work[7 ny + i] (loaded, not converted from the index: AVX2 has
    no vector int64-to-double conversion); strip j's sums of p_x w, p_y w,
    (x p_y - y p_x) w and shape w (w = 0 out of contact) are written to
    work[3 ny + 4 j:3 ny + 4 j + 4].

    The update of ``_edge_element`` written without branches (the clipped extent, the
    part of the step inside the patch, the sqrt and the division taken for every element,
    the result selected where the element is in contact) and run in place over the
    contiguous pieces of the ring buffer (one, as the caller pads the ranges to whole
    VECTOR_BLOCKs and rolls the ring), so that it vectorises with no scalar remainder
    (multiply-adds contracted to FMAs, round-off only); x_eff / a, (x0 - x) / travel and
    L_eff excess / dt as products with inv_a = 1 / a, inv_travel = 1 / travel and
    slip_scale = L_eff / dt (passed in, so that the compiler cannot turn them back into
    divisions). Reassociating the sums (for the vector loop) changes them by round-off
    only. ``skip``: update nothing (the local law, whose mu differs from element to
    element; docs/dynamics.md says why it is called then). ``slip_rates``: False leaves
    ``slip`` as it is (its stores were 5-10 % of a step)."""
    align_stack()                              # its spills aligned (kernels.stack)
    ny = yn.shape[0]
    n = slip.shape[1]
    half = 0.5 * spacing
    for j in range(ny):
        first = int(work[3 * j])
        last = int(work[3 * j + 1])
        x0 = work[3 * j + 2]
        yn2 = yn[j] * yn[j]
        y = b * yn[j]
        gx = gx0 - g3 * y
        sx = 0.0
        sy = 0.0
        sm = 0.0
        si = 0.0
        s0 = head + first
        if s0 >= n:
            s0 -= n
        count = 0 if skip else last + 1 - first
        i0 = first
        while count > 0:                       # up to the wrap, then from slot 0
            piece = min(count, n - s0)
            base = max(s0, 0)                      # >= 0: no negative-index wrap-around
            at = max(i0, 0)
            for k in range(piece):
                q = base + k
                x = work[7 * ny + at + k]
                lo = max(x - half, -x0)
                hi = min(x + half, x0)
                x_eff = 0.5 * (lo + hi)            # where the element touches
                r2 = 1.0 - (x_eff * inv_a) ** 2 - yn2
                # in contact: centre past the leading edge, inside the ellipse (& not and:
                # a short-circuit stops the vectorisation)
                active = (x < x0) & (r2 > 0.0)
                shape = r2 if parabolic else math.sqrt(max(r2, 0.0))   # finite everywhere;
                weight = hi - lo if active else 0.0     # out of contact, weight 0 drops it
                inside = min(1.0, (x0 - x) * inv_travel)   # the part of the step in contact
                old_x = traction_x[j, q]
                old_y = traction_y[j, q]
                px = old_x - inside * gx
                py = old_y - inside * (gy0 + g3 * (x + 0.5 * travel * inside))
                bound = bound_scale * shape
                # _onto_bound
                m2 = px * px + py * py
                over = m2 > bound * bound
                m = math.sqrt(m2)
                f = bound / m
                px = px * f if over else px
                py = py * f if over else py
                traction_x[j, q] = px if active else old_x
                traction_y[j, q] = py if active else old_y
                if slip_rates:
                    slip_new = (m - bound) * slip_scale if over else 0.0
                    slip[j, q] = slip_new if active else slip[j, q]
                sx += px * weight
                sy += py * weight
                sm += x_eff * py * weight          # minus y sx, after the loop
                si += shape * weight
            count -= piece
            i0 += piece
            s0 = 0
        work[3 * ny + 4 * j] = sx
        work[3 * ny + 4 * j + 1] = sy
        work[3 * ny + 4 * j + 2] = sm - y * sx
        work[3 * ny + 4 * j + 3] = si


# Doubles per vector register with AVX-512 (a multiple of AVX2's 4): transient FASTSIM
# extends each strip's lattice range to whole blocks of this many elements (downstream,
# or upstream where the lattice ends). The added elements are out of contact and
# ``_patch_update`` leaves them as they are, but its vector loop has no scalar remainder,
# which on strips of 8-26 elements took about a third of the update.
VECTOR_BLOCK = 8


@njit(cache=True)
def _zero_slots(traction, slip, j, head, first, last):
    """Zero strip j's traction and slip at lattice positions first..last (slot head + i,
    mod n); a separate function, so that the caller's loop over the strips, which calls
    it only when a strip's range shrinks, stays free of stores into the memory."""
    n = slip.shape[1]
    for i in range(first, last + 1):
        s = head + i
        if s >= n:
            s -= n
        traction[0, j, s] = 0.0
        traction[1, j, s] = 0.0
        slip[j, s] = 0.0


@njit(cache=True)
def _rolled(traction, slip, head, new_head):
    """Roll the lattice's slots of the ring buffer (in place) so that its head moves from
    ``head`` to ``new_head``: lattice position i stays at slot head + i (mod n). Returns
    new_head. Each row goes through one buffer (np.roll would allocate one per row)."""
    ny, n = slip.shape
    shift = (new_head - head) % n
    row = np.empty(n)
    for j in range(ny):
        for plane in (traction[0, j], traction[1, j], slip[j]):
            row[:] = plane
            plane[shift:] = row[:n - shift]
            plane[:shift] = row[n - shift:]
    return new_head


@njit(cache=True, error_model="numpy")
def fastsim_transient_midpoint(a, b, F3, xi, eta, a_m, b_m, F3_m, xi_m, eta_m, G, C11, C22,
                               C23, phi, friction_kind, curve, V0, yn, parabolic,
                               spacing, dt, traction, slip, memory, slip_rates=True):
    """Advance the patch from t to t + dt [s]; the creep forces (F1, F2, M3) at t + dt.

    a, b, F3, xi, eta: the patch at t + dt (which elements touch it, the traction bound
    mu p_n, with mu of Eq. 21 at those creepages); a_m, b_m, F3_m, xi_m, eta_m: the patch
    at t + dt / 2, for the traction rate dp/dt = -V0 g (the creepages and flexibilities):
    the memory's increment over the step is then the midpoint rule, second order in dt,
    and the bound is applied where the step ends. A mid-step patch without contact takes
    the end's. slip_rates: False leaves ``slip`` unwritten where the patch has one mu
    (Polach's law or mu0; nothing reads it there: the time-domain kernels pass False, and
    so does the roll-in, ``fastsim_transient_settle``, for those laws); the local law
    always keeps it (its memory). Other arguments as ``fastsim_transient_forces``.
    """
    align_stack()                              # its spills aligned (kernels.stack)
    ny, n = slip.shape
    if memory.shape[0] < transient_memory_size(ny, n):
        raise ValueError("transient FASTSIM: memory needs 3 + 9 n_strips + n_lattice entries "
                         "(transient_memory_size)")
    # move the lattice by V0 dt; a new, traction-free element enters upstream
    shift = memory[0] + V0 * dt
    head = int(memory[1])
    moved = 0
    while shift >= spacing:
        shift -= spacing
        head = (head - 1) % n
        moved += 1
        for j in range(ny):
            traction[0, j, head] = 0.0
            traction[1, j, head] = 0.0
            slip[j, head] = 0.0
    memory[0] = shift
    memory[1] = head
    if a > 0.5 * (n - 2) * spacing:                   # not every element would be seen
        raise ValueError("transient FASTSIM: the patch is longer than its lattice (the "
                         "normal load grew beyond the lattice's capacity)")
    if F3 <= 0.0 or a <= 0.0 or b <= 0.0:
        traction[...] = 0.0
        slip[...] = 0.0
        for j in range(ny):                            # no strip touches the lattice
            memory[3 + 2 * j] = 0.0
            memory[4 + 2 * j] = -1.0
        return 0.0, 0.0, 0.0
    mu_patch = patch_friction(friction_kind, curve, V0, xi, eta)
    if F3_m <= 0.0 or a_m <= 0.0 or b_m <= 0.0:       # no contact at mid-step: the end's
        a_m, b_m, F3_m, xi_m, eta_m = a, b, F3, xi, eta
    mu_m = patch_friction(friction_kind, curve, V0, xi_m, eta_m)
    L1, L2, L3, L_eff = flexibilities(a_m, b_m, F3_m, G, C11, C22, C23, xi_m, eta_m, phi, mu_m)
    gx0 = V0 * dt * xi_m / L1
    gy0 = V0 * dt * eta_m / L2
    g3 = V0 * dt * phi / L3
    local = friction_kind == FALLING_LOCAL
    # traction bound normalised by the previous step's discrete integral of its shape
    shape_integral = memory[2]
    if shape_integral <= 0.0:
        shape_integral = math.pi / 2.0 if parabolic else 2.0 * math.pi / 3.0
    p_scale = F3 / (a * b * shape_integral)
    dy = 2.0 * b / ny
    x_top = 0.5 * (n - 1) * spacing - shift
    half = 0.5 * spacing
    travel = V0 * dt
    inv_a = 1.0 / a
    inv_spacing = 1.0 / spacing
    # the step's scratch, in the memory (no allocation per step): first, last and x0 of
    # each strip at work[3 j:3 j + 3], each strip's sums at work[3 ny + 4 j:...], the
    # lattice positions at work[7 ny:]
    work = memory[3 + 2 * ny:transient_memory_size(ny, n)]
    for i in range(n):
        work[7 * ny + i] = x_top - i * spacing
    # the lattice positions i (x = x_top - i spacing) touching each strip (x - half < x0
    # and x + half > -x0), first and last, in floats: a loop without branches, which
    # vectorises (at a tie within round-off an element of zero overlap may count or not:
    # either way it adds nothing)
    top = float(n)
    for j in range(ny):
        x0 = a * math.sqrt(1.0 - yn[j] * yn[j])
        first = min(max(np.floor((x_top - half - x0) * inv_spacing) + 1.0, 0.0), top)
        work[3 * j] = first
        work[3 * j + 1] = min(max(np.ceil((x_top + half + x0) * inv_spacing) - 1.0,
                                  first - 1.0), top - 1.0)
        work[3 * j + 2] = x0
    # the slots that touched a strip in the previous step and no longer do are zeroed;
    # the ranges are extended to whole vector blocks
    lo_all = n                                 # the blocks' extent over all strips
    hi_all = -1
    for j in range(ny):
        first = int(work[3 * j])
        last = int(work[3 * j + 1])
        # the previous step's range, in this step's positions (the slots moved on past
        # the lattice's end have been zeroed as the new upstream elements), is zeroed
        # upstream and downstream of [first, last]
        old_first = int(memory[3 + 2 * j]) + moved
        old_last = min(int(memory[4 + 2 * j]) + moved, n - 1)
        if old_first < first:
            _zero_slots(traction, slip, j, head, old_first, min(old_last, first - 1))
        if old_last > last:
            _zero_slots(traction, slip, j, head, max(old_first, last + 1), old_last)
        memory[3 + 2 * j] = first
        memory[4 + 2 * j] = last
        if not local and last >= first:        # whole vector blocks (VECTOR_BLOCK)
            last = first + min(((last - first) // VECTOR_BLOCK + 1) * VECTOR_BLOCK, n) - 1
            if last > n - 1:
                first -= last - (n - 1)
                last = n - 1
            lo_all = min(lo_all, first)
            hi_all = max(hi_all, last)
        work[3 * j] = first
        work[3 * j + 1] = last
    if lo_all <= hi_all and head + lo_all < n <= head + hi_all:
        # the blocks wrap past the ring's end: roll it so that they lie in one piece, with
        # the head as far from slot 0 as that allows (it moves towards 0 as the wheel rolls)
        head = _rolled(traction, slip, head, n - 1 - hi_all)
        memory[1] = head
    F1 = 0.0
    F2 = 0.0
    M3 = 0.0
    integral = 0.0
    # one mu for the patch: all elements at once; local: element by element below
    _patch_update(traction[0], traction[1], slip, work, head, spacing, yn, b, gx0, gy0, g3,
                  travel, 1.0 / travel, inv_a, mu_patch * p_scale, parabolic, L_eff / dt, local,
                  slip_rates)
    if not local:
        for j in range(ny):
            F1 += work[3 * ny + 4 * j + 0]
            F2 += work[3 * ny + 4 * j + 1]
            M3 += work[3 * ny + 4 * j + 2]
            integral += work[3 * ny + 4 * j + 3]
    else:                                      # mu of each element from its slip
        for j in range(ny):
            y = b * yn[j]
            yn2 = yn[j] * yn[j]
            gx = gx0 - g3 * y
            x0 = work[3 * j + 2]
            sx = 0.0
            sy = 0.0
            sm = 0.0
            for i in range(int(work[3 * j]), int(work[3 * j + 1]) + 1):
                here = head + i
                if here >= n:
                    here -= n
                sx, sy, sm, integral = _edge_element(
                    traction, slip, j, here, x_top - i * spacing, x0, a, yn2, y, half, travel,
                    gx, gy0, g3, local, mu_patch, curve, p_scale, parabolic, L_eff,
                    dt, sx, sy, sm, integral)
            F1 += sx
            F2 += sy
            M3 += sm
    memory[2] = integral * dy / (a * b)
    return F1 * dy, F2 * dy, M3 * dy
