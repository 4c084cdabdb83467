"""Loading vehicles from builder scripts: ``FILE:NAME`` picks a named vehicle, ``FILE`` the first;
``FAMILY:NAME`` (no ``.py``) a vehicle of the built-in library ``railmbs.vehicles``.

A builder script defines ``VEHICLES = {"name": function, ...}``, each function returning a
:class:`~railmbs.vehicle.specs.VehicleSpec` and accepting keyword parameters.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import pkgutil
from pathlib import Path

from .specs import SpecError, VehicleSpec


def load_script(path: str | Path):
    """Import a builder script as a module."""
    p = Path(path)
    if not p.is_file():
        raise SpecError(f"builder script {str(p)!r} does not exist")
    spec = importlib.util.spec_from_file_location(p.stem, p)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    if not isinstance(getattr(mod, "VEHICLES", None), dict) or not mod.VEHICLES:
        raise SpecError(f"builder script {str(p)!r} defines no VEHICLES dictionary of name -> builder function")
    return mod


def library_families() -> list[str]:
    """Names of the builder scripts of the built-in library (``railmbs.vehicles``)."""
    import railmbs.vehicles as lib

    names = sorted(m.name for m in pkgutil.iter_modules(lib.__path__) if not m.name.startswith("_"))
    # a module of the package without VEHICLES (uq_wheelset: a closed-form model) is no family
    return [n for n in names if isinstance(getattr(importlib.import_module(f"railmbs.vehicles.{n}"), "VEHICLES",
                                                   None), dict)]


def library() -> list[tuple[str, str]]:
    """Every built-in vehicle as (``family:name``, the first sentence of its builder's docstring)."""
    return [(name, doc) for name, doc, _ in library_entries()]


def _shown(value) -> str:
    """A default as a user would type it: floats to 6 significant digits, strings quoted."""
    return format(value, ".6g") if isinstance(value, float) else repr(value)


def library_entries() -> list[tuple[str, str, str]]:
    """Every built-in vehicle as (``family:name``, the first sentence of its builder's docstring, its
    builder parameters with their defaults as ``name=default`` separated by spaces)."""
    out = []
    for fam in library_families():
        mod = importlib.import_module(f"railmbs.vehicles.{fam}")
        for name, fn in getattr(mod, "VEHICLES", {}).items():
            para = " ".join((inspect.getdoc(fn) or "").split("\n\n")[0].split())
            first = para.split(". ")[0].rstrip(".")
            params = " ".join(f"{p.name}={_shown(p.default)}" if p.default is not inspect.Parameter.empty else p.name
                              for p in inspect.signature(fn).parameters.values())
            out.append((f"{fam}:{name}", first, params))
    return out


def _module(path: str):
    """The module of a target's script part: a file, or a family of the built-in library."""
    if path.endswith(".py") or Path(path).is_file() or "/" in path or "\\" in path:
        return load_script(path)
    families = library_families()
    if path not in families:
        raise SpecError(f"{path!r} is neither a builder script (FILE.py) nor a family of the vehicle library "
                        f"({', '.join(families)}; `railmbs vehicles` lists them)")
    return importlib.import_module(f"railmbs.vehicles.{path}")


def parse_params(items: list[str]) -> dict:
    """``["mu=0.3", "normal=kinematic"]`` -> {"mu": 0.3, "normal": "kinematic"} (numbers parsed)."""
    out = {}
    for it in items:
        if "=" not in it:
            raise SpecError(f"parameter {it!r} must look like name=value")
        k, v = it.split("=", 1)
        for conv in (int, float):
            try:
                out[k.strip()] = conv(v)
                break
            except ValueError:
                continue
        else:
            out[k.strip()] = {"true": True, "false": False}.get(v.lower(), v)
    return out


def resolve_builder(target: str):
    """(builder function, vehicle name, script or family) of ``target`` (see :func:`load_vehicle`),
    without building: raises :class:`SpecError` naming the target when it names no builder."""
    path, _, name = target.rpartition(":") if not Path(target).is_file() else (target, "", "")
    if not path:  # no colon: a file or a family alone
        path, name = name, ""
    mod = _module(path)
    if not name:
        name = next(iter(mod.VEHICLES))
    if name not in mod.VEHICLES:
        raise SpecError(f"{path} has no vehicle {name!r}; it defines {', '.join(mod.VEHICLES)}")
    fn = mod.VEHICLES[name]
    if not callable(fn):
        raise SpecError(f"VEHICLES[{name!r}] in {path} must be a builder function returning a VehicleSpec, "
                        f"got {fn!r}")
    return fn, name, path


def check_params(fn, name: str, params: dict) -> None:
    """Raise :class:`SpecError` unless every parameter is one of the builder ``fn``'s keywords and has
    the type of its default (numbers for numeric defaults, true/false for boolean ones)."""
    sig = inspect.signature(fn)
    bad = [k for k in params if k not in sig.parameters]
    if bad:
        raise SpecError(f"vehicle {name!r} takes no parameter(s) {bad}; it takes {list(sig.parameters)}")
    for k, v in params.items():
        default = sig.parameters[k].default
        if isinstance(default, bool):
            ok = isinstance(v, bool)
        elif isinstance(default, int | float):
            ok = isinstance(v, int | float) and not isinstance(v, bool)
        else:
            ok = True
        if not ok:
            raise SpecError(f"parameter {k} of vehicle {name!r} must be a {type(default).__name__} like its default "
                            f"{default!r} (the builder's docstring gives the unit), got {v!r}")


def load_vehicle(target: str, **params) -> VehicleSpec:
    """The vehicle ``FILE:NAME`` (or the first vehicle of ``FILE``) or the library's ``FAMILY:NAME``,
    built with ``params``."""
    fn, name, path = resolve_builder(target)
    check_params(fn, name, params)
    veh = fn(**params)
    if not isinstance(veh, VehicleSpec):
        raise SpecError(f"builder {name!r} in {path} did not return a VehicleSpec")
    return veh
