"""Acoustics: levels, bands, A-weighting, radiation efficiency, sound power, microphones."""

from __future__ import annotations

import numpy as np
import pytest

from squeal_cli.acoustics.levels import (a_weighting_db, band_sums, mean_square_spectrum,
                                         third_octave_bands)
from squeal_cli.acoustics.microphone import mean_square_pressure, spl_db
from squeal_cli.acoustics.radiation import (baffled_piston_radiation_efficiency,
                                            sphere_radiation_efficiencies,
                                            sphere_radiation_efficiency,
                                            wheel_radiation_efficiency)
from tests.reference.rayleigh_disc import baffled_disc_efficiency

# IEC 61672-1:2013 Table 3, A-weighting [dB] at the nominal frequencies (tabulated at the
# exact base-ten frequencies, rounded to 0.1 dB)
IEC_61672_A = {10: -70.4, 12.5: -63.4, 16: -56.7, 20: -50.5, 25: -44.7, 31.5: -39.4,
               40: -34.6, 50: -30.2, 63: -26.2, 80: -22.5, 100: -19.1, 125: -16.1,
               160: -13.4, 200: -10.9, 250: -8.6, 315: -6.6, 400: -4.8, 500: -3.2,
               630: -1.9, 800: -0.8, 1000: 0.0, 1250: 0.6, 1600: 1.0, 2000: 1.2,
               2500: 1.3, 3150: 1.2, 4000: 1.0, 5000: 0.5, 6300: -0.1, 8000: -1.1,
               10000: -2.5, 12500: -4.3, 16000: -6.6, 20000: -9.3}


def test_a_weighting_matches_iec_61672_table():
    nominal = sorted(IEC_61672_A)
    exact = 1000.0 * 10.0 ** ((np.arange(len(nominal)) - nominal.index(1000)) / 10.0)
    got = a_weighting_db(exact)
    expected = np.array([IEC_61672_A[f] for f in nominal])
    # the table is rounded to 0.1 dB (160 Hz: -13.34996 tabulated as -13.4)
    assert np.all(np.abs(got - expected) <= 0.0501), dict(zip(nominal, np.round(got, 3)))
    assert abs(a_weighting_db(1000.0)) < 1e-3


def test_third_octave_bands_are_iec_61260_base_ten():
    nominal, mid, lower, upper = third_octave_bands(100, 8000)
    assert list(nominal[:4]) == [100, 125, 160, 200] and nominal[-1] == 8000
    assert len(nominal) == 20
    assert mid[list(nominal).index(1000)] == pytest.approx(1000.0)
    assert np.allclose(upper[:-1], lower[1:])                      # contiguous
    assert np.allclose(upper / lower, 10 ** 0.1)                   # one third of an octave
    assert np.allclose(np.sqrt(lower * upper), mid)                # geometric centre
    assert mid[list(nominal).index(1600)] == pytest.approx(1584.893, rel=1e-6)


def test_mean_square_spectrum_conserves_power_and_finds_the_tone():
    dt = 5e-5
    t = np.arange(20000) * dt
    x = 3.0 * np.sin(2 * np.pi * 1550 * t) + 0.5 * np.sin(2 * np.pi * 400 * t)
    f, ms = mean_square_spectrum(x, dt)
    assert ms.sum() == pytest.approx(np.mean(x ** 2), rel=2e-3)
    nominal, _, lower, upper = third_octave_bands(100, 8000)
    bands = band_sums(f, ms, lower, upper)
    assert bands[list(nominal).index(1600)] == pytest.approx(4.5, rel=1e-2)      # 3^2 / 2
    assert bands[list(nominal).index(400)] == pytest.approx(0.125, rel=1e-2)


def test_sphere_efficiencies_match_scipys_spherical_bessel_functions():
    """The upward Hankel recurrence against scipy.special's spherical_jn / spherical_yn
    (independent algorithms), orders 0-20 over ka = 1e-3 ... 1e3, where neither
    overflows."""
    from scipy.special import spherical_jn, spherical_yn
    x = np.logspace(-3, 3, 400)
    table = sphere_radiation_efficiencies(20, x)
    for order in range(21):
        dh2 = (spherical_jn(order, x, derivative=True) ** 2
               + spherical_yn(order, x, derivative=True) ** 2)
        with np.errstate(over="ignore"):
            reference = 1.0 / (x ** 2 * dh2)
        finite = np.isfinite(dh2)
        assert finite.sum() > 200
        assert np.allclose(table[order][finite], reference[finite], rtol=1e-12, atol=0), order
        assert np.all(table[order][~finite] == 0.0)
        assert np.array_equal(sphere_radiation_efficiency(order, x), table[order])


def test_sphere_efficiencies_are_the_closed_forms():
    x = np.logspace(-2, 2, 50)
    assert np.allclose(sphere_radiation_efficiency(0, x), x ** 2 / (1 + x ** 2), rtol=1e-10)
    assert np.allclose(sphere_radiation_efficiency(1, x), x ** 4 / (4 + x ** 4), rtol=1e-10)


@pytest.mark.parametrize("n", [0, 1, 2, 3, 4])
def test_wheel_efficiency_limits_and_low_frequency_slopes(n):
    """Faces: sigma ~ (ka)^(2(n+1)+2) (n = 0: a dipole's (ka)^4); tread: (ka)^(2n+2) times
    the band's (kb)^2 (n = 0: (ka)^2 (kb)^2, a monopole's k^2 per factor, as a baffled
    piston's (ka)^2 / 2); both -> 1 well above coincidence."""
    a, b = 0.34, 0.08
    f_low = np.array([1.0, 2.0]) * 343.2 / (2 * np.pi * a) * 0.01       # ka = 0.01, 0.02
    for part, power in (("faces", 2 * (n + 1) + 2), ("tread", 2 * n + 2 + 2)):
        s = wheel_radiation_efficiency(f_low, n, part, a, b)
        assert np.log2(s[1] / s[0]) == pytest.approx(power, abs=1e-3)
        high = wheel_radiation_efficiency(np.array([2e4, 4e4]), n, part, a, b)
        assert np.all(np.abs(high - 1) < 0.01)


def test_wheel_efficiencies_against_the_boundary_element_reference():
    """BEM of an unbaffled disc of radius 0.34 m (scripts/bem_check.py, bempp-cl): faces
    within 1.3 dB RMS and 3.5 dB at most, tread within 2.7 dB RMS and 7.1 dB at most, and
    within 3 dB for both from ka = 4 (measured: 1.2 / 3.4, 2.6 / 7.0 and 2.8 dB)."""
    import csv
    from tests.conftest import REPO
    rows = list(csv.DictReader(open(REPO / "tests" / "data" / "bem_radiation.csv")))
    assert len(rows) == 30
    a = 0.34
    for part, width, rms_max, worst in (("faces", None, 1.3, 3.5), ("tread", 0.1, 2.7, 7.1)):
        err, high = [], []
        for r in (r for r in rows if r["part"] == part):
            ka = float(r["ka"])
            f = ka * 343.2 / (2 * np.pi * a)
            model = float(wheel_radiation_efficiency(f, int(r["nodal_diameters"]), part, a,
                                                     width or 0.1))
            e = 10 * np.log10(model / float(r["sigma"]))
            err.append(e)
            if ka >= 4:
                high.append(e)
        err = np.array(err)
        assert np.sqrt(np.mean(err ** 2)) < rms_max and np.abs(err).max() < worst, (part, err)
        assert np.abs(high).max() < 3.0, (part, high)


def test_dipole_and_piston_slopes():
    """Point dipole (oscillating sphere) and baffled piston at ka << 1: sigma ~ (ka)^4 / 4 and
    (ka)^2 / 2, the axial n = 0 and radial n = 0 asymptotes of the wheel model."""
    x = 1e-3
    assert sphere_radiation_efficiency(1, x) == pytest.approx(x ** 4 / 4, rel=1e-5)
    assert baffled_piston_radiation_efficiency(x) == pytest.approx(x ** 2 / 2, rel=1e-5)
    assert baffled_piston_radiation_efficiency(np.array([20.0, 50.0])) == \
        pytest.approx([1.0, 1.0], abs=0.03)


def test_face_model_and_the_rigid_unbaffled_disc_at_low_frequency():
    """A rigid disc oscillating broadside in free space is a dipole of force omega M_a U
    with the added mass M_a = 8 rho0 a^3 / 3, so sigma = 8 (ka)^4 / (27 pi^2) over both
    faces for ka << 1; the face model (n = 0) gives (ka)^4 / 16: 3.2 dB more."""
    a, ka = 0.34, 0.01
    f = ka * 343.2 / (2 * np.pi * a)
    exact = 8 * ka ** 4 / (27 * np.pi ** 2)
    model = float(wheel_radiation_efficiency(f, 0, "faces", a))
    assert 10 * np.log10(model / exact) == pytest.approx(10 * np.log10(27 * np.pi ** 2 / 128),
                                                         abs=1e-3)      # 3.18 dB


def test_rayleigh_reference_reproduces_the_baffled_piston():
    a = 0.3
    r = np.linspace(0.0, a, 600)
    for ka in (0.1, 1.0, 3.0, 8.0):
        got = baffled_disc_efficiency(ka / a, r, np.ones_like(r), 0)
        assert got == pytest.approx(float(baffled_piston_radiation_efficiency(ka)), rel=1e-4)


@pytest.fixture(scope="module")
def fe_wheel():
    from squeal_cli.dynamics.wheel_geometry import load_geometry
    from squeal_cli.dynamics.wheel_fe import solve_modes
    from tests.conftest import REPO
    spec, section = load_geometry(REPO / "configs" / "wheel_resilient_tram.yaml")
    return solve_modes(section, 10e-3, 3000.0, 4)


def test_face_model_agrees_with_rayleigh_integral_of_fe_axial_modes(fe_wheel):
    """Above coincidence the face model and the Rayleigh integral of the FE mode's axial
    velocity on the field face (a baffled disc) agree within 2 dB (measured: at most
    1.6 dB, n = 4 at 1.5 kHz, for every axial mode up to n = 4 at 1.5, 2.5 and 4 kHz)."""
    from squeal_cli.acoustics.surface import face_axial_position
    fe = fe_wheel
    outer = float(fe.mesh.p[0].max())
    r = np.linspace(float(fe.mesh.p[0].min()), outer, 300)
    z = np.array([face_axial_position(fe, ri, "field") for ri in r])
    checked = 0
    for i in range(len(fe.freq_hz)):
        if fe.family[i] != "cos" or fe.dominant_direction(i) != "axial":
            continue
        n = int(fe.harmonic[i])
        w = np.array([fe.shape_at(i, ri, zi)[2] for ri, zi in zip(r, z)])
        for f in (1500.0, 2500.0, 4000.0):
            ref = baffled_disc_efficiency(2 * np.pi * f / 343.2, r, w, n)
            model = float(wheel_radiation_efficiency(f, n, "faces", outer))
            assert abs(10 * np.log10(model / ref)) < 2.0, (fe.freq_hz[i], n, f, model, ref)
        checked += 1
    assert checked >= 8


def test_surface_integrals_and_areas(fe_wheel):
    from squeal_cli.acoustics.surface import radiating_surface
    s = radiating_surface(fe_wheel)
    outer = 0.362
    assert s.face_area == pytest.approx(2 * np.pi * outer ** 2, rel=0.05)   # both faces, ~ disc
    # tread 340 mm x 70 mm and flange tip 362 mm x 14 mm
    assert s.tread_area == pytest.approx(2 * np.pi * (0.34 * 0.07 + 0.362 * 0.014), rel=0.02)
    torsion = (fe_wheel.harmonic == 0) & (fe_wheel.family == "sin")
    assert np.all(s.faces[torsion] == 0) and np.all(s.tread[torsion] == 0)
    axial = fe_wheel.kinetic_fractions[:, 2] > 0.85            # clearly axial modes
    assert np.all(s.faces[axial] > 10 * s.tread[axial])


def test_surface_integral_of_a_rigid_translation_is_the_area_times_the_velocity_squared():
    """A free solid disc translating axially: u_n^2 = 1 / M^2 scaled on both faces, so the
    face integral is 2 pi a^2 / M (mass-normalised shape 1 / sqrt(M))."""
    from squeal_cli.acoustics.surface import radiating_surface
    from squeal_cli.dynamics.wheel_fe import CrossSection, Material, rectangle, solve_modes
    steel = Material(210e9, 0.3, 7850.0)
    a, h = 0.3, 0.02
    section = CrossSection((rectangle(0.0, a, -h / 2, h / 2, "steel"),), {"steel": steel},
                           clamp="none")
    fe = solve_modes(section, 0.01, 50.0, 1, min_freq_hz=-1.0)
    mass = 7850.0 * np.pi * a ** 2 * h
    s = radiating_surface(fe)
    translation = [i for i in range(len(fe.freq_hz))
                   if fe.harmonic[i] == 0 and fe.family[i] == "cos"
                   and fe.kinetic_fractions[i, 2] > 0.99]
    assert translation
    i = translation[0]
    assert s.faces[i] == pytest.approx(2 * np.pi * a ** 2 / mass, rel=1e-3)


def test_spl_falls_6_db_per_doubling_in_free_field():
    for radial, axial in ((1e-3, 0.0), (0.0, 1e-3), (4e-4, 6e-4)):
        levels = [float(spl_db(mean_square_pressure(radial, axial, d, 0.34, 0.0, 0.34,
                                                    ground=False)))
                  for d in (1.0, 2.0, 4.0, 8.0)]
        assert np.allclose(np.diff(levels), -20 * np.log10(2), atol=1e-9)


def test_monopole_level_and_ground_reflection():
    """1 mW from a monopole at 1 m in free field: Lp = Lw - 11 dB (10 lg 4 pi, rho c = 413);
    a rigid ground adds the image: +3 dB when both paths are equal in length."""
    from squeal_cli.acoustics.levels import C_AIR, RHO_AIR
    lw = 10 * np.log10(1e-3 / 1e-12)
    lp = float(spl_db(mean_square_pressure(1e-3, 0.0, 1.0, 0.0, 0.0, 0.0, ground=False)))
    assert lp == pytest.approx(lw - 10 * np.log10(4 * np.pi) + 10 * np.log10(
        RHO_AIR * C_AIR / 400.0), abs=1e-9)                     # 400 = p_ref^2 / W_ref
    with_ground = float(spl_db(mean_square_pressure(1e-3, 0.0, 100.0, 1e-3, 0.0, 1e-3)))
    free = float(spl_db(mean_square_pressure(1e-3, 0.0, 100.0, 1e-3, 0.0, 1e-3, ground=False)))
    assert with_ground - free == pytest.approx(10 * np.log10(2), abs=1e-4)


def test_dipole_points_along_the_axle():
    """The axial (dipole) power radiates 3x the average along the axle and nothing
    vertically above the wheel."""
    along = mean_square_pressure(0.0, 1.0, 5.0, 0.34, 0.0, 0.34, ground=False)
    mono = mean_square_pressure(1.0, 0.0, 5.0, 0.34, 0.0, 0.34, ground=False)
    above = mean_square_pressure(0.0, 1.0, 0.0, 5.34, 0.0, 0.34, ground=False)
    assert along / mono == pytest.approx(3.0)
    assert above == pytest.approx(0.0, abs=1e-20)
