"""Build the physics of one resolved sweep point: wheel and rail modal models at the
contact positions, the coupled state-space model and the steady contact state of each
contact point (Eqs. 1-18, 20), with the case's wheel dampers (added modal damping) and
tuned absorbers (their own degrees of freedom, ``dynamics.absorber``, with the wheel's
mode shapes at their attachment points from its FE model).

Data files: a case names wheel modes (``wheel.modes_file``: HDF5 or CSV), a wheel
geometry to generate them from (``wheel.geometry_file``), or neither (the shipped
``configs/wheel_resilient_tram.yaml``); likewise rail modes (``rail.modes_file``) or the
shipped ``configs/track_grooved_tram.yaml`` fitted on the fly. Generated and fitted data
(and a geometry's FE modes, for the sound and the sensors: ``acoustics.wheel_data``)
are cached on disk by the SHA-256 of their source file (``$SQUEAL_CACHE``, default
``~/.cache/squeal``), so each is computed once per machine.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from squeal_cli.acoustics.wheel_data import (SensorPoint, load_fe_modes, match_modes,
                                             save_fe_modes, sensor_shapes)
from squeal_cli.config import Case, LoadedCase, file_digest
from squeal_cli.contact.friction import FrictionLaw
from squeal_cli.contact.hertz import HertzContact, HertzGeometry, shear_modulus
from squeal_cli.dynamics.absorber import Absorber
from squeal_cli.dynamics.coupled import CoupledModel, rail_shapes
from squeal_cli.dynamics.modal_files import (read_rail_modes, read_wheel_modes, write_rail_modes,
                                            write_wheel_modes)
from squeal_cli.dynamics.rail import FIT_VERSION, fit_track, load_track
from squeal_cli.dynamics.wheel import WheelModes, read_wheel_csv
from squeal_cli.dynamics.wheel_geometry import (WHEEL_FE_VERSION, generate_wheel_modes,
                                                load_geometry)
from squeal_cli.errors import CaseError

REPO_CONFIGS = Path(__file__).resolve().parent.parent.parent / "configs"
DEFAULT_WHEEL = REPO_CONFIGS / "wheel_resilient_tram.yaml"
DEFAULT_TRACK = REPO_CONFIGS / "track_grooved_tram.yaml"


def model_identity(case: Case) -> dict:
    """What defines the wheel and rail models beyond the case's own keys, for a point's
    identity: the content of the shipped default wheel / track when the case names no file,
    and the versions of the rail-fitting procedure and of the wheel-mode generator (a new
    fit or generator gives new results, so it must give new point ids, or a resumed sweep
    would keep results of the old model)."""
    out = {"rail_fit_version": FIT_VERSION}
    if case.wheel.modes_file is None:
        out["wheel_fe_version"] = WHEEL_FE_VERSION
        if case.wheel.geometry_file is None:
            out["default_wheel"] = "sha256:" + file_digest(DEFAULT_WHEEL)
    if case.rail.modes_file is None:
        out["default_track"] = "sha256:" + file_digest(DEFAULT_TRACK)
    return out


def cache_dir() -> Path:
    """Where generated wheel modes and fitted rail modes are kept."""
    path = Path(os.environ.get("SQUEAL_CACHE", Path.home() / ".cache" / "squeal"))
    path.mkdir(parents=True, exist_ok=True)
    return path


@lru_cache(maxsize=8)
def _wheel_from_geometry(path: str, digest: str) -> WheelModes:
    cached = cache_dir() / f"wheel-{digest[:16]}-fe{WHEEL_FE_VERSION}.h5"
    if cached.is_file():
        return read_wheel_modes(cached)
    spec, section = load_geometry(path)
    modes, fe = generate_wheel_modes(spec, section, source=f"FE model of {Path(path).name}")
    write_wheel_modes(cached, modes)
    save_fe_modes(cache_dir(), digest, fe)      # the sound and the sensors need the FE modes
    return modes


@lru_cache(maxsize=8)
def _wheel_from_file(path: str, digest: str) -> WheelModes:
    return read_wheel_csv(path) if path.lower().endswith(".csv") else read_wheel_modes(path)


@lru_cache(maxsize=8)
def _rail_from_track(path: str, digest: str):
    cached = cache_dir() / f"rail-{digest[:16]}-fit{FIT_VERSION}.h5"   # fit changes: new key
    if cached.is_file():
        return read_rail_modes(cached)
    track, spec = load_track(path)
    fits = fit_track(track, spec)
    write_rail_modes(cached, fits, f"analytic track: {track.name}")
    return read_rail_modes(cached)


@lru_cache(maxsize=8)
def _rail_from_file(path: str, digest: str):
    return read_rail_modes(path)


def wheel_modes(loaded: LoadedCase, case: Case) -> WheelModes:
    """The wheel's modal model named by the case (left-wheel coordinates)."""
    modes_file = loaded.data_file(("wheel", "modes_file"))
    geometry = loaded.data_file(("wheel", "geometry_file"))
    if modes_file is not None:
        return _wheel_from_file(str(modes_file), file_digest(modes_file))
    if geometry is None:
        return default_wheel_modes()
    return _wheel_from_geometry(str(geometry), file_digest(geometry))


def default_wheel_modes() -> WheelModes:
    """The shipped default wheel's modal model (its FE modes, from the disk cache)."""
    return _wheel_from_geometry(str(DEFAULT_WHEEL), file_digest(DEFAULT_WHEEL))


def rail_modes(loaded: LoadedCase, case: Case):
    """The rail's equivalent modes named by the case, per direction."""
    modes_file = loaded.data_file(("rail", "modes_file"))
    if modes_file is not None:
        return _rail_from_file(str(modes_file), file_digest(modes_file))
    return _rail_from_track(str(DEFAULT_TRACK), file_digest(DEFAULT_TRACK))


def check_model_data(loaded: LoadedCase, cases) -> None:
    """Read every wheel and rail modal-data file that ``cases`` (the resolved cases of a
    plan's points) name, and parse every wheel geometry file, so that bad data is one
    error when the case is validated (``file:line`` or ``file: /dataset``), not a failure
    of every point. The shipped default wheel and track are not checked (nor a geometry
    solved: that waits for the first point). Raises :class:`CaseError`."""
    seen = set()
    for case in cases:
        for key in (("wheel", "modes_file"), ("wheel", "geometry_file"), ("rail", "modes_file")):
            value = getattr(getattr(case, key[0]), key[1])
            if value is None or (key, value) in seen:
                continue
            seen.add((key, value))
            path = Path(value) if Path(value).is_absolute() else loaded.base_dir / value
            if key == ("wheel", "geometry_file"):
                load_geometry(path)
            elif key[0] == "wheel":
                _wheel_from_file(str(path), file_digest(path))
            else:
                _rail_from_file(str(path), file_digest(path))


def wheel_on_vehicle_side(case: Case) -> str:
    """left or right: the inner wheel of a left-hand curve is the left one."""
    inner_side = "left" if case.track.curve_direction == "left" else "right"
    other = "right" if inner_side == "left" else "left"
    return inner_side if case.wheel.side == "inner" else other


@dataclass(frozen=True)
class ContactState:
    """Steady state of one contact point (Eqs. 17, 18): SI units."""

    name: str                # "I" or "II"
    zone: str                # tread / flange / flange_back
    lateral_position: float  # Y_w [m]
    theta: float             # contact angle [rad]
    normal_load: float       # F30 [N]
    xi: float                # gamma1 [-]
    eta: float               # gamma2 [-]
    phi: float               # spin [1/m]
    hertz: HertzGeometry
    at_load: HertzContact    # a, b, approach delta0, C_H, k_H at F30


@dataclass(frozen=True)
class PointModel:
    """Everything the analyses of one point need."""

    coupled: CoupledModel
    contacts: tuple[ContactState, ...]
    wheel: WheelModes          # on the vehicle side of the point, shapes at the contacts
    V0: float                  # [m/s]
    G: float                   # [Pa]
    nu: float
    friction: FrictionLaw


def _with_dampers(loaded: LoadedCase, case: Case, wheel: WheelModes) -> WheelModes:
    """The wheel with the damping of ``wheel.added_damping`` added to the modes each
    damper selects (after damping_ratio and loss_factor_scale). A damper that names an
    unknown label, or selects no mode, is a CaseError at its key."""
    for k, damper in enumerate(case.wheel.added_damping or ()):
        where = ("wheel", "added_damping", k)
        unknown = sorted(set(damper.labels or ()) - set(wheel.label))
        if unknown:
            raise CaseError([loaded.doc.problem(where + ("labels",),
                                                f"{wheel.source or 'the wheel'} has no mode "
                                                f"labelled {', '.join(map(repr, unknown))}")])
        mask = wheel.select(damper.character, damper.min_nodal_diameters,
                            damper.max_nodal_diameters, damper.min_freq_hz, damper.max_freq_hz,
                            damper.labels)
        if not mask.any():
            raise CaseError([loaded.doc.problem(where, f"{damper.name!r} selects no mode of "
                                                       f"{wheel.source or 'the wheel'}")])
        try:
            wheel = wheel.with_added_damping(np.where(mask, damper.damping_ratio, 0.0))
        except ValueError as exc:
            raise CaseError([loaded.doc.problem(where + ("damping_ratio",), str(exc))]) from None
    return wheel


@lru_cache(maxsize=8)
def _attachment_shapes(path: str, digest: str, points: tuple[SensorPoint, ...]) -> np.ndarray:
    """(p, m) mode shapes along each point's direction [1/sqrt(kg)] of the wheel generated
    from geometry ``path``, in the order of its (left-wheel) WheelModes."""
    spec, _ = load_geometry(path)
    fe = load_fe_modes(path, digest, cache_dir())
    index = match_modes(fe, _wheel_from_geometry(path, digest), spec.rolling_circle_z_mm * 1e-3)
    return sensor_shapes(fe, points)[:, index]


def _absorbers(loaded: LoadedCase, case: Case, wheel: WheelModes) -> tuple[Absorber, ...]:
    """The tuned absorbers of ``wheel.absorbers``, one per unit, with the wheel's mode
    shapes at each unit's attachment point along its direction (from the wheel's FE
    model; the axial component mirrored for a right wheel). A point off the wheel's
    section is a CaseError at its radius."""
    geometry = loaded.data_file(("wheel", "geometry_file")) or DEFAULT_WHEEL
    out = []
    for k, spec in enumerate(case.wheel.absorbers or ()):
        angles = [math.radians(spec.angle_deg) + 2 * math.pi * j / spec.count
                  for j in range(spec.count)]
        points = tuple(SensorPoint(spec.name, spec.radius_mm * 1e-3, angle, spec.face,
                                   spec.direction) for angle in angles)
        try:
            shapes = _attachment_shapes(str(geometry), file_digest(geometry), points)
        except ValueError as exc:
            raise CaseError([loaded.doc.problem(("wheel", "absorbers", k, "radius_mm"),
                                                str(exc))]) from None
        if spec.direction == "axial" and wheel.side == "right":
            shapes = -shapes
        for j, shape in enumerate(shapes):
            name = spec.name if spec.count == 1 else f"{spec.name} #{j + 1}"
            out.append(Absorber(spec.mass_kg, spec.frequency_hz, spec.damping_ratio, shape,
                                name))
    return tuple(out)


def build_point_model(loaded: LoadedCase, case: Case) -> PointModel:
    """The coupled model and contact states of a resolved case (all contact values
    filled, e.g. by squeal_cli.steady_state.resolve_steady_state)."""
    side = wheel_on_vehicle_side(case)
    wheel = wheel_modes(loaded, case).for_side(side)
    if case.wheel.damping_ratio is not None:
        wheel = wheel.with_damping_ratio(case.wheel.damping_ratio)
    if case.wheel.loss_factor_scale is not None:
        try:
            wheel = wheel.with_loss_factor_scale(case.wheel.loss_factor_scale)
        except ValueError as exc:
            raise CaseError([loaded.doc.problem(("wheel", "loss_factor_scale"),
                                                f"{exc}; {wheel.source} has none")]) from None
    wheel = _with_dampers(loaded, case, wheel)
    E = case.contact.elastic.young_modulus_GPa * 1e9
    nu = case.contact.elastic.poisson_ratio
    contacts = []
    for name in ("I", "II")[: case.contact.n_points]:
        point = getattr(case.contact, name)
        zone = "tread" if name == "I" else ("flange" if case.wheel.side == "outer" else "flange_back")
        theta = math.radians(point.contact_angle_deg)
        load = point.normal_load_kN * 1e3
        if point.hertz.semi_axes is not None:
            s = point.hertz.semi_axes
            geometry = HertzGeometry.from_semi_axes(s.a_mm * 1e-3, s.b_mm * 1e-3, s.at_load_kN * 1e3,
                                                    E, nu)
        else:
            r = point.hertz.radii
            try:
                geometry = HertzGeometry.from_radii(r.wheel_rolling_radius_mm * 1e-3,
                                                    r.wheel_transverse_radius_mm * 1e-3,
                                                    r.rail_transverse_radius_mm * 1e-3, theta, E, nu,
                                                    r.rail_longitudinal_radius_mm * 1e-3)
            except ValueError as exc:
                raise CaseError([loaded.doc.problem(("contact", name, "hertz", "radii"),
                                                    str(exc))]) from None
        contacts.append(ContactState(name, zone, point.lateral_position_mm * 1e-3, theta, load,
                                     point.creepage_long, point.creepage_lat, point.spin_1_per_m,
                                     geometry, geometry.at_load(load)))
    try:
        Phi_w = np.vstack([wheel.shapes_at(c.lateral_position, c.zone).T for c in contacts])
    except ValueError as exc:
        raise CaseError([loaded.doc.problem(("contact",), f"{exc}")]) from None
    omega_r, zeta_r, Phi_r = rail_shapes(rail_modes(loaded, case), len(contacts))
    coupled = CoupledModel(2 * np.pi * wheel.freq_hz, wheel.damping_ratio, Phi_w, omega_r, zeta_r,
                           Phi_r, np.array([c.theta for c in contacts]),
                           _absorbers(loaded, case, wheel))
    return PointModel(coupled, tuple(contacts), wheel, case.vehicle.speed_kmh / 3.6,
                      shear_modulus(E, nu), nu, FrictionLaw.from_case(case.friction, case.creep_force))
