"""Loading vehicles from builder scripts: ``FILE:NAME`` picks a named vehicle, ``FILE`` the first.

A builder script defines ``VEHICLES = {"name": function, ...}``, each function returning a
:class:`~railmbs.vehicle.specs.VehicleSpec` and accepting keyword parameters.
"""

from __future__ import annotations

import importlib.util
import inspect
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


def load_vehicle(target: str, **params) -> VehicleSpec:
    """The vehicle ``FILE:NAME`` (or the first vehicle of ``FILE``), built with ``params``."""
    path, _, name = target.partition(":") if not Path(target).is_file() else (target, "", "")
    mod = load_script(path)
    if not name:
        name = next(iter(mod.VEHICLES))
    if name not in mod.VEHICLES:
        raise SpecError(f"{path} has no vehicle {name!r}; it defines {', '.join(mod.VEHICLES)}")
    fn = mod.VEHICLES[name]
    sig = inspect.signature(fn)
    bad = [k for k in params if k not in sig.parameters]
    if bad:
        raise SpecError(f"vehicle {name!r} takes no parameter(s) {bad}; it takes {list(sig.parameters)}")
    for k, v in params.items():
        default = sig.parameters[k].default
        if isinstance(default, bool):
            ok = isinstance(v, bool)
        elif isinstance(default, (int, float)):
            ok = isinstance(v, (int, float)) and not isinstance(v, bool)
        else:
            ok = True
        if not ok:
            raise SpecError(f"parameter {k} of vehicle {name!r} must be a {type(default).__name__} like its default "
                            f"{default!r} (the builder's docstring gives the unit), got {v!r}")
    veh = fn(**params)
    if not isinstance(veh, VehicleSpec):
        raise SpecError(f"builder {name!r} in {path} did not return a VehicleSpec")
    return veh
