"""Hertz normal contact against published coefficients and numerical integration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from squeal_cli.contact.hertz import (HertzGeometry, combined_modulus, curvature_constants,
                                      normal_force)

E, NU = 210e9, 0.28

# Hertz coefficients m, n against the angle t, cos t = (B - A)/(A + B), as tabulated in
# Timoshenko & Goodier, Theory of Elasticity (3rd ed., 1970), Sec. 140:
# a = m [3 N (1 - nu^2) / (2 E (A + B))]^(1/3), b = n [...]^(1/3) (a along the smaller A).
TIMOSHENKO = [(30, 2.731, 0.493), (40, 2.136, 0.567), (50, 1.754, 0.641), (60, 1.486, 0.717),
              (70, 1.284, 0.802), (80, 1.128, 0.893), (90, 1.0, 1.0)]


@pytest.mark.parametrize("theta_deg, m, n", TIMOSHENKO)
def test_semi_axes_against_timoshenko_goodier(theta_deg, m, n):
    total, load = 4.0, 50e3                      # A + B [1/m], N [N]
    cos_t = math.cos(math.radians(theta_deg))
    A, B = total * (1 - cos_t) / 2, total * (1 + cos_t) / 2
    contact = HertzGeometry(A, B, E, NU).at_load(load)
    scale = (3 * load * (1 - NU ** 2) / (2 * E * total)) ** (1 / 3)
    assert contact.a == pytest.approx(m * scale, rel=3e-3)
    assert contact.b == pytest.approx(n * scale, rel=3e-3)


def test_sphere_on_flat_closed_form():
    R, F = 0.05, 1e3
    contact = HertzGeometry(1 / (2 * R), 1 / (2 * R), E, NU).at_load(F)
    a = (3 * F * R / (4 * combined_modulus(E, NU))) ** (1 / 3)
    assert contact.a == pytest.approx(a, rel=1e-9) and contact.b == pytest.approx(a, rel=1e-9)
    assert contact.approach == pytest.approx(a * a / R, rel=1e-9)


def _pressure(contact):
    a, b, p0 = contact.a, contact.b, contact.max_pressure
    return lambda x, y: p0 * math.sqrt(max(0.0, 1 - (x / a) ** 2 - (y / b) ** 2))


def _surface_displacement(contact, px, py):
    """Total normal displacement of both bodies at (px, py) by integrating Boussinesq's
    point-load solution u = p / (pi E* r) over the Hertz pressure, in polar coordinates
    centred on the point (so the 1/r singularity cancels)."""
    a, b = contact.a, contact.b
    p = _pressure(contact)
    e_star = combined_modulus(E, NU)

    def reach(t):  # distance from (px, py) to the ellipse boundary along direction t
        c, s = math.cos(t), math.sin(t)
        qa = (c / a) ** 2 + (s / b) ** 2
        qb = 2 * (px * c / a ** 2 + py * s / b ** 2)
        qc = (px / a) ** 2 + (py / b) ** 2 - 1
        return (-qb + math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)

    def ring(t):
        c, s = math.cos(t), math.sin(t)
        return integrate.quad(lambda r: p(px + r * c, py + r * s), 0, reach(t),
                              epsabs=0, epsrel=1e-10, limit=200)[0]
    total = integrate.quad(ring, 0, 2 * math.pi, epsabs=0, epsrel=1e-9, limit=400)[0]
    return total / (math.pi * e_star)


@pytest.mark.parametrize("A, B", [(1.48, 2.15), (0.49, 38.5), (3.0, 1.0)])
def test_approach_and_curvatures_by_numerical_integration(A, B):
    """The Hertz pressure must displace the surfaces by delta at the centre and by
    delta - A x^2 - B y^2 elsewhere (the gap closes exactly over the ellipse)."""
    contact = HertzGeometry(A, B, E, NU).at_load(20e3)
    assert _surface_displacement(contact, 0.0, 0.0) == pytest.approx(contact.approach, rel=1e-6)
    x, y = 0.5 * contact.a, 0.3 * contact.b
    expected = contact.approach - A * x * x - B * y * y
    assert _surface_displacement(contact, x, y) == pytest.approx(expected, rel=1e-5)


def test_load_scaling_and_stiffness():
    geometry = HertzGeometry.from_radii(0.34, 1.08, 0.3, math.radians(2.5), E, NU)
    low, high = geometry.at_load(10e3), geometry.at_load(80e3)
    assert high.a / low.a == pytest.approx(8 ** (1 / 3), rel=1e-9)
    assert high.C_H == pytest.approx(low.C_H, rel=1e-9)            # F = C_H delta^1.5
    d = 1e-4 * low.approach
    slope = (normal_force(low.C_H, low.approach + d) - normal_force(low.C_H, low.approach - d)) / (2 * d)
    assert low.k_H == pytest.approx(slope, rel=1e-7)               # Eq. 22


def test_semi_axes_at_reference_load_round_trip():
    geometry = HertzGeometry.from_radii(0.352, math.inf, 0.013, math.radians(-70.1), E, NU)
    ref = geometry.at_load(23.6e3)
    again = HertzGeometry.from_semi_axes(ref.a, ref.b, 23.6e3, E, NU)
    assert (again.A, again.B) == pytest.approx((geometry.A, geometry.B), rel=1e-9)
    other = again.at_load(7.4e3)
    assert other.a == pytest.approx(ref.a * (7.4 / 23.6) ** (1 / 3), rel=1e-9)
    assert other.C_H == pytest.approx(ref.C_H, rel=1e-9)


def test_paper_tread_ellipse_is_one_tenth_of_fig6():
    """docs/steady-state.md: 340 mm rolling radius and a 235 mm transverse relative
    radius give the paper's Fig. 6 ellipse divided by ten at 25.9 kN."""
    A = math.cos(math.radians(2.5)) / (2 * 0.34)
    contact = HertzGeometry(A, 1 / (2 * 0.2346), E, NU).at_load(25.9e3)
    assert (contact.a * 1e3, contact.b * 1e3) == pytest.approx((4.11, 3.21), abs=0.01)


def test_curvatures_and_loss_of_contact():
    A, B = curvature_constants(0.34, math.inf, 0.3, 0.0)
    assert (A, B) == pytest.approx((1 / 0.68, 1 / 0.6))
    with pytest.raises(ValueError, match="conformal"):
        curvature_constants(0.34, -0.25, 0.3, 0.0)        # concave wheel tighter than rail
    assert normal_force(1e11, -1e-6) == 0.0 and normal_force(1e11, 0.0) == 0.0
    assert normal_force(1e11, 1e-5) == pytest.approx(1e11 * 1e-5 ** 1.5)


def test_a_contact_patch_at_another_load_is_the_hertz_solution_there():
    """ContactPatch.at_load (the time domain's and the comparisons' patch under a changed
    load) against the Hertz geometry solved afresh at that load."""
    from squeal_cli.contact.hertz import shear_modulus
    from squeal_cli.contact.tangential import ContactPatch
    geometry = HertzGeometry.from_radii(0.34, 1.08, 0.3, math.radians(2.5), E, NU)
    low, high = geometry.at_load(10e3), geometry.at_load(31e3)
    patch = ContactPatch(low.a, low.b, 10e3, shear_modulus(E, NU), NU).at_load(31e3)
    assert (patch.a, patch.b, patch.F3) == pytest.approx((high.a, high.b, 31e3), rel=1e-9)
    assert (patch.G, patch.nu) == (shear_modulus(E, NU), NU)
