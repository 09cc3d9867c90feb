"""Every law against the exact one on the paper's tread patch (contact/compare.py): the
comparison reproduces what the issue reports from CONTACT-type exact theory (FASTSIM
saturates more slowly: 0.867 mu F3 against about 0.90 at eta = 0.004; the exact first
step of a creepage step is the elastic shift stiffness, transient FASTSIM's about 1.8
times it, and reaches 95 % after about 0.53 a instead of 0.28 a)."""

from __future__ import annotations

import math

import pytest

from squeal_cli.contact.compare import compare_step, compare_steady
from squeal_cli.contact.friction import FrictionLaw
from squeal_cli.contact.hertz import shear_modulus
from squeal_cli.contact.tangential import ContactPatch

G = shear_modulus(210e9, 0.28)
TREAD = ContactPatch(4.1e-3, 3.2e-3, 25.9e3, G, 0.28)
COULOMB = FrictionLaw("constant", 0.45)


def test_fastsim_saturates_more_slowly_than_exact_theory():
    exact, rows = compare_steady(TREAD, 0.0, 0.004, 0.0, COULOMB, 2.78)
    by_law = {r.law: r for r in rows}
    mu_f3 = 0.45 * TREAD.F3
    assert -exact.F2 / mu_f3 == pytest.approx(0.90, abs=0.01)
    assert -by_law["fastsim"].F2 / mu_f3 == pytest.approx(0.867, abs=0.002)
    assert by_law["fastsim"].error_over_muF3 > 0.03
    assert by_law["exact"].error_over_muF3 == 0.0
    assert by_law["polach"].magnitude_error < 0


def test_polach_has_no_local_friction_row():
    _, rows = compare_steady(TREAD, 0.0, 0.05, 0.0, FrictionLaw("falling-local", 0.45), 2.78,
                             n_exact=16)
    polach = next(r for r in rows if r.law == "polach")
    assert polach.F2 is None and polach.error_over_muF3 is None


def test_step_response_of_transient_fastsim_against_exact():
    fast, exact = compare_step(TREAD, 0.0, 0.01, 0.0, COULOMB, 2.78, 0.1345e-3, n_exact=24)
    shift = 4 * G * math.sqrt(TREAD.a * TREAD.b) / (2 - TREAD.nu) * 0.01 * 0.1345e-3
    assert exact.first_step == pytest.approx(shift, rel=0.02)
    assert fast.first_step == pytest.approx(1675, rel=0.01)
    assert exact.distance_95 / TREAD.a == pytest.approx(0.53, abs=0.05)
    assert fast.distance_95 / TREAD.a == pytest.approx(0.28, abs=0.03)
    with pytest.raises(ValueError):
        compare_step(TREAD, 0.0, 0.01, 0.0, COULOMB, 2.78, 0.0)


# ------------------------------------------ the dynamic response (compare_harmonic)

V0 = 2.78
FALLING = FrictionLaw("falling", 0.45, 0.4, 0.6)


def test_harmonic_response_of_transient_fastsim_is_the_simplified_theory_transfer():
    """The harmonic machinery against a closed form: transient FASTSIM in adhesion (linear,
    constant friction, no spin) lags and scales like the exact continuous solution of
    Kalker's simplified theory (tests/test_creep_forces._linear_transfer) at 200, 1000 and
    2500 Hz (within 1.5 deg and 2 %, as the kernel's own test)."""
    from squeal_cli.contact.compare import harmonic_response
    from squeal_cli.contact.tangential import FastsimGrid, TransientFastsim, creep_forces
    from tests.test_creep_forces import _linear_transfer
    grid = FastsimGrid(20, 40)
    static = -creep_forces("fastsim", TREAD, 0.0, 1e-5, 0.0, COULOMB, V0, grid).F2 / 1e-5
    for freq in (200.0, 1000.0, 2500.0):
        contact = TransientFastsim(grid, COULOMB, V0, TREAD.a)
        r = harmonic_response(contact, "fastsim-transient", TREAD, 0.0, 0.0, 0.0, V0, 2e-6,
                              freq, "eta", 1e-5)
        want = _linear_transfer(2 * math.pi * freq, TREAD)
        got = -r.transfer / static                    # F2 = -slope eta
        assert abs(got) == pytest.approx(abs(want), rel=0.02)
        assert math.degrees(abs(math.remainder(math.atan2(got.imag, got.real)
                                               - math.atan2(want.imag, want.real),
                                               2 * math.pi))) < 1.5


@pytest.mark.parametrize("law", ["fastsim-transient", "exact-transient"])
def test_load_response_in_full_sliding_is_coulomb(law):
    """An independent reference for both laws: in full sliding at constant friction the
    traction sits on the bound mu p_n, so the lateral force follows the load at once,
    dF2 / (dF3 / F3) = F2 (Coulomb), at 535 and 3900 Hz: within 1 % in amplitude and 1 deg
    in phase."""
    from squeal_cli.contact.compare import compare_harmonic
    for freq in (535.0, 3900.0):
        c = compare_harmonic(TREAD, 0.0, 0.2, 0.0, COULOMB, V0, freq, "load", n_exact=16)
        r = c.fast if law == "fastsim-transient" else c.exact
        want = r.steady[1]
        assert abs(r.transfer) == pytest.approx(abs(want), rel=0.01)
        assert abs(math.degrees(math.atan2(r.transfer.imag, -r.transfer.real))) < 1.0


def test_transient_fastsim_matches_exact_dynamics_deep_in_sliding_with_falling_friction():
    """The paper's regime (eta 0.05, spin -0.07 1/m, Polach's falling friction): transient
    FASTSIM's lateral force against exact transient theory at 535 and 1600 Hz within the
    issue's 10 % and 10 deg (measured 1-2 % and under 1 deg), steady within 2 % of mu F3;
    a creepage input and a load input."""
    from squeal_cli.contact.compare import compare_harmonic
    for signal in ("eta", "load"):
        for freq in (535.0, 1600.0):
            c = compare_harmonic(TREAD, 0.0, 0.05, -0.07, FALLING, V0, freq, signal, n_exact=16)
            assert abs(c.amplitude_error) < 0.10
            assert abs(c.phase_error_deg) < 10.0
            assert c.steady_error < 0.02


def test_transient_fastsim_overshoots_exact_dynamics_before_saturation():
    """What the error map reports (docs/dynamics.md): in partial slip (eta 0.002, a quarter
    of the saturating creepage) transient FASTSIM's dynamic lateral force at 1600 Hz is
    1.6-2 times the exact one, its elastic response to a creepage change being about 1.8
    times the exact elastic shift stiffness (the step response above), although its steady
    force is within 2 % of mu F3. If a better transient law makes this fail, update the map
    and this test."""
    from squeal_cli.contact.compare import compare_harmonic
    c = compare_harmonic(TREAD, 0.0, 0.002, -0.07, FALLING, V0, 1600.0, "eta", n_exact=32)
    assert 0.6 < c.amplitude_error < 1.0
    assert c.steady_error < 0.02


@pytest.mark.parametrize("eta, frequency", [
    pytest.param(0.002, 1600.0, marks=pytest.mark.slow), (0.005, 535.0),
    pytest.param(0.01, 200.0, marks=pytest.mark.slow)])
def test_the_lagged_flexibility_prototype_follows_exact_theory_for_a_creepage_input(
        eta, frequency):
    """scripts/lagged_flexibility.py (the parabolic bound, the creepage's fast part through
    the elastic shift stiffness): within issue 16's 10 % and 10 degrees of exact transient
    theory (32^2) for a lateral creepage oscillation in partial slip and at saturation,
    where transient FASTSIM on the elliptic bound is 44-263 % off (docs/dynamics.md; its
    limit cycles in the time domain are not right: not a law of the product)."""
    import sys
    from pathlib import Path

    import numpy as np

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    from bench import PATCH, V0
    from lagged_flexibility import LaggedFlexibility

    from squeal_cli.contact.compare import harmonic_response
    from squeal_cli.contact.exact import TransientExact
    from squeal_cli.contact.tangential import FastsimGrid
    friction = FrictionLaw("falling", 0.45, 0.4, 0.6)
    run = dict(patch=PATCH, xi=0.0, eta=eta, phi=-0.07, V0=V0, dt=5e-6, frequency=frequency,
               signal="eta", amplitude=0.05 * eta)
    fast = harmonic_response(LaggedFlexibility(FastsimGrid(25, 25, "parabolic"), friction, V0,
                                               PATCH.a, capacity=1.3), "lagged", **run)
    exact = harmonic_response(TransientExact(friction, V0, PATCH.a, PATCH.b, n=32,
                                             capacity=1.1), "exact-transient", **run)
    ratio = fast.transfer / exact.transfer
    assert abs(abs(ratio) - 1.0) < 0.10
    assert abs(math.degrees(np.angle(ratio))) < 10.0


def test_the_corrected_prototype_has_exact_theory_s_small_signal_response():
    """scripts/corrected_fastsim.py: transient FASTSIM plus exact theory's linear correction
    identified from step responses at the steady state (32^2). Driven by sinusoids (an
    experiment the identification did not see) in partial slip (eta 0.005, 1600 Hz; a 2 %
    creepage and a 1 % load oscillation), its lateral force is within 3 % and 3 degrees of
    exact transient theory's (measured 0.9 %, 0.8 deg and 0.2 %, 0.7 deg), where transient
    FASTSIM is 15-65 % off; its steady force is exact theory's. (Its limit cycles are not
    right: docs/dynamics.md; not a law of the product.)"""
    import sys
    from pathlib import Path

    import numpy as np

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    from bench import PATCH, V0
    from corrected_fastsim import CorrectedFastsim

    from squeal_cli.contact.compare import harmonic_response
    from squeal_cli.contact.exact import TransientExact
    from squeal_cli.contact.tangential import FastsimGrid
    friction = FrictionLaw("falling", 0.45, 0.4, 0.6)
    law = CorrectedFastsim(FastsimGrid(25, 25), friction, V0, PATCH.a, PATCH.b, exact_grid=32)
    exact = TransientExact(friction, V0, PATCH.a, PATCH.b, n=32, capacity=1.1)
    steady = law.settle(PATCH, 0.0, 0.005, -0.07, 5e-6)
    exact_steady = exact.settle(PATCH, 0.0, 0.005, -0.07, 5e-6)
    assert steady == pytest.approx(exact_steady, abs=1e-6 * PATCH.F3)
    kept, exact_kept = law.snapshot(), exact.snapshot()
    for signal, amplitude in (("eta", 0.02 * 0.005), ("load", 0.01)):
        law.restore(kept)
        exact.restore(exact_kept)
        run = dict(patch=PATCH, xi=0.0, eta=0.005, phi=-0.07, V0=V0, dt=5e-6,
                   frequency=1600.0, signal=signal, amplitude=amplitude)
        ratio = (harmonic_response(law, "corrected", steady=steady, **run).transfer
                 / harmonic_response(exact, "exact-transient", steady=exact_steady, **run).transfer)
        assert abs(abs(ratio) - 1.0) < 0.03
        assert abs(math.degrees(np.angle(ratio))) < 3.0
