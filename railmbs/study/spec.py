"""What a study computes: vehicles x tracks x methods x parameter values, expanded into points.

A :class:`StudySpec` is plain data (frozen); :func:`load_study` reads one from TOML::

    [study]
    name = "five classes"
    methods = ["continuation"]            # continuation, ramping, sweep, orbit; linear: eigenvalues only
    tracks = ["straight", "curve:R=600,h=0.15"]   # as `railmbs critical --track`
    # or: five_objects = true             # straight + the eight radii of the five-objects study

    [options]                             # CriticalSpeedOptions fields (SI) and v_max, v_start,
    t_run = 4.0                           # neutral, orbit_step, hopf
    v_min = 10.0

    [[vehicles]]
    target = "cooperrider:truck"          # library name or FILE.py:NAME
    label = "Cooperrider truck"
    params = { normal = "kinematic" }     # fixed builder parameters
    options = { v_start = 100.0 }         # overrides of [options] for this vehicle
    straight_options = { t_run = 4.0 }    # and of those on straight track only (curve_options: in curves)

    [grid]                                # builder parameters varied over every vehicle
    mu = [0.15, 0.3]                      # (cartesian product)

Every point carries a key: a hash of vehicle, parameters, track, method, options, the railmbs
version and the code (:mod:`railmbs.revision`), under which its result is stored
(:mod:`railmbs.study.store`).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

from .. import __version__
from ..options import SEARCH_DEFAULTS, CriticalSpeedOptions
from ..stability.nonlinear import METHODS
from ..track.route import H_MAX, CircularCurve, RouteError, balance_speed, balance_superelevation, parse_track

#: radii (m) of the five-objects study (../shared/references/critical_speeds.md §3)
FIVE_OBJECTS_RADII = (300.0, 600.0, 900.0, 1200.0, 2000.0, 4000.0, 6000.0, 10000.0)
#: the method of a point that computes only the linear critical speed (eigenvalue scan)
LINEAR = "linear"


class StudyError(ValueError):
    """Invalid study input; the message names the entry and its unit."""


def five_objects_superelevation(radius: float, reference_radius: float = 600.0, h_max: float = H_MAX) -> float:
    """Superelevation (m) of the five-objects study in a curve of ``radius`` (m): equilibrium at the
    speed for which the ``reference_radius`` curve (600 m) needs the cap ``h_max`` (0.150 m), i.e.
    one balance speed of 24.3 m/s for every curve (gives h = 45 mm at R = 2000 m, as published),
    capped at ``h_max``."""
    v_ref = balance_speed(reference_radius, h_max)
    return balance_superelevation(radius, v_ref, h_max=h_max)


def five_objects_tracks(radii=FIVE_OBJECTS_RADII) -> tuple[str, ...]:
    """Track strings of the five-objects study: the constant curves of ``radii`` (m) with
    :func:`five_objects_superelevation`, then straight track."""
    return tuple(f"curve:R={r:g},h={five_objects_superelevation(r):.5f}" for r in radii) + ("straight",)


def track_geometry(track: str) -> tuple[float, float]:
    """(R, h) of a track string: radius in m (inf on straight track) and superelevation in m."""
    route = parse_track(track)
    if route.is_straight:
        return math.inf, 0.0
    curve = [sec for sec in route.sections if isinstance(sec, CircularCurve)][-1]
    return float(curve.radius), float(curve.superelevation or 0.0)


@dataclass(frozen=True)
class VehicleCase:
    """A vehicle of a study: ``target`` (library ``FAMILY:NAME`` or ``FILE.py:NAME``), a ``label``
    for tables, fixed builder ``params`` (units as in the builder's docstring) and ``options`` that
    override the study's for this vehicle (e.g. ``v_start`` in m/s for a vehicle whose linearised
    model has no Hopf point, such as one with dry friction); ``straight_options`` and
    ``curve_options`` override those on straight track or in curves only (a vehicle whose search
    options were validated separately for each, e.g. a curving threshold that straight track does
    not need)."""

    target: str
    label: str = ""
    params: tuple = ()
    options: tuple = ()
    straight_options: tuple = ()
    curve_options: tuple = ()

    def __post_init__(self) -> None:
        if not self.target:
            raise StudyError("a study vehicle needs a target (FAMILY:NAME or FILE.py:NAME)")
        for name in ("params", "options", "straight_options", "curve_options"):
            object.__setattr__(self, name, tuple(sorted(dict(getattr(self, name)).items())))
        if not self.label:
            object.__setattr__(self, "label", self.target)

    def options_on(self, track: str) -> dict:
        """This vehicle's option overrides on ``track`` (a track string)."""
        own = self.straight_options if parse_track(track).is_straight else self.curve_options
        return {**dict(self.options), **dict(own)}


@dataclass(frozen=True)
class StudyPoint:
    """One search: a vehicle with its builder parameters on one track by one method.

    ``options``: sorted (name, value) pairs of :class:`CriticalSpeedOptions` fields (SI) and the
    extra options ``v_max`` (m/s, top of the eigenvalue scan), ``v_start`` (m/s, None: 1.05 times
    the linear critical speed), ``neutral`` (1/s), ``orbit_step`` (s), ``hopf``, ``seed_speeds`` (m/s,
    the orbit method's seeding runs)."""

    vehicle: VehicleCase
    params: tuple
    track: str
    method: str
    options: tuple

    @property
    def builder_params(self) -> dict:
        return {**dict(self.vehicle.params), **dict(self.params)}

    @property
    def key(self) -> str:
        """Hash of vehicle, parameters, track, method, options, railmbs version and the code that
        computes the point (:func:`railmbs.revision.code_revision`; for a builder script outside the
        library also that file's contents) (hex, 16 chars): changed code never reuses a point."""
        from ..revision import code_revision, file_revision

        script = self.vehicle.target.rpartition(":")[0] if ".py:" in self.vehicle.target else self.vehicle.target
        blob = json.dumps({"target": self.vehicle.target, "params": sorted(self.builder_params.items()),
                           "track": self.track, "method": self.method, "options": list(self.options),
                           "railmbs": __version__, "code": code_revision(),
                           "script": file_revision(script) if script.endswith(".py") else ""},
                          sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def describe(self) -> dict:
        """The point's identifying columns (parameters as JSON too)."""
        R, h = track_geometry(self.track)
        return {"key": self.key, "vehicle": self.vehicle.label, "target": self.vehicle.target,
                "params": json.dumps(self.builder_params, sort_keys=True), "track": self.track, "R_m": R, "h_m": h,
                "method": self.method, "options": json.dumps(dict(self.options), sort_keys=True)}


@dataclass(frozen=True)
class StudySpec:
    """A grid of searches. ``vehicles``: :class:`VehicleCase` s; ``tracks``: track strings (see
    :func:`railmbs.track.parse_track`); ``methods``; ``grid``: builder parameter -> values, varied
    over every vehicle (cartesian product); ``options``: see :class:`StudyPoint`."""

    vehicles: tuple
    tracks: tuple
    methods: tuple = ("continuation",)
    grid: tuple = ()
    options: tuple = ()
    name: str = "study"
    defaults: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not self.vehicles:
            raise StudyError("a study needs at least one vehicle")
        if not self.tracks:
            raise StudyError("a study needs at least one track")
        for t in self.tracks:
            try:
                parse_track(t)
            except RouteError as exc:
                raise StudyError(f"study track {t!r}: {exc}") from None
        bad = [m for m in self.methods if m not in (*METHODS, LINEAR)]
        if bad or not self.methods:
            raise StudyError(f"study methods must be among {(*METHODS, LINEAR)}, got {list(self.methods)}")
        grid = tuple((k, tuple(v)) for k, v in dict(self.grid).items())
        for k, v in grid:
            if not v:
                raise StudyError(f"grid parameter {k!r} has no values")
        object.__setattr__(self, "grid", grid)
        for veh in self.vehicles:
            check_vehicle(veh, grid)
        opts = dict(self.options)
        _check_options(opts, "study options")
        for veh in self.vehicles:
            for track in self.tracks:
                _check_options({**opts, **veh.options_on(track)}, f"options of vehicle {veh.label!r} on {track}")
        object.__setattr__(self, "options", tuple(sorted(opts.items())))

    def points(self) -> list[StudyPoint]:
        """Every point of the grid, in a fixed order (vehicle, grid values, track, method)."""
        names = [k for k, _ in self.grid]
        combos = list(itertools.product(*[v for _, v in self.grid])) or [()]
        return [StudyPoint(veh, tuple(zip(names, combo, strict=True)), track, method,
                           tuple(sorted({**dict(self.options), **veh.options_on(track)}.items())))
                for veh in self.vehicles for combo in combos for track in self.tracks for method in self.methods]


def check_vehicle(veh: VehicleCase, grid: tuple = ()) -> None:
    """Raise :class:`StudyError` unless the vehicle's target names a builder that takes its fixed
    parameters and every value of the ``grid`` ((name, values) pairs), with the types of the
    builder's defaults: found when the spec is read, not when the point is computed."""
    from ..vehicle.loader import check_params, resolve_builder
    from ..vehicle.specs import SpecError

    try:
        fn, name, _ = resolve_builder(veh.target)
        check_params(fn, name, dict(veh.params))
        for k, values in grid:
            for v in values:
                check_params(fn, name, {k: v})
    except SpecError as exc:
        where = f"vehicle {veh.label!r}" if veh.label != veh.target else f"vehicle {veh.target!r}"
        raise StudyError(f"{where}: {exc}") from None


def _check_options(opts: dict, what: str) -> None:
    known = {f.name for f in fields(CriticalSpeedOptions)} | set(SEARCH_DEFAULTS)
    unknown = sorted(set(opts) - known)
    if unknown:
        raise StudyError(f"unknown study option(s) {unknown} in {what}; options are {sorted(known)}")
    try:
        crit = CriticalSpeedOptions(**{k: v for k, v in opts.items() if k not in SEARCH_DEFAULTS})
    except (TypeError, ValueError) as exc:
        raise StudyError(f"{what}: {exc}") from None
    v_max = opts.get("v_max", SEARCH_DEFAULTS["v_max"])
    if not v_max > crit.v_min:
        raise StudyError(f"{what}: option v_max = {v_max} m/s must exceed v_min = {crit.v_min} m/s")
    v_start = opts.get("v_start")
    if v_start is not None and not v_start > crit.v_min:
        raise StudyError(f"{what}: option v_start = {v_start} m/s must exceed v_min = {crit.v_min} m/s")


def study_from_dict(data: dict) -> StudySpec:
    """A :class:`StudySpec` from the TOML layout of the module docstring."""
    if "study" not in data:
        raise StudyError("the spec has no [study] table (its entries: name, methods, tracks, five_objects)")
    if not isinstance(data["study"], dict):
        raise StudyError(f"study must be a table ([study]), got {data['study']!r}")
    head = dict(data["study"])
    for key in ("tracks", "methods"):
        if key in head and not (isinstance(head[key], list) and all(isinstance(t, str) for t in head[key])):
            raise StudyError(f"[study] {key} must be a list of strings, e.g. {key} = [\"straight\"], "
                             f"got {head[key]!r}")
    for key in ("options", "grid"):
        if not isinstance(data.get(key, {}), dict):
            raise StudyError(f"{key} must be a table ([{key}]), got {data[key]!r}")
    if not isinstance(data.get("vehicles", []), list):
        raise StudyError(f"vehicles must be an array of tables ([[vehicles]]), got {data['vehicles']!r}")
    tracks = list(head.pop("tracks", []))
    if head.pop("five_objects", False):
        tracks += [t for t in five_objects_tracks() if t not in tracks]
    vehicles = []
    for i, v in enumerate(data.get("vehicles", [])):
        entries = ("target", "label", "params", "options", "straight_options", "curve_options")
        if not isinstance(v, dict):
            raise StudyError(f"vehicles[{i}] must be a table ([[vehicles]]), got {v!r}")
        for k in entries[2:]:
            if not isinstance(v.get(k, {}), dict):
                raise StudyError(f"vehicles[{i}] {k} must be a table, e.g. {k} = {{ mu = 0.3 }}, got {v[k]!r}")
        extra = set(v) - set(entries)
        if extra:
            raise StudyError(f"vehicles[{i}]: unknown entries {sorted(extra)} ({', '.join(entries)})")
        vehicles.append(VehicleCase(v.get("target", ""), v.get("label", ""),
                                    *(tuple(dict(v.get(k, {})).items()) for k in entries[2:])))
    methods = head.pop("methods", ["continuation"])
    name = head.pop("name", "study")
    if head:
        raise StudyError(f"[study]: unknown entries {sorted(head)} (name, methods, tracks, five_objects)")
    grid = {k: (v if isinstance(v, list) else [v]) for k, v in data.get("grid", {}).items()}
    return StudySpec(tuple(vehicles), tuple(tracks), tuple(methods), tuple(grid.items()),
                     tuple(data.get("options", {}).items()), name)


def read_toml(path: str | Path, what: str, error: type[Exception]) -> dict:
    """The TOML file ``path`` as a dict; a missing or invalid file raises ``error`` naming ``what``."""
    p = Path(path)
    if not p.is_file():
        raise error(f"{what} {str(p)!r} does not exist")
    try:
        return tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{what} {str(p)!r} is not valid TOML: {exc}") from None


def load_study(path: str | Path) -> StudySpec:
    """Read a study spec from a TOML file."""
    return study_from_dict(read_toml(path, "study spec", StudyError))


def spec_dict(spec: StudySpec) -> dict:
    """The spec as plain data (for the study's record)."""
    d = asdict(spec)
    d.pop("defaults", None)
    return d
