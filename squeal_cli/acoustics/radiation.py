"""Radiation efficiency of railway-wheel modes and the sound power they radiate.

The sound power of a vibrating surface is W = rho0 c0 sigma int_S <v_n^2> dS: the
mean-square normal velocity integrated over the radiating surface times the radiation
efficiency sigma (Fahy & Gardonio, *Sound and Structural Vibration*, 2nd ed., 2007).
For a wheel the power of each mode is split, as in Thompson's rolling-noise model (TWINS;
Thompson, *Railway Noise and Vibration*, 2009; Thompson & Jones, J. Sound Vib. 253 (2002)
401-419; the wheel powers "from axial motion" and "from radial motion" of the University
of Southampton's Train Noise Expert), into the axial motion of the wheel's faces (web and
tyre sides), radiating like a plate, and the radial motion of the tyre's running
surface, radiating like a cylinder's surface, each with its own efficiency.

Model of the efficiency (this module). Thompson & Jones fitted simple formulae to their
BEM results; they could not be read at the source and are not reproduced. Instead:

* faces: a mode with n nodal diameters radiates from the faces as a multipole whose lowest
  spherical-harmonic order is l = n + 1 (the faces of a thin wheel move together, so their
  normal velocities are opposite: n = 0 is a dipole, as an unbaffled plate). It is given
  the exact efficiency of a sphere vibrating in that harmonic (Junger & Feit, *Sound,
  Structures, and Their Interaction*, 2nd ed., 1986; Fahy & Gardonio 2007),

      sigma_l(x) = 1 / (x^2 |h_l'(x)|^2),

  h_l the spherical Hankel function, at x = k a / sqrt(2): the sphere with the area of the
  two faces, 4 pi (a / sqrt 2)^2 = 2 pi a^2, a the outer radius. sigma_0 = x^2 / (1 + x^2),
  sigma_1 = x^4 / (4 + x^4); sigma_l ~ x^(2l+2) below the coincidence x ~ l and -> 1
  above it.
* tread: the running surface, a band of width b on the rim, with n nodal diameters:
  sigma_n(k a) sigma_0(k b), the circumferential order's sphere efficiency times a
  monopole-like factor of the band's width.

Both were chosen against a boundary-element computation (``scripts/bem_check.py``,
bempp-cl; ``tests/data/bem_radiation.csv``) of a disc of the wheel's radius, unbaffled:
faces (axial velocity (r/a)^n cos n theta) within 1.2 dB RMS and 3.4 dB at most, tread
(a 100 mm band) within 2.6 dB RMS and 7 dB at most (at ka = 1, where the power is
negligible) over ka = 1-10 and n = 0, 2, 3; the face model is also compared with a
Rayleigh integral of FE axial modes in ``tests/test_acoustics.py``. Squeal lives near or
above coincidence (a 680 mm wheel: the n = 3 modes near 1.5 kHz have ka ~ 9.6), where the
efficiencies are close to 1 and the power depends on the surface velocity.

Cross-terms between modes are neglected: modes of different n or family are exactly
orthogonal in radiation for an axisymmetric body; modes of the same n and family but
different nodal circles are not, and their interference is ignored.
"""

from __future__ import annotations

import numpy as np

from squeal_cli.acoustics.levels import C_AIR, RHO_AIR


def sphere_radiation_efficiencies(max_order: int, ka) -> np.ndarray:
    """Radiation efficiencies sigma_l = 1 / ((ka)^2 |h_l'(ka)|^2) of a sphere vibrating in
    the spherical harmonics l = 0 ... ``max_order`` (Junger & Feit 1986), all at once.

    The spherical Hankel functions h_l = j_l + i y_l come from the upward recurrence
    h_(l+1) = (2l + 1) / x h_l - h_(l-1) from h_0 = (sin x - i cos x) / x and h_1 (NIST
    DLMF sections 10.49 and 10.51), stable for h_l since y_l dominates where j_l's upward
    recurrence is not (x < l); their derivatives from h_l' = h_(l-1) - (l + 1) / x h_l,
    h_0' = -h_1 (same sections). It agrees with scipy.special's spherical_jn / spherical_yn to 1e-12
    and costs one pass over the frequencies per order instead of two library calls per
    order (whose wrappers cost more than the functions: a point's sound analysis spent
    5-6 ms in them).

    Parameters
    ----------
    max_order : int
        Highest spherical-harmonic order >= 0.
    ka : array_like
        Helmholtz number k a [-], > 0.

    Returns
    -------
    ndarray
        (max_order + 1, *ka.shape) sigma [-]; 0 where |h_l'| overflows (ka -> 0).
    """
    if max_order < 0:
        raise ValueError("order must be >= 0")
    x = np.asarray(ka, dtype=float)
    out = np.empty((max_order + 1,) + x.shape)
    with np.errstate(over="ignore", invalid="ignore"):
        sin, cos, inv = np.sin(x), np.cos(x), 1.0 / x
        j_prev, y_prev = sin * inv, -cos * inv                        # h_0
        j, y = (j_prev - cos) * inv, (y_prev - sin) * inv              # h_1
        for order in range(max_order + 1):
            if order == 0:
                dj, dy = -j, -y
            else:
                dj, dy = j_prev - (order + 1) * inv * j, y_prev - (order + 1) * inv * y
            out[order] = 1.0 / (x * x * (dj * dj + dy * dy))
            if order >= 1:
                step = (2 * order + 1) * inv
                j_prev, j = j, step * j - j_prev
                y_prev, y = y, step * y - y_prev
    out[~np.isfinite(out)] = 0.0
    return out


def sphere_radiation_efficiency(order: int, ka):
    """Radiation efficiency of a sphere vibrating in the spherical harmonic of ``order``
    l: sigma_l = 1 / ((ka)^2 |h_l'(ka)|^2) (Junger & Feit 1986;
    ``sphere_radiation_efficiencies``).

    Parameters
    ----------
    order : int
        Spherical-harmonic order l >= 0 (0 pulsating, 1 oscillating sphere).
    ka : array_like
        Helmholtz number k a [-], > 0.

    Returns
    -------
    ndarray
        sigma [-]; it tends to 1 as ka grows and, for l >= 2, overshoots 1 near ka ~ l
        (by 0.3 dB for l = 2, 1.5 dB for l = 5, 3 dB for l = 13).
    """
    return sphere_radiation_efficiencies(order, ka)[order]


def baffled_piston_radiation_efficiency(ka):
    """Radiation efficiency of a rigid circular piston in an infinite baffle,
    sigma = 1 - J1(2ka) / ka (Kinsler et al., *Fundamentals of Acoustics*, 4th ed.,
    2000); (ka)^2 / 2 for ka << 1.

    Parameters
    ----------
    ka : array_like
        k times the piston radius [-].
    """
    from scipy.special import j1
    x = np.asarray(ka, dtype=float)
    return 1.0 - j1(2.0 * x) / x


def wheel_radiation_efficiency(freq_hz, nodal_diameters: int, part: str, radius: float,
                               tread_width: float = 0.1, c0: float = C_AIR):
    """Radiation efficiency of a wheel mode's axial ("faces") or radial ("tread") motion:
    sigma_(n+1)(k a / sqrt 2) and sigma_n(k a) sigma_0(k b) (module docstring).

    Parameters
    ----------
    freq_hz : array_like
        Frequency of the vibration [Hz] (not necessarily the mode's natural frequency).
    nodal_diameters : int
        n >= 0 of the mode.
    part : str
        "faces" (axial motion of the web and tyre sides) or "tread" (radial motion of the
        running surface).
    radius : float
        Outer radius of the wheel a [m].
    tread_width : float
        Width of the running surface b [m] (tread only).
    c0 : float
        Speed of sound [m/s].

    Returns
    -------
    ndarray
        sigma [-].
    """
    if part not in ("faces", "tread"):
        raise ValueError("part must be 'faces' or 'tread'")
    n = int(nodal_diameters)
    return wheel_radiation_efficiencies(freq_hz, n, radius, tread_width, c0)[part][n]


def wheel_radiation_efficiencies(freq_hz, max_nodal_diameters: int, radius: float,
                                 tread_width: float = 0.1,
                                 c0: float = C_AIR) -> dict[str, np.ndarray]:
    """The efficiencies of ``wheel_radiation_efficiency`` for n = 0 ...
    ``max_nodal_diameters`` at once: {"faces": (n + 1, k), "tread": (n + 1, k)}, row n
    the modes with n nodal diameters."""
    n = int(max_nodal_diameters)
    if n < 0:
        raise ValueError("nodal diameters must be >= 0")
    k = 2.0 * np.pi * np.maximum(np.asarray(freq_hz, dtype=float), 1e-6) / c0
    faces = sphere_radiation_efficiencies(n + 1, k * radius / np.sqrt(2.0))[1:]
    band = (k * tread_width) ** 2 / (1.0 + (k * tread_width) ** 2)       # sigma_0(k b)
    return {"faces": faces, "tread": sphere_radiation_efficiencies(n, k * radius) * band}


def modal_sound_power(freq_hz: np.ndarray, modal_velocity_ms: np.ndarray,
                      nodal_diameters: np.ndarray, face_integral: np.ndarray,
                      tread_integral: np.ndarray, radius: float, tread_width: float,
                      rho0: float = RHO_AIR, c0: float = C_AIR):
    """Sound power spectra of the modes of a wheel.

    W_j(f) = rho0 c0 [sigma_faces(f, n_j) I_faces,j + sigma_tread(f, n_j) I_tread,j]
    <q'_j^2>(f), with I the integrals of the squared mass-normalised normal shape over the
    faces and the running surface and <q'_j^2>(f) the mean-square modal velocity per
    frequency bin.

    Parameters
    ----------
    freq_hz : (k,) bin frequencies [Hz]
    modal_velocity_ms : (m, k) mean-square modal velocity per bin [kg m^2/s^2]
    nodal_diameters : (m,) n of each mode
    face_integral, tread_integral : (m,) int |phi_n|^2 dS [m^2/kg]
    radius : outer radius of the wheel [m]
    tread_width : width of its running surface [m]

    Returns
    -------
    (faces, tread) : two (m, k) arrays, sound power per mode and bin [W]
    """
    nd = np.asarray(nodal_diameters, dtype=int)
    sigma = wheel_radiation_efficiencies(freq_hz, int(nd.max(initial=0)), radius, tread_width,
                                         c0)
    ms = np.asarray(modal_velocity_ms, dtype=float)
    faces = rho0 * c0 * sigma["faces"][nd] * np.asarray(face_integral, dtype=float)[:, None] * ms
    tread = rho0 * c0 * sigma["tread"][nd] * np.asarray(tread_integral, dtype=float)[:, None] * ms
    return faces, tread
