"""The results file (HDF5): the only module that imports h5py for results.

Layout (DESIGN.md): one file per sweep, groups of 1-D column tables that pandas and
xarray can read, a ``units`` attribute on every dataset, and the case text and software
versions as root attributes::

    /points   point_id, index, one column per sweep axis (file units, named by the axis)
    /cea      point_id, rank (0 = least stable), freq_hz [Hz], real_per_s [1/s],
              damping_ratio [-], label (dominant wheel mode)
    /td       point_id, status, frequency, levels, growth rate, sound power and the levels
              at each microphone and sensor (sweeps)
    /bands    one-third-octave band levels of the sound power, microphones and sensors

Each table is also a netCDF-4 group: its row number ``row`` (0 .. n-1) is an HDF5
dimension scale attached to every column, so ``xarray.open_dataset(path, group="points",
engine="h5netcdf")`` reads it as variables along the dimension ``row`` (no phony
dimensions); strings are variable-length UTF-8. With plain h5py or pandas ``row`` is just
one more column of the same length.

Root attributes: ``kind`` = "squeal results", ``schema_version``, ``case_name``,
``case_file`` (absolute path), ``case_text``, ``set_overrides`` and the versions; a file
of another kind at the output is never overwritten (:func:`results_case`).

Built in memory and written atomically (``squeal_cli.storage``): a crash or a full disk
leaves the previous file, never half a file, and no temporary file. A sweep gathers its
rows in a :class:`ResultsTable` as the points finish and writes the file from it every
few seconds (``sweep.runner``), never reading its point files again.
"""

from __future__ import annotations

import json
from contextlib import contextmanager
from functools import lru_cache
from importlib import metadata
from pathlib import Path

import h5py
import numpy as np
import yaml

from squeal_cli.errors import CaseError
from squeal_cli.storage import hdf5_written
from squeal_cli.sweep.records import FULL_RATE, TRACE_FIELDS, point_dir
from squeal_cli.units import split_unit

SCHEMA_VERSION = 1
KIND = "squeal results"
TABLES = ("points", "cea", "td", "bands")
ROW = "row"                 # the dimension (scale) of every table column


@lru_cache(maxsize=1)
def _versions() -> dict[str, str]:
    out = {}
    for name in ("squeal", "numpy", "scipy", "numba", "h5py", "pydantic", "scikit-fem"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "unknown"
    return out


@contextmanager
def _written(path: Path, kind: str = KIND):
    """An HDF5 file built in memory and written atomically when complete."""
    with hdf5_written(path) as f:
        f.attrs["kind"] = kind
        f.attrs["schema_version"] = SCHEMA_VERSION
        yield f


def results_case(path: str | Path) -> str | None:
    """The name of the case whose results ``path`` holds; None when there is no file.
    Raises CaseError when a file is there that is not a squeal results file (squeal
    never overwrites it). Results files written before the ``kind`` attribute are
    recognised by their case text and /points table."""
    path = Path(path)
    if not path.exists():
        return None
    refuse = CaseError.single(str(path), "exists and is not a squeal results file: squeal will "
                                         "not overwrite it (choose another output, or move it)")
    if not path.is_file() or not h5py.is_hdf5(path):
        raise refuse
    try:
        with h5py.File(path, "r") as f:
            attrs = dict(f.attrs)
            legacy = "case_text" in attrs and "points" in f and "point_id" in f["points"]
    except OSError:
        raise refuse from None
    if attrs.get("kind") != KIND and not legacy:
        raise refuse
    name = attrs.get("case_name")
    if name is None:                         # written before case_name was stored
        try:
            name = (yaml.safe_load(str(attrs.get("case_text", ""))) or {}).get("name")
        except (yaml.YAMLError, AttributeError):
            name = None
        name = name or Path(str(attrs.get("case_file", path))).stem
    return str(name)


def _case_and_axes(f: h5py.File, plan, point_ids: list[str], overrides: list[dict]) -> h5py.Group:
    """Root attributes (case text, versions) and the /points group with the point ids
    and one column per sweep axis (file units)."""
    f.attrs["case_name"] = plan.loaded.name
    f.attrs["case_file"] = str(Path(plan.loaded.path).resolve())
    f.attrs["case_text"] = plan.loaded.doc.text if plan.loaded.doc.text is not None else \
        Path(plan.loaded.path).read_text(encoding="utf-8")
    f.attrs["set_overrides"] = json.dumps(list(plan.loaded.sets))    # --set, as typed
    for name, version in _versions().items():
        f.attrs[f"version_{name}"] = version
    points = f.create_group("points")
    _column(points, "point_id", point_ids, "")
    for axis in plan.axes:
        values = [o[axis.name] for o in overrides]
        unit = split_unit(axis.name.split(".")[-1])[1] or "1"
        _column(points, axis.name, values, "" if values and isinstance(values[0], str) else unit)
    return points


def _cea_group(f: h5py.File, rows: list[tuple]) -> None:
    """/cea from (point_id, rank, freq_hz, real_per_s, damping_ratio, label) rows."""
    cea = f.create_group("cea")
    for k, (key, units) in enumerate((("point_id", ""), ("rank", "1"), ("freq_hz", "Hz"),
                                      ("real_per_s", "1/s"), ("damping_ratio", "1"),
                                      ("label", ""))):
        values = [row[k] for row in rows]
        measured = key in ("freq_hz", "real_per_s", "damping_ratio")
        _column(cea, key, [_number(v) for v in values] if measured else values, units)


def _tables_as_netcdf(f: h5py.File) -> None:
    """Give each table group its dimension: a ``row`` scale (0 .. n-1, named for netCDF-4)
    attached to every column, so that xarray (h5netcdf) reads the group as a dataset."""
    for name in TABLES:
        if name not in f:
            continue
        group = f[name]
        columns = [ds for ds in group.values() if isinstance(ds, h5py.Dataset)]
        lengths = {len(ds) for ds in columns}
        if len(lengths) > 1:
            raise AssertionError(f"/{name}: columns of different lengths {sorted(lengths)}")
        row = group.create_dataset(ROW, data=np.arange(lengths.pop() if lengths else 0,
                                                       dtype=np.int64),
                                   maxshape=(None,), chunks=True)
        row.attrs["units"] = "1"
        row.make_scale(ROW)
        for ds in columns:
            ds.dims[0].attach_scale(row)


def _column(group: h5py.Group, name: str, values, units: str) -> None:
    data = np.asarray(values)
    if data.dtype.kind in "UO" or (data.size == 0 and units == ""):
        data = np.asarray([str(v) for v in values], dtype=h5py.string_dtype())
    ds = group.create_dataset(name, data=data, maxshape=(None,), chunks=True)
    ds.attrs["units"] = units


def write_cea_results(path: str | Path, plan, results) -> None:
    """Write the CEA of the points of ``plan``: results is a list of (point, CEAResult)."""
    with _written(Path(path)) as f:
        points = _case_and_axes(f, plan, [p.point_id for p, _ in results],
                                [p.overrides for p, _ in results])
        _column(points, "index", [p.index for p, _ in results], "1")
        _cea_group(f, [(p.point_id, rank, e.freq_hz, e.growth_rate, e.damping_ratio, e.label)
                       for p, r in results for rank, e in enumerate(r.eigenvalues)])
        _tables_as_netcdf(f)


def write_trace(path: str | Path, point, trace, summary: dict) -> None:
    """One point's decimated traces: /trace/<name> datasets with units, the full-rate
    channels the case keeps in /trace/full_rate/<channel>, and the verdict as root
    attributes."""
    path = Path(path)
    with _written(path) as f:
        f.attrs["point_id"] = point.point_id
        for key, value in summary.items():
            if isinstance(value, (int, float, str)) and value is not None:
                f.attrs[key] = value
        g = f.create_group("trace")
        columns = {"time": (trace.time, "s"),
                   "wheel_velocity_xyz": (trace.wheel_velocity, "m/s"),
                   "rail_velocity_xyz": (trace.rail_velocity, "m/s"),
                   "wheel_axial": (trace.axial, "m/s"), "wheel_radial": (trace.radial, "m/s"),
                   "normal_force": (trace.normal_force, "N"), "creepage": (trace.creepage, "1"),
                   "penetration": (trace.penetration, "m"),
                   "contact_force_123": (trace.contact_force, "N"),
                   "wheel_velocity_per_contact_xyz": (trace.wheel_velocity_all, "m/s"),
                   "rail_velocity_per_contact_xyz": (trace.rail_velocity_all, "m/s")}
        for name, (data, units) in columns.items():
            ds = g.create_dataset(name, data=np.asarray(data))
            ds.attrs["units"] = units
        if trace.full_rate:
            _full_rate_group(g, trace.full_rate, TRACE_FIELDS)


_POINT_COLUMNS = {                          # record key -> (dataset name, units)
    "index": ("index", "1"), "count": ("count", "1"), "status": ("status", ""),
    "reason": ("reason", ""), "wall_s": ("wall_s", "s"),
    "steady_state_entry": ("steady_state_entry", ""), "table_mu0": ("table_mu0", "1"),
    "mu0_substituted": ("mu0_substituted", "1"), "contact_points": ("contact_points", "1"),
    "normal_load_I_kN": ("normal_load_I_kN", "kN"), "normal_load_II_kN": ("normal_load_II_kN", "kN"),
    "lateral_position_I_mm": ("lateral_position_I_mm", "mm"),
    "angle_of_attack_deg": ("angle_of_attack_deg", "deg"),
    "code": ("code", ""),
}
_TD_COLUMNS = {
    "status": "", "freq_hz": "Hz", "growth_rate_per_s": "1/s", "axial_rms_m_s": "m/s",
    "radial_rms_m_s": "m/s", "axial_peak_m_s": "m/s", "radial_peak_m_s": "m/s", "axial_db": "dB re 1e-6 m/s",
    "radial_db": "dB re 1e-6 m/s", "axial_over_V0": "1", "radial_over_V0": "1",
    "time_to_limit_cycle_s": "s", "wall_s": "s", "warning": "", "stop_rule": "",
    "stop_time_s": "s",
}


def _number(value):
    return np.nan if value is None else value


_CEA_NUMBERS = ("freq_hz", "real_per_s", "damping_ratio")
_INTERNED = ("status", "reason", "code", "steady_state_entry")


class ResultsTable:
    """The rows of a sweep's results file, gathered record by record in a compact form
    (a point's columns as a tuple, its eigenvalues as one array; repeated strings shared),
    so that the parent of a 10^5-point sweep holds the table, not 10^5 records. The
    record stored last of each point wins (``stored_ns``, see ``sweep.records``);
    :meth:`write` writes the rows of a plan's points in plan order."""

    def __init__(self):
        self._rows: dict[str, tuple] = {}      # point_id -> (stored_ns, columns, keys,
        self._strings: dict = {}               #   values, cea numbers, cea labels, td, trace)

    def __len__(self) -> int:
        return len(self._rows)

    def __contains__(self, point_id: str) -> bool:
        return point_id in self._rows

    def _shared(self, value):
        if isinstance(value, (str, tuple)):
            return self._strings.setdefault(value, value)
        return value

    def add(self, record: dict) -> bool:
        """Take ``record`` unless a later one of its point is held; returns whether taken."""
        pid = record["point_id"]
        stamp = record.get("stored_ns", 0)
        held = self._rows.get(pid)
        if held is not None and stamp < held[0]:
            return False
        columns = tuple(self._shared(record.get(key)) if key in _INTERNED else record.get(key)
                        for key in _POINT_COLUMNS)
        overrides = record.get("overrides") or {}
        cea = record.get("cea") or ()
        numbers = np.array([[_number(e[k]) for k in _CEA_NUMBERS] for e in cea],
                           dtype=float).reshape(len(cea), len(_CEA_NUMBERS))
        labels = tuple(self._shared(e["label"]) for e in cea)
        self._rows[pid] = (stamp, columns, self._shared(tuple(overrides)),
                           tuple(overrides.values()), numbers, labels, record.get("td"),
                           record.get("trace_file"))
        return True

    def stored(self, point_id: str) -> dict | None:
        """{status, code, wall_s} of a held point, None when it has none."""
        row = self._rows.get(point_id)
        if row is None:
            return None
        return {key: row[1][_POINT_KEYS.index(key)] for key in ("status", "code", "wall_s")}

    def reason(self, point_id: str) -> str:
        """The reason stored with a held point's status."""
        return self._rows[point_id][1][_POINT_KEYS.index("reason")] or ""

    def write(self, path: str | Path, plan, wanted: set | None = None) -> None:
        """(Re)write the results file at ``path`` atomically from the rows of the points of
        ``plan`` held (only those in ``wanted`` when given)::

            /points  point_id, the sweep axes (file units), index, count, status, reason,
                     wall_s, steady_state_entry, table_mu0, mu0_substituted, contact_points,
                     normal_load_I_kN, normal_load_II_kN, lateral_position_I_mm,
                     angle_of_attack_deg (of the steady-state entry; NaN without one),
                     code (digest of the code that computed the point, ``sweep.code``)
            /cea     point_id, rank, freq_hz, real_per_s, damping_ratio, label
            /td      point_id, status, freq_hz, growth_rate_per_s, axial/radial rms, peak,
                     dB, ..., sound_power_db, sound_power_dba, sound_reason,
                     spl_db.<microphone>, spl_dba.<microphone>, velocity_db.<sensor>,
                     acceleration_db.<sensor>, stop_rule (what ended the run: end, limit
                     cycle, decay, no growth, divergence) and stop_time_s (when)
            /bands   point_id, source, name, nominal_hz, level_db, reference (docs/sound.md)
            (and in each of the three, the dimension scale ``row``)
            /traces/<point_id>/  the decimated traces of the points the case keeps
                     (output.traces: squeal or all): time, wheel/rail velocity, axial,
                     radial, contact forces, creepages, penetration
        """
        path = Path(path)
        ids = [p.point_id for p in plan.points if p.point_id in self._rows
               and (wanted is None or p.point_id in wanted)]
        rows = [self._rows[pid] for pid in ids]
        with _written(path) as f:
            f.attrs["points_planned"] = len(plan.points)
            f.attrs["points_stored"] = len(rows)
            points = _case_and_axes(f, plan, ids, [_AxisValues(r[2], r[3]) for r in rows])
            for k, (key, (name, units)) in enumerate(_POINT_COLUMNS.items()):
                values = [r[1][k] for r in rows]
                if units and units != "1" or key in ("table_mu0",):
                    values = [_number(v) for v in values]
                elif key == "mu0_substituted":
                    values = [bool(v) for v in values]
                else:
                    values = ["" if v is None else v for v in values]
                _column(points, name, values, units)
            self._cea(f, ids, rows)
            _write_traces(f, path, [{"point_id": pid, "trace_file": r[7]}
                                    for pid, r in zip(ids, rows)])
            td = f.create_group("td")
            td_rows = [(pid, r[6]) for pid, r in zip(ids, rows) if r[6]]
            _column(td, "point_id", [pid for pid, _ in td_rows], "")
            for key, units in _TD_COLUMNS.items():
                values = [t.get(key) for _, t in td_rows]
                text = units == ""                  # status, warning, stop_rule
                _column(td, key, ["" if v is None else v for v in values] if text
                        else [_number(v) for v in values], units)
            sounds = [t.get("sound") or {} for _, t in td_rows]
            _sound_columns(td, sounds)
            _bands_group(f, [pid for pid, _ in td_rows], sounds)
            _tables_as_netcdf(f)

    @staticmethod
    def _cea(f: h5py.File, ids: list[str], rows: list[tuple]) -> None:
        """/cea from the rows' eigenvalue arrays, point by point, rank 0 first."""
        cea = f.create_group("cea")
        sizes = [len(r[5]) for r in rows]
        numbers = np.concatenate([r[4] for r in rows]) if rows else np.zeros((0, 3))
        _column(cea, "point_id", [pid for pid, n in zip(ids, sizes) for _ in range(n)], "")
        _column(cea, "rank", np.concatenate([np.arange(n) for n in sizes])
                if sum(sizes) else [], "1")
        for k, (key, units) in enumerate(zip(_CEA_NUMBERS, ("Hz", "1/s", "1"))):
            _column(cea, key, numbers[:, k], units)
        _column(cea, "label", [label for r in rows for label in r[5]], "")


class _AxisValues:
    """A row's sweep-axis values by axis name (keys and values as the record held them)."""

    def __init__(self, keys: tuple, values: tuple):
        self.keys, self.values = keys, values

    def __getitem__(self, name):
        return self.values[self.keys.index(name)]


_POINT_KEYS = tuple(_POINT_COLUMNS)


def write_results(path: str | Path, plan, records: dict, wanted: set | None = None) -> None:
    """(Re)write the results file of a sweep from its point records ({point_id: record}),
    atomically: :meth:`ResultsTable.write` (the layout is described there)."""
    table = ResultsTable()
    for record in records.values():
        table.add(record)
    table.write(path, plan, wanted)


_MICROPHONE_COLUMNS = {"spl_db": "dB re 2e-5 Pa", "spl_dba": "dB(A) re 2e-5 Pa"}
_SENSOR_COLUMNS = {"velocity_db": "dB re 1e-6 m/s", "acceleration_db": "dB re 1e-6 m/s^2"}
_BAND_REFERENCES = {"sound power": "dB re 1 pW", "microphone": "dB re 2e-5 Pa",
                    "sensor": "dB re 1e-6 m/s^2"}


def _named(sounds: list[dict], key: str) -> list[dict]:
    """The microphones or sensors of the first point that has them (the same for all)."""
    return next((s[key] for s in sounds if s.get(key)), [])


def _sound_columns(td: h5py.Group, sounds: list[dict]) -> None:
    """/td sound_power_db, sound_power_dba, sound_reason, and per microphone
    ``spl_db.<name>``, ``spl_dba.<name>`` (attributes distance_m, height_m, side), per
    sensor ``velocity_db.<name>``, ``acceleration_db.<name>`` (attribute direction)."""
    for key, units in (("sound_power_db", "dB re 1 pW"), ("sound_power_dba", "dB(A) re 1 pW")):
        _column(td, key, [_number(s.get(key)) for s in sounds], units)
    _column(td, "sound_reason", [s.get("reason", "") for s in sounds], "")
    for kind, columns, attrs in (("microphones", _MICROPHONE_COLUMNS, ("distance_m", "height_m", "side")),
                                 ("sensors", _SENSOR_COLUMNS, ("direction",))):
        for k, item in enumerate(_named(sounds, kind)):
            for key, units in columns.items():
                values = []
                for s in sounds:
                    entries = s.get(kind) or []
                    values.append(_number(entries[k].get(key)) if k < len(entries) else np.nan)
                _column(td, f"{key}.{item['name']}", values, units)
                td[f"{key}.{item['name']}"].attrs.update({a: item[a] for a in attrs})


def _bands_group(f: h5py.File, point_ids: list[str], sounds: list[dict]) -> None:
    """/bands: one-third-octave band levels, one row per (point, source, band): point_id,
    source (sound power / microphone / sensor), name, nominal_hz [Hz], level_db, and
    reference (of the level: dB re 1 pW, 2e-5 Pa or 1e-6 m/s^2)."""
    rows = []
    for pid, s in zip(point_ids, sounds):
        bands = s.get("band_nominal_hz") or []
        if not bands:
            continue
        series = [("sound power", "wheel", s.get("band_power_db") or [])]
        series += [("microphone", m["name"], m["band_spl_db"]) for m in s.get("microphones") or []]
        series += [("sensor", x["name"], x["band_acceleration_db"]) for x in s.get("sensors") or []]
        for source, name, levels in series:
            rows += [(pid, source, name, fc, _number(level)) for fc, level in zip(bands, levels)]
    bands = f.create_group("bands")
    for k, (key, units) in enumerate((("point_id", ""), ("source", ""), ("name", ""),
                                      ("nominal_hz", "Hz"), ("level_db", "dB"))):
        _column(bands, key, [row[k] for row in rows], units)
    _column(bands, "reference", [_BAND_REFERENCES[row[1]] for row in rows], "")


def _write_traces(f: h5py.File, path: Path, rows: list[dict]) -> None:
    directory = point_dir(path)
    group = None
    for record in rows:
        name = record.get("trace_file")
        if not name or not (directory / name).is_file():
            continue
        group = group or f.create_group("traces")
        g = group.create_group(record["point_id"])
        with np.load(directory / name) as data:
            for field, units in TRACE_FIELDS.items():
                ds = g.create_dataset(field, data=data[field], compression="gzip")
                ds.attrs["units"] = units
            full = {k.partition(".")[2]: data[k] for k in data.files
                    if k.startswith(FULL_RATE + ".")}
            if full:
                _full_rate_group(g, full, TRACE_FIELDS)


def _full_rate_group(parent: h5py.Group, channels: dict, units: dict) -> None:
    """``<parent>/full_rate/``: time and the channels kept at every time step."""
    g = parent.create_group("full_rate")
    for name, data in channels.items():
        ds = g.create_dataset(name, data=np.asarray(data), compression="gzip")
        ds.attrs["units"] = units[name]


def stored_point_ids(path: str | Path) -> set[str]:
    """The ids of the points in the results file at ``path`` (empty when there is none)."""
    path = Path(path)
    if not path.is_file():
        return set()
    with h5py.File(path, "r") as f:
        if "points" not in f or "point_id" not in f["points"]:
            return set()
        return set(f["points"]["point_id"].asstr()[()])


def read_tables(path: str | Path) -> tuple[dict, dict, dict, list[str]]:
    """Read a results file back: ({group: {column: array}}, {"group/column": units},
    root attributes, ids of the points with stored traces). Strings come back as str;
    datasets that are not table columns (dimension scales, other lengths) are left out."""
    path = Path(path)
    tables, units = {}, {}
    with h5py.File(path, "r") as f:
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        for group in TABLES:
            if group not in f:
                continue
            columns = {}
            for name, ds in f[group].items():
                if not isinstance(ds, h5py.Dataset) or ds.ndim != 1 \
                        or ds.attrs.get("CLASS") == b"DIMENSION_SCALE":
                    continue
                data = ds[()]
                if data.dtype.kind in "OS":
                    data = np.array([v.decode() if isinstance(v, bytes) else str(v) for v in data],
                                    dtype=object)
                columns[name] = data
                units[f"{group}/{name}"] = ds.attrs.get("units", "")
            lengths = {len(v) for v in columns.values()}
            if len(lengths) > 1:        # keep the columns of the table's own length
                n = len(columns.get("point_id", next(iter(columns.values()))))
                columns = {k: v for k, v in columns.items() if len(v) == n}
            tables[group] = columns
        trace_ids = list(f["traces"].keys()) if "traces" in f else []
    return tables, units, attrs, trace_ids


def read_trace(path: str | Path, point_id: str) -> dict[str, np.ndarray] | None:
    """The stored traces of one point (``/traces/<point_id>``: time, axial, radial,
    wheel_velocity, rail_velocity, ... in SI; ``full_rate``: {channel: array} when the
    case kept full-rate channels), or None when none is stored."""
    with h5py.File(Path(path), "r") as f:
        if "traces" not in f or point_id not in f["traces"]:
            return None
        return {name: ({k: v[()] for k, v in item.items()} if isinstance(item, h5py.Group)
                       else item[()]) for name, item in f["traces"][point_id].items()}
