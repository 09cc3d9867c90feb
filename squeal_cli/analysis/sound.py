"""From a time-domain trace to what sensors and microphones record (docs/sound.md).

The wheel's modal velocities q'_j(t) of the trace (last quarter of the record: the limit
cycle, the window of the vibration levels in ``limitcycle``) give

* at each sensor, the velocity v_s = sum_j phi_sj q'_j along its direction, its RMS and
  level [dB re 1e-6 m/s], and the acceleration level [dB re 1e-6 m/s^2] from the velocity
  spectrum, a(f) = 2 pi f v(f) (as the paper's Fig. 16);
* the sound power of every mode per frequency bin (``acoustics.radiation``), its total
  L_W [dB re 1 pW], A-weighted L_WA and one-third-octave band levels (NaN for bands
  beyond the trace's Nyquist frequency);
* at each microphone, the mean-square pressure from the axial (dipole) and radial
  (monopole) parts of the power (``acoustics.microphone``): SPL [dB re 2e-5 Pa],
  A-weighted, and per one-third-octave band.

Spectra are Hann-windowed and power-normalised (``acoustics.levels``): bin sums are mean
squares, so band levels and totals agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from squeal_cli.acoustics.levels import (A_REF, P_REF, V_REF, W_REF, a_weighting_db, band_sums,
                                         db, mean_square_spectrum, third_octave_bands)
from squeal_cli.acoustics.microphone import mean_square_pressure, spl_db
from squeal_cli.acoustics.radiation import modal_sound_power
from squeal_cli.errors import CaseError

BANDS_HZ = (100.0, 8000.0)      # nominal one-third-octave bands reported


@dataclass(frozen=True)
class Microphone:
    """A microphone abreast the wheel (SI): lateral distance from the track centreline,
    height above the rail head, on the "same" side as the simulated wheel or "opposite"."""

    name: str
    distance: float
    height: float
    side: str = "same"


@dataclass(frozen=True)
class MicrophoneLevels:
    name: str
    distance_m: float
    height_m: float
    side: str
    spl_db: float
    spl_dba: float
    band_spl_db: np.ndarray          # (b,)


@dataclass(frozen=True)
class SensorLevels:
    name: str
    direction: str
    velocity_rms_m_s: float
    velocity_db: float               # re 1e-6 m/s
    acceleration_rms_m_s2: float
    acceleration_db: float           # re 1e-6 m/s^2
    band_acceleration_db: np.ndarray  # (b,)


@dataclass(frozen=True)
class SoundResult:
    window_s: tuple[float, float]
    band_nominal_hz: np.ndarray      # (b,)
    sound_power_db: float            # re 1 pW
    sound_power_dba: float
    band_power_db: np.ndarray        # (b,)
    mode_power_db: np.ndarray        # (m,) per wheel mode
    axial_share: float               # fraction of the power from the axial motion
    microphones: tuple[MicrophoneLevels, ...]
    sensors: tuple[SensorLevels, ...]

    def as_record(self) -> dict:
        """The levels as plain JSON-able values (a sweep point's record, ``--json``)."""
        return {
            "sound_power_db": self.sound_power_db, "sound_power_dba": self.sound_power_dba,
            "axial_share": self.axial_share, "band_nominal_hz": self.band_nominal_hz.tolist(),
            "band_power_db": self.band_power_db.tolist(),
            "microphones": [{"name": m.name, "distance_m": m.distance_m, "height_m": m.height_m,
                             "side": m.side, "spl_db": m.spl_db, "spl_dba": m.spl_dba,
                             "band_spl_db": m.band_spl_db.tolist()} for m in self.microphones],
            "sensors": [{"name": s.name, "direction": s.direction,
                         "velocity_rms_m_s": s.velocity_rms_m_s, "velocity_db": s.velocity_db,
                         "acceleration_rms_m_s2": s.acceleration_rms_m_s2,
                         "acceleration_db": s.acceleration_db,
                         "band_acceleration_db": s.band_acceleration_db.tolist()}
                        for s in self.sensors],
        }


def _window(time: np.ndarray) -> np.ndarray:
    return time >= time[0] + 0.75 * (time[-1] - time[0])


def wheel_position(side: str, gauge: float) -> float:
    """Lateral position of the wheel [m] seen from a microphone on ``side``."""
    if side not in ("same", "opposite"):
        raise ValueError("side must be 'same' or 'opposite'")
    return 0.5 * gauge if side == "same" else -0.5 * gauge


def sound_from_trace(time: np.ndarray, modal_velocity: np.ndarray, acoustics,
                     microphones: tuple[Microphone, ...], gauge: float, wheel_radius: float,
                     ground: bool = True) -> SoundResult:
    """Sensor, sound-power and microphone levels of a trace's last quarter.

    Parameters
    ----------
    time : (t,) [s]
    modal_velocity : (t, m) wheel modal velocities [kg^1/2 m/s]
    acoustics : WheelAcoustics
        Surface integrals and sensor shapes in the order of the modes.
    microphones : microphones abreast the wheel
    gauge : track gauge [m] (the wheel is at +-gauge / 2)
    wheel_radius : rolling radius [m]: the height of the source above the rail head
    ground : add the rigid-ground reflection
    """
    keep = _window(time)
    dt = float(np.median(np.diff(time)))
    freq, ms = mean_square_spectrum(modal_velocity[keep].T, dt)          # (m, k)
    faces, tread = modal_sound_power(freq, ms, acoustics.nd, acoustics.faces, acoustics.tread,
                                     acoustics.outer_radius, acoustics.tread_width)
    axial, radial = faces.sum(axis=0), tread.sum(axis=0)                  # (k,)
    total = axial + radial
    a_gain = 10.0 ** (a_weighting_db(np.maximum(freq, 1e-3)) / 10.0)
    nominal, _, lower, upper = third_octave_bands(*BANDS_HZ)
    beyond = upper > freq[-1]                  # bands past the trace's Nyquist frequency

    def band_db(power, reference):
        out = db(band_sums(freq, power, lower, upper) / reference)
        out[..., beyond] = np.nan
        return out

    mics = []
    for mic in microphones:
        p2 = mean_square_pressure(radial, axial, mic.distance, mic.height,
                                  wheel_position(mic.side, gauge), wheel_radius, ground)
        mics.append(MicrophoneLevels(mic.name, mic.distance, mic.height, mic.side,
                                     float(spl_db(p2.sum())), float(spl_db((p2 * a_gain).sum())),
                                     band_db(p2, P_REF ** 2)))
    sensors = []
    if len(acoustics.sensors):
        v = modal_velocity[keep] @ acoustics.sensor_shapes.T                # (t, s)
        _, v_ms = mean_square_spectrum(v.T, dt)                            # (s, k)
        a_ms = (2 * np.pi * freq) ** 2 * v_ms
        for k, s in enumerate(acoustics.sensors):
            sensors.append(SensorLevels(
                s.name, s.direction, float(np.sqrt(v_ms[k].sum())),
                float(db(v_ms[k].sum() / V_REF ** 2)), float(np.sqrt(a_ms[k].sum())),
                float(db(a_ms[k].sum() / A_REF ** 2)),
                band_db(a_ms[k], A_REF ** 2)))
    total_w = float(total.sum())
    return SoundResult(
        window_s=(float(time[keep][0]), float(time[-1])), band_nominal_hz=nominal,
        sound_power_db=float(db(total_w / W_REF)),
        sound_power_dba=float(db((total * a_gain).sum() / W_REF)),
        band_power_db=band_db(total, W_REF),
        mode_power_db=db((faces + tread).sum(axis=1) / W_REF),
        axial_share=float(axial.sum() / total_w) if total_w > 0 else float("nan"),
        microphones=tuple(mics), sensors=tuple(sensors))


def microphone_spectrogram(time: np.ndarray, modal_velocity: np.ndarray, acoustics,
                           mic: Microphone, gauge: float, wheel_radius: float,
                           ground: bool = True, window_s: float = 0.01):
    """(frequencies [Hz], times [s], SPL [dB re 2e-5 Pa] (f, t)) at a microphone over the
    whole trace (like the paper's Fig. 15)."""
    from scipy.signal import spectrogram   # reports only: kept out of the workers
    fs = 1.0 / float(np.median(np.diff(time)))
    nper = max(16, int(window_s * fs))
    f, tt, psd = spectrogram(modal_velocity.T, fs=fs, window="hann", nperseg=nper,
                             noverlap=nper // 2, scaling="density")       # (m, f, t)
    ms = psd * (f[1] - f[0])
    shape = ms.shape
    faces, tread = modal_sound_power(f, ms.transpose(0, 2, 1).reshape(-1, len(f)),
                                     np.repeat(acoustics.nd, shape[2]),
                                     np.repeat(acoustics.faces, shape[2]),
                                     np.repeat(acoustics.tread, shape[2]), acoustics.outer_radius,
                                     acoustics.tread_width)
    axial = faces.reshape(shape[0], shape[2], -1).sum(axis=0).T           # (f, t)
    radial = tread.reshape(shape[0], shape[2], -1).sum(axis=0).T
    p2 = mean_square_pressure(radial, axial, mic.distance, mic.height,
                              wheel_position(mic.side, gauge), wheel_radius, ground)
    return f, tt + time[0], spl_db(p2)


def sensor_spectrogram(time: np.ndarray, modal_velocity: np.ndarray, shape: np.ndarray,
                       window_s: float = 0.01):
    """(frequencies [Hz], times [s], acceleration level [dB re 1e-6 m/s^2] (f, t)) of a
    sensor whose shape component per mode is ``shape`` (m,) (like the paper's Fig. 16)."""
    from scipy.signal import spectrogram   # reports only: kept out of the workers
    fs = 1.0 / float(np.median(np.diff(time)))
    nper = max(16, int(window_s * fs))
    f, tt, psd = spectrogram(modal_velocity @ shape, fs=fs, window="hann", nperseg=nper,
                             noverlap=nper // 2, scaling="density")
    a_ms = (2 * np.pi * f[:, None]) ** 2 * psd * (f[1] - f[0])
    return f, tt + time[0], db(a_ms / A_REF ** 2)


def _sensor_points(case) -> tuple:
    from squeal_cli.acoustics.wheel_data import SensorPoint
    return tuple(SensorPoint(s.name, s.radius_mm * 1e-3, np.radians(s.angle_deg), s.face,
                             s.direction) for s in case.output.sensor_specs)


def point_acoustics(loaded, case, wheel):
    """The acoustic data of the case's wheel for its sensors, or None with a reason when
    the wheel has no FE model (an imported modal-data file: its surface is unknown).

    Parameters
    ----------
    loaded : LoadedCase (for the data-file paths and error positions)
    case : Case, the resolved point
    wheel : WheelModes of the point (either side)

    Returns
    -------
    (WheelAcoustics | None, reason: str)
    """
    from squeal_cli.acoustics.wheel_data import load_fe_modes, sensor_shapes, wheel_acoustics
    from squeal_cli.analysis.model import DEFAULT_WHEEL, cache_dir
    from squeal_cli.config import file_digest
    from squeal_cli.dynamics.wheel_geometry import load_geometry
    if loaded.data_file(("wheel", "modes_file")) is not None:
        return None, ("no sound or sensor levels: the wheel comes from a modal-data file, "
                      "whose surface is unknown (give wheel.geometry_file)")
    geometry = loaded.data_file(("wheel", "geometry_file")) or DEFAULT_WHEEL
    sensors = _sensor_points(case)
    key = (str(geometry), file_digest(geometry), sensors)
    if key not in _ACOUSTICS:
        spec, _ = load_geometry(geometry)
        fe = load_fe_modes(geometry, key[1], cache_dir())
        for k, sensor in enumerate(sensors):
            try:
                sensor_shapes(fe, (sensor,))
            except ValueError as exc:
                if case.output.sensors is None:
                    raise CaseError([loaded.doc.problem(("output",), (
                        f"the default sensor '{sensor.name}' does not fit this wheel ({exc}): "
                        "set output.sensors"))]) from None
                where = ("output", "sensors", k, "radius_mm")
                raise CaseError([loaded.doc.problem(where, str(exc))]) from None
        _ACOUSTICS.clear()                      # one wheel at a time is enough
        _ACOUSTICS[key] = wheel_acoustics(fe, wheel.for_side("left"),
                                          spec.rolling_circle_z_mm * 1e-3, sensors)
    return _ACOUSTICS[key], ""


_ACOUSTICS: dict = {}       # (geometry path, digest, sensors) -> WheelAcoustics


def microphones_of(case) -> tuple[Microphone, ...]:
    """The case's microphones (or the paper's) in SI."""
    return tuple(Microphone(m.name, m.distance_m, m.height_m, m.side)
                 for m in case.output.microphone_specs)


def point_sound(loaded, case, model, trace):
    """(SoundResult | None, reason) of a simulated point (see ``sound_from_trace``)."""
    acoustics, reason = point_acoustics(loaded, case, model.wheel)
    if acoustics is None:
        return None, reason
    if trace.wheel_modal_velocity.shape[0] < 16:
        return None, "no sound levels: the trace is too short"
    return sound_from_trace(trace.time, trace.wheel_modal_velocity, acoustics,
                            microphones_of(case), case.track.gauge_mm * 1e-3,
                            model.wheel.rolling_radius, case.output.ground == "rigid"), ""
