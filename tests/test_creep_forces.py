"""Creep-force laws: kernels against their NumPy twins, and against Kalker's theory."""

from __future__ import annotations

import math

import numpy as np
import pytest

from squeal_cli.contact.friction import FrictionLaw
from squeal_cli.contact.hertz import shear_modulus
from squeal_cli.contact.tangential import (ContactPatch, FastsimGrid, TransientFastsim,
                                           creep_forces)
from squeal_cli.kernels.fastsim import fastsim_forces
from squeal_cli.kernels.polach import polach_forces
from tests.reference.contact_numpy import TransientFastsimNumpy, fastsim_numpy, polach_numpy

G = shear_modulus(210e9, 0.28)
V0 = 10 / 3.6
TREAD = ContactPatch(4.1e-3, 3.2e-3, 25.9e3, G, 0.28)          # paper case a, tread
FLANGE = ContactPatch(8.65e-3, 0.544e-3, 23.6e3, G, 0.28)      # slender flange ellipse
CONST = FrictionLaw("constant", 0.45)
FALLING = FrictionLaw("falling", 0.45, 0.4, 0.6)
LOCAL = FrictionLaw("falling-local", 0.45, 0.4, 0.6)


def kernel_fastsim(patch, xi, eta, phi, friction, grid, passes=4):
    c = patch.coefficients
    return fastsim_forces(patch.a, patch.b, patch.F3, patch.G, c.C11, c.C22, c.C23, xi, eta, phi,
                          friction.code, friction.curve, V0, grid.yn,
                          grid.x0n, grid.xn, grid.wn, grid.shape, grid.shape_integral, passes,
                          grid.new_state())


CREEPAGES = [(1e-5, 0, 0), (0, 2e-4, 0), (0, 0, 0.5), (3e-4, -2e-3, 1.0), (0.0, 0.05, -0.07),
             (-0.02, 0.13, 2.74), (0.01, 0.05, 0.21)]


@pytest.mark.parametrize("friction", [CONST, FALLING, LOCAL])
@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
@pytest.mark.parametrize("creepage", CREEPAGES)
def test_fastsim_steady_kernel_matches_numpy(friction, bound, creepage):
    grid = FastsimGrid(12, 9, bound)
    F1, F2, M3 = kernel_fastsim(TREAD, *creepage, friction, grid)
    c = TREAD.coefficients
    ref = fastsim_numpy(TREAD.a, TREAD.b, TREAD.F3, G, c.C11, c.C22, c.C23, *creepage,
                        friction.code, 0.45, 0.4, 0.6, V0, 12, 9, bound)
    assert (F1, F2, M3) == pytest.approx(ref, rel=1e-10, abs=1e-9)


@pytest.mark.parametrize("friction", [CONST, FALLING, LOCAL])
@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
def test_fastsim_transient_kernel_matches_numpy(friction, bound):
    contact = TransientFastsim(FastsimGrid(10, 14, bound), friction, V0, TREAD.a)
    twin = TransientFastsimNumpy(10, contact.slip.shape[1], contact.spacing,
                                 parabolic=bound == "parabolic")
    c = TREAD.coefficients
    for step in range(400):                  # the patch rolls through more than once
        eta = 0.004 + 0.004 * math.sin(step / 9)
        load = TREAD.F3 * (1 + 0.3 * math.sin(step / 17))
        patch = ContactPatch(TREAD.a * (load / TREAD.F3) ** (1 / 3),
                             TREAD.b * (load / TREAD.F3) ** (1 / 3), load, G, 0.28)
        got = contact.step(patch, 1e-4, eta, 0.3, 5e-5)
        ref = twin.step(patch.a, patch.b, load, G, c.C11, c.C22, c.C23, 1e-4, eta, 0.3,
                        friction.code, 0.45, 0.4, 0.6, V0, 5e-5)
        assert (got.F1, got.F2, got.M3) == pytest.approx(ref, rel=1e-9, abs=1e-6)


@pytest.mark.parametrize("creepage", CREEPAGES)
@pytest.mark.parametrize("friction", [CONST, FALLING])
@pytest.mark.parametrize("k_factors", [(1.0, 1.0), (0.8, 0.3)])
def test_polach_kernel_matches_numpy(creepage, friction, k_factors):
    for patch in (TREAD, FLANGE):
        c = patch.coefficients
        got = polach_forces(patch.a, patch.b, patch.F3, G, c.C11, c.C22, c.C23, *creepage,
                            friction.code, friction.curve, V0, *k_factors)
        ref = polach_numpy(patch.a, patch.b, patch.F3, G, c.C11, c.C22, c.C23, *creepage,
                           friction.code, 0.45, 0.4, 0.6, V0, *k_factors)
        assert got == pytest.approx((float(ref[0]), float(ref[1])), rel=1e-12, abs=1e-9)


# ------------------------------------------------------------------ Kalker's linear theory

@pytest.mark.parametrize("law", ["fastsim", "polach"])
@pytest.mark.parametrize("patch", [TREAD, FLANGE], ids=["tread", "flange"])
def test_small_creepage_gives_kalkers_coefficients(law, patch):
    """F1 = -G ab C11 xi, F2 = -G ab C22 eta and -G (ab)^1.5 C23 phi, within 1 %."""
    c = patch.coefficients
    ab = patch.a * patch.b
    grid = FastsimGrid(25, 25)
    f = creep_forces(law, patch, 1e-6, 0.0, 0.0, CONST, V0, grid)
    assert -f.F1 / (G * ab * 1e-6) == pytest.approx(c.C11, rel=0.01)
    f = creep_forces(law, patch, 0.0, 1e-6, 0.0, CONST, V0, grid)
    assert -f.F2 / (G * ab * 1e-6) == pytest.approx(c.C22, rel=0.01)
    f = creep_forces(law, patch, 0.0, 0.0, 1e-4, CONST, V0, grid)
    assert -f.F2 / (G * ab ** 1.5 * 1e-4) == pytest.approx(c.C23, rel=0.01)


def test_fastsim_discretisation_error_falls_with_the_grid():
    c = TREAD.coefficients
    errors = []
    for n in (5, 10, 20, 40):
        f = creep_forces("fastsim", TREAD, 0.0, 0.0, 1e-4, CONST, V0, FastsimGrid(n, n))
        errors.append(abs(-f.F2 / (G * (TREAD.a * TREAD.b) ** 1.5 * 1e-4) / c.C23 - 1))
    assert errors[0] > errors[1] > errors[2] > errors[3]
    assert errors[1] / errors[3] > 8          # second order: about 16 per two doublings


@pytest.mark.parametrize("law", ["fastsim", "polach"])
@pytest.mark.parametrize("friction", [CONST, FALLING])
def test_large_creepage_saturates_at_mu_f3(law, friction):
    for xi, eta in ((0.0, 0.16), (0.05, 0.0), (0.03, -0.04)):
        f = creep_forces(law, TREAD, xi, eta, 0.0, friction, V0)
        mu = friction.coefficient(V0 * math.hypot(xi, eta))
        assert math.hypot(f.F1, f.F2) == pytest.approx(mu * TREAD.F3, rel=2e-3)
        # force opposes the slip
        assert (f.F1 * xi + f.F2 * eta) / (math.hypot(f.F1, f.F2) * math.hypot(xi, eta)) \
            == pytest.approx(-1.0, abs=1e-6)


@pytest.mark.parametrize("law", ["fastsim", "polach"])
def test_forces_are_odd_in_creepage(law):
    for xi, eta, phi in ((1e-3, 2e-3, 0.5), (0.02, 0.05, 0.21), (0.0, 0.13, 2.74)):
        f = creep_forces(law, TREAD, xi, eta, phi, FALLING, V0)
        g = creep_forces(law, TREAD, -xi, -eta, -phi, FALLING, V0)
        assert (g.F1, g.F2) == pytest.approx((-f.F1, -f.F2), rel=1e-9, abs=1e-6)


def test_local_falling_friction_in_full_sliding_tends_to_the_total_creepage_law():
    """With large creepage and no spin, every element slips at about V0 gamma."""
    f_total = creep_forces("fastsim", TREAD, 0.0, 0.16, 0.0, FALLING, V0)
    f_local = creep_forces("fastsim", TREAD, 0.0, 0.16, 0.0, LOCAL, V0)
    assert f_local.F2 == pytest.approx(f_total.F2, rel=0.02)
    # with spin the element slip speeds spread around V0 gamma: the laws differ
    f_total = creep_forces("fastsim", FLANGE, -0.02, 0.13, 2.74, FALLING, V0)
    f_local = creep_forces("fastsim", FLANGE, -0.02, 0.13, 2.74, LOCAL, V0)
    assert abs(f_local.F2 - f_total.F2) > 1e-4 * abs(f_total.F2)


def test_slope_in_full_sliding_is_smooth_and_negative():
    """Squeal lives in d|F|/d gamma in full sliding: finite differences must agree."""
    def f2(eta):
        return creep_forces("fastsim", TREAD, 0.0, eta, -0.07, FALLING, V0).F2
    h1, h2 = 1e-4, 5e-5
    d1 = (f2(0.05 + h1) - f2(0.05 - h1)) / (2 * h1)
    d2 = (f2(0.05 + h2) - f2(0.05 - h2)) / (2 * h2)
    assert d1 == pytest.approx(d2, rel=1e-3)
    # magnitude falls with slip: -F2 decreases -> dF2/d eta > 0; equal to the law's slope
    mu_slope = -0.45 * 0.6 * 0.6 * V0 * math.exp(-0.6 * V0 * 0.05)
    assert d1 == pytest.approx(-mu_slope * TREAD.F3, rel=0.02)


# -------------------------------------------------------------------------- transient

def rolled_distance_to(fraction, history, dt):
    target = fraction * history[-1]
    index = np.argmax(np.abs(history) >= abs(target))
    return (index + 1) * dt * V0


def test_transient_step_builds_up_over_the_patch_and_reaches_steady():
    grid = FastsimGrid(20, 40)
    dt = 5e-6
    contact = TransientFastsim(grid, CONST, V0, TREAD.a)
    eta = 1e-4                              # small: the contact stays in adhesion
    steps = int(3 * 2 * TREAD.a / (V0 * dt))
    history = np.array([contact.step(TREAD, 0.0, eta, 0.0, dt).F2 for _ in range(steps)])
    steady = creep_forces("fastsim", TREAD, 0.0, eta, 0.0, CONST, V0, grid).F2
    assert history[-1] == pytest.approx(steady, rel=1e-2)     # two discretisations of one law
    assert np.ptp(history[-200:]) < 1e-3 * abs(steady)        # and it has settled
    assert 0.6 * 2 * TREAD.a < rolled_distance_to(0.95, history, dt) < 1.4 * 2 * TREAD.a
    # a saturating step reaches its (sliding) value sooner
    contact = TransientFastsim(grid, CONST, V0, TREAD.a)
    history = np.array([contact.step(TREAD, 0.0, 0.05, 0.0, dt).F2 for _ in range(steps)])
    assert rolled_distance_to(0.95, history, dt) < 0.3 * 2 * TREAD.a
    assert history[-1] == pytest.approx(-0.45 * TREAD.F3, rel=1e-3)


def _linear_transfer(omega, patch, n=400):
    """Exact frequency response of the simplified theory in adhesion (continuous):
    dp/dt - V dp/dx = -V g e^(i w t), p(x0) = 0 gives
    p = -V g (1 - exp(-i w (x0 - x)/V)) / (i w) e^(i w t); integrate over the ellipse."""
    y = (np.arange(n) + 0.5) / n * 2 - 1
    x0 = patch.a * np.sqrt(1 - y ** 2)
    length = 2 * x0
    tau = length / V0
    # integral over x of (1 - exp(-i w s / V)) ds, s from 0 to 2 x0
    integral = length - (1 - np.exp(-1j * omega * tau)) * V0 / (1j * omega)
    h = np.sum(-V0 * integral / (1j * omega)) * (2 * patch.b / n)
    static = np.sum(-(length ** 2) / 2) * (2 * patch.b / n)
    return h / static


def test_transient_sinusoid_lags_like_the_exact_simplified_theory():
    """Phase and amplitude of the force against the exact continuous solution."""
    grid = FastsimGrid(20, 40)
    dt = 2e-6
    lags = []
    for freq in (200.0, 1000.0, 2500.0):
        contact = TransientFastsim(grid, CONST, V0, TREAD.a)
        omega = 2 * math.pi * freq
        settle = 1.5 * 2 * TREAD.a / V0            # the patch forgets the start-up
        t = np.arange(int((settle + 3 / freq) / dt)) * dt
        eta = 1e-5 * np.sin(omega * t)
        f2 = np.array([contact.step(TREAD, 0.0, e, 0.0, dt).F2 for e in eta])
        last = t > settle
        ref = np.exp(1j * omega * t[last])
        response = np.sum(-f2[last] * np.conj(ref)) / np.sum(eta[last] * np.conj(ref))
        lag = -np.angle(response)
        lags.append(lag)
        exact = _linear_transfer(omega, TREAD)
        assert lag == pytest.approx(-np.angle(exact), abs=math.radians(1))
        static = -creep_forces("fastsim", TREAD, 0.0, 1e-5, 0.0, CONST, V0, grid).F2 / 1e-5
        assert abs(response) / static == pytest.approx(abs(exact), rel=0.02)
    assert 0 < lags[0] < lags[1] < lags[2]


# ------------------------------------------------- sliding with spin: the Coulomb limit

def coulomb_limit(patch, xi, eta, phi, mu, n=400):
    """Full sliding, the independent reference: traction mu p_n opposite to the local
    rigid slip (xi - phi y, eta + phi x) everywhere (Hertz pressure, elliptic bound)."""
    t = (np.arange(n) + 0.5) / n
    rho = np.sqrt(t)                     # area-uniform radial samples on the unit disc
    ang = 2 * np.pi * (np.arange(n) + 0.5) / n
    R, A = np.meshgrid(rho, ang)
    x, y = patch.a * R * np.cos(A), patch.b * R * np.sin(A)
    pn = 1.5 * patch.F3 / (np.pi * patch.a * patch.b) * np.sqrt(1 - R ** 2)
    wx, wy = xi - phi * y, eta + phi * x
    w = np.hypot(wx, wy)
    dA = np.pi * patch.a * patch.b / (n * n)
    return -mu * np.sum(pn * wx / w) * dA, -mu * np.sum(pn * wy / w) * dA


@pytest.mark.parametrize("patch", [TREAD, FLANGE], ids=["tread", "flange"])
@pytest.mark.parametrize("creepage", [(0.0, 0.05, 3.0), (0.01, 0.05, 3.0), (-0.02, 0.13, 2.74),
                                      (0.0, 0.16, 2.91)])
def test_fastsim_with_spin_in_full_sliding_tends_to_the_coulomb_limit(patch, creepage):
    f = creep_forces("fastsim", patch, *creepage, CONST, V0, FastsimGrid(25, 40))
    r1, r2 = coulomb_limit(patch, *creepage, 0.45)
    assert (f.F1, f.F2) == pytest.approx((r1, r2), abs=0.01 * 0.45 * patch.F3)


def test_polach_with_large_spin_is_flagged():
    from squeal_cli.contact.tangential import polach_spin_warning
    assert polach_spin_warning(FLANGE, -0.02, 0.13, 2.74) is not None
    assert polach_spin_warning(TREAD, 0.0, 0.05, -0.07) is None


def test_sliding_slope_with_spin_converges_with_the_elements_per_strip():
    """The net slope dF2/d eta with spin in full sliding converges only to first order in
    the elements per strip (the projection onto the traction bound turns the traction
    direction by explicit steps): the differences halve as the grid doubles, and a fine
    grid is needed for linearisation (docs/contact.md)."""
    def slope(nx):
        grid = FastsimGrid(25, nx)
        h = 1e-4
        return (creep_forces("fastsim", TREAD, 0.01, 0.05 + h, 3.0, FALLING, V0, grid).F2
                - creep_forces("fastsim", TREAD, 0.01, 0.05 - h, 3.0, FALLING, V0, grid).F2) / (2 * h)
    s200, s400, s800 = slope(200), slope(400), slope(800)
    assert s200 > s400 > s800 > 0
    assert (s200 - s400) / (s400 - s800) == pytest.approx(2.0, rel=0.25)
    extrapolated = 2 * s800 - s400
    assert abs(s400 - extrapolated) < 0.05 * extrapolated


@pytest.mark.parametrize("ratio", [0.1, 1.0, 3.0])
def test_transient_adhesion_force_does_not_depend_on_the_step(ratio):
    """Any V0 dt / spacing: the entering element only gets the part of the step it spent
    in contact (else +4 % at ratio 1, +20 % at 4)."""
    grid = FastsimGrid(20, 40)
    contact = TransientFastsim(grid, CONST, V0, TREAD.a)
    dt = ratio * contact.spacing / V0
    steps = int(4 * 2 * TREAD.a / (V0 * dt)) + 50
    tail = [contact.step(TREAD, 0.0, 1e-4, 0.0, dt).F2 for _ in range(steps)][-max(20, steps // 5):]
    steady = creep_forces("fastsim", TREAD, 0.0, 1e-4, 0.0, CONST, V0, FastsimGrid(20, 200)).F2
    assert np.mean(tail) == pytest.approx(steady, rel=0.01)


def test_transient_checks_and_snapshots():
    grid = FastsimGrid(8, 10)
    with pytest.raises(ValueError, match="V0"):
        TransientFastsim(grid, CONST, -1.0, TREAD.a)
    contact = TransientFastsim(grid, CONST, V0, TREAD.a)
    big = ContactPatch(2 * TREAD.a, 2 * TREAD.b, 8 * TREAD.F3, G, 0.28)
    with pytest.raises(ValueError, match="longer than the lattice"):
        contact.step(big, 0.0, 0.01, 0.0, 5e-6)
    for _ in range(50):
        contact.step(TREAD, 0.0, 0.01, 0.0, 5e-6)
    saved = contact.snapshot()
    a = contact.step(TREAD, 0.0, 0.02, 0.0, 5e-6)
    contact.restore(saved)
    b = contact.step(TREAD, 0.0, 0.02, 0.0, 5e-6)
    assert a == b
    contact.memory = np.zeros(3 + 2 * 8)     # the strips' ranges, no room for the scratch
    with pytest.raises(ValueError, match="3 \\+ 9 n_strips \\+ n_lattice"):
        contact.step(TREAD, 0.0, 0.02, 0.0, 5e-6)


@pytest.mark.parametrize("friction", [CONST, LOCAL])
def test_transient_settle_is_repeated_steps_averaged_over_a_lattice_shift(friction):
    """settle() (one compiled loop) against step() called from Python as often, and the
    mean of the last lattice shift's forces; the memory left equal too."""
    grid = FastsimGrid(10, 14)
    looped = TransientFastsim(grid, friction, V0, TREAD.a)
    settled = TransientFastsim(grid, friction, V0, TREAD.a)
    dt = 2e-5
    steps = int(np.ceil(3.0 * 2.0 * TREAD.a / (V0 * dt)))
    period = int(np.ceil(looped.spacing / (V0 * dt)))
    assert 1 < period < steps
    forces = [looped.step(TREAD, 2e-4, 0.004, 0.3, dt) for _ in range(steps)]
    want = np.mean([(f.F1, f.F2) for f in forces[-period:]], axis=0)
    got = settled.settle(TREAD, 2e-4, 0.004, 0.3, dt)
    np.testing.assert_allclose(got, want, rtol=1e-12)
    np.testing.assert_array_equal(settled.traction, looped.traction)
    np.testing.assert_array_equal(settled.memory, looped.memory)
    assert abs(got[1]) > 0.1 * friction.mu0 * TREAD.F3      # a real, built-up force


@pytest.mark.parametrize("friction", [CONST, FALLING, LOCAL])
@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
@pytest.mark.parametrize("dt", [5e-5, 4e-4])
def test_transient_kernel_equals_the_numpy_twin_through_growth_wrap_and_loss_of_contact(friction, bound, dt):
    """The vectorised transient kernel (interior elements updated in place in branch-free
    loops over whole blocks of VECTOR_BLOCK elements, the ring rolled where the blocks would
    wrap past its end: 5 and 11 times here; only the slots that left a strip zeroed)
    against the NumPy twin (whole arrays, no ring buffer, every slot not touching zeroed)
    on a patch that grows (to 1.45 a_ref), shrinks, rolls across the lattice's wrap-around
    many times, loses contact (at the step's end, and at mid-step only), with a step
    shorter and longer than the lattice spacing: forces, traction, slip (the ring buffer
    read from its head), lattice shift and shape integral equal to round-off after every
    call."""
    from squeal_cli.kernels.fastsim import fastsim_transient_midpoint
    grid = FastsimGrid(8, 10, bound)
    contact = TransientFastsim(grid, friction, V0, TREAD.a)
    mine = (contact.traction, contact.slip, contact.memory)
    n = contact.slip.shape[1]
    twin = TransientFastsimNumpy(8, n, contact.spacing, parabolic=bound == "parabolic")
    np.testing.assert_allclose(twin.yn, grid.yn, rtol=1e-15)
    c = TREAD.coefficients
    steps = 300 if dt < 1e-4 else 90
    seen = 0.0
    for k in range(steps):
        s = 1.0 + 0.45 * math.sin(6 * math.pi * k / steps)
        s_m = 1.0 + 0.45 * math.sin(6 * math.pi * (k - 0.5) / steps)
        F3 = 0.0 if k % 41 in (7, 8) else TREAD.F3 * s ** 3
        F3_m = 0.0 if k % 53 == 20 else TREAD.F3 * s_m ** 3
        end = (TREAD.a * s, TREAD.b * s, F3, 0.01 * math.sin(k / 7), 0.004 + 0.05 * (k % 3))
        mid = (TREAD.a * s_m, TREAD.b * s_m, F3_m, 0.01 * math.sin((k - 0.5) / 7),
               0.004 + 0.05 * (k % 3))
        law = (G, c.C11, c.C22, c.C23, 0.3 - 3.0 * math.sin(k / 11), friction.code)
        got = fastsim_transient_midpoint(*end, *mid, *law, friction.curve, V0, grid.yn,
                                         bound == "parabolic", contact.spacing, dt, *mine)
        want = twin.step_midpoint(end, mid, *law, friction.mu0, friction.A, friction.B, V0, dt)
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12 * max(map(abs, want)) + 1e-300)
        along = (int(contact.memory[1]) + np.arange(n)) % n      # lattice order from the head
        for x, y in ((np.moveaxis(contact.traction, 0, -1)[:, along], twin.p),
                     (contact.slip[:, along], twin.speed),
                     (contact.memory[[0, 2]], np.array([twin.shift, twin.previous_integral]))):
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12 * np.abs(y).max())
        seen = max(seen, np.abs(twin.p).max())
    assert seen > 0.0


def test_local_falling_friction_converges_in_the_time_step():
    """Transient FASTSIM with falling friction on each element's slip speed, at the
    constant creepage of issue 16 (eta 0.05, spin -0.07 1/m): the mean lateral force is the
    same at dt = 10, 5, 2, 1 and 0.5 us (within 0.1 %) and that of steady local FASTSIM on the
    same grid (within 0.3 %). Before the fix it drifted from -11 089 N at 5 us to -9 382 N at
    1 us: mu came from the slip of the step before, measured over a bound that had moved
    since, a feedback of gain L p_n |d mu/dw| / dt (about 0.9 at 5 us)."""
    grid = FastsimGrid(25, 25)
    steady = creep_forces("fastsim", TREAD, 0.0, 0.05, -0.07, LOCAL, V0, grid).F2
    means = []
    for dt in (10e-6, 5e-6, 2e-6, 1e-6, 0.5e-6):
        contact = TransientFastsim(grid, LOCAL, V0, TREAD.a)
        steps = int(3 * 2 * TREAD.a / (V0 * dt))
        forces = [contact.step(TREAD, 0.0, 0.05, -0.07, dt).F2 for _ in range(steps)]
        means.append(np.mean(forces[steps // 3:]))
    assert max(means) - min(means) < 1e-3 * abs(steady)
    assert np.mean(means) == pytest.approx(steady, rel=3e-3)


def test_a_patch_longer_than_the_transient_lattice_stops_with_a_clear_error():
    """The kernel's own guard (the time-domain integrators call it without the wrapper's
    check): a patch whose semi-axis passes the lattice's half length raises ValueError
    instead of leaving the elements beyond the lattice out of the force."""
    from squeal_cli.kernels.fastsim import fastsim_transient_forces
    grid = FastsimGrid(10, 10)
    contact = TransientFastsim(grid, CONST, V0, TREAD.a, capacity=1.2)
    c = TREAD.coefficients
    half = 0.5 * (contact.slip.shape[1] - 2) * contact.spacing
    args = (G, c.C11, c.C22, c.C23, 0.0, 0.01, 0.0, CONST.code, CONST.curve, V0, grid.yn,
            False, contact.spacing, 5e-6, contact.traction, contact.slip, contact.memory)
    fastsim_transient_forces(0.99 * half, TREAD.b, TREAD.F3, *args)       # fits
    with pytest.raises(ValueError, match="longer than its lattice"):
        fastsim_transient_forces(1.01 * half, TREAD.b, TREAD.F3, *args)


def test_transient_fastsim_without_slip_rates_steps_alike():
    """``slip_rates=False`` (the time-domain kernels) changes neither the forces nor the
    tractions, with Polach's falling friction and a normal load that varies, and leaves the
    slip rates unwritten; with them (the default) the sliding elements have rates."""
    from squeal_cli.kernels.fastsim import fastsim_transient_midpoint
    law = FrictionLaw("falling", 0.45, 0.4, 0.6)
    grid = FastsimGrid(25, 25)
    c = TREAD.coefficients
    with_rates, without = (TransientFastsim(grid, law, V0, TREAD.a) for _ in range(2))
    for k in range(1500):
        scale = 1.0 + 0.1 * math.sin(2 * math.pi * k / 300)        # the load varies
        a, b, F3 = TREAD.a * scale ** (1 / 3), TREAD.b * scale ** (1 / 3), TREAD.F3 * scale
        eta = 0.05 + 0.01 * math.sin(2 * math.pi * k / 200)
        forces = [fastsim_transient_midpoint(
            a, b, F3, 0.0, eta, a, b, F3, 0.0, eta, G, c.C11, c.C22, c.C23, -0.07, law.code,
            law.curve, V0, grid.yn, False, t.spacing, 5e-6, t.traction, t.slip, t.memory, rates)
            for t, rates in ((with_rates, True), (without, False))]
        assert forces[0] == forces[1]
    assert np.array_equal(with_rates.traction, without.traction)
    assert not without.slip.any() and with_rates.slip.max() > 0.0
