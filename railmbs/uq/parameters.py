"""Uncertain builder parameters: a name, a distribution and its unit.

Distributions (arguments in the parameter's own SI unit):

* ``uniform(low, high)``;
* ``normal(mean, std)``;
* ``lognormal(mu, sigma)``: ln X is normal with mean ``mu`` and standard deviation ``sigma``
  (both dimensionless; the median is exp(mu) in the parameter's unit);
* ``triangle(low, mode, high)``.

:func:`relative` builds a uniform distribution of +-``fraction`` around a nominal value. The
parameters of a study are independent; :func:`joint` returns their chaospy joint distribution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

KINDS = {"uniform": 2, "normal": 2, "lognormal": 2, "triangle": 3}


class UncertaintyError(ValueError):
    """Invalid uncertainty input; the message names the parameter and its unit."""


@dataclass(frozen=True)
class UncertainParameter:
    """Builder parameter ``name`` (unit ``unit``) with a distribution of ``kind`` and ``args``
    (see the module docstring)."""

    name: str
    kind: str
    args: tuple
    unit: str = ""

    def __post_init__(self) -> None:
        if not self.name:
            raise UncertaintyError("an uncertain parameter needs a name (the builder parameter it varies)")
        if self.kind not in KINDS:
            raise UncertaintyError(f"parameter {self.name!r}: distribution must be one of {sorted(KINDS)}, "
                                   f"got {self.kind!r}")
        args = tuple(float(a) for a in self.args)
        object.__setattr__(self, "args", args)
        u = f" {self.unit}" if self.unit else ""
        if len(args) != KINDS[self.kind] or not all(math.isfinite(a) for a in args):
            raise UncertaintyError(f"parameter {self.name!r}: {self.kind} needs {KINDS[self.kind]} finite "
                                   f"arguments, got {self.args}")
        if self.kind == "uniform" and not args[0] < args[1]:
            raise UncertaintyError(f"parameter {self.name!r}: uniform needs low < high, got {args[0]}{u} and "
                                   f"{args[1]}{u}")
        if self.kind in ("normal", "lognormal") and not args[1] > 0:
            raise UncertaintyError(f"parameter {self.name!r}: {self.kind} needs a positive standard deviation, got "
                                   f"{args[1]}" + (u if self.kind == "normal" else " (of ln x)"))
        if self.kind == "triangle" and not args[0] <= args[1] <= args[2] or self.kind == "triangle" and \
                not args[0] < args[2]:
            raise UncertaintyError(f"parameter {self.name!r}: triangle needs low <= mode <= high and low < high, "
                                   f"got {args}{u}")

    @property
    def distribution(self):
        """The chaospy distribution."""
        import chaospy as cp

        a = self.args
        if self.kind == "uniform":
            return cp.Uniform(a[0], a[1])
        if self.kind == "normal":
            return cp.Normal(a[0], a[1])
        if self.kind == "lognormal":
            return cp.LogNormal(a[0], a[1])
        return cp.Triangle(a[0], a[1], a[2])

    @property
    def bounds(self) -> tuple[float, float]:
        """Range (unit of the parameter) covering the distribution: the support where it is finite,
        else the 0.1 % and 99.9 % quantiles."""
        if self.kind == "uniform":
            return self.args[0], self.args[1]
        if self.kind == "triangle":
            return self.args[0], self.args[2]
        lo, hi = self.distribution.inv(np.array([1e-3, 1 - 1e-3]))
        return float(lo), float(hi)

    def describe(self) -> str:
        u = f" {self.unit}" if self.unit else ""
        return f"{self.name} ~ {self.kind}{self.args}{u}"


def uniform(name: str, low: float, high: float, unit: str = "") -> UncertainParameter:
    return UncertainParameter(name, "uniform", (low, high), unit)


def normal(name: str, mean: float, std: float, unit: str = "") -> UncertainParameter:
    return UncertainParameter(name, "normal", (mean, std), unit)


def relative(name: str, nominal: float, fraction: float, unit: str = "") -> UncertainParameter:
    """Uniform over nominal * (1 -+ fraction); ``fraction`` in (0, 1)."""
    if not 0 < fraction < 1:
        raise UncertaintyError(f"parameter {name!r}: the relative range must be in (0, 1), got {fraction}")
    lo, hi = sorted((nominal * (1 - fraction), nominal * (1 + fraction)))
    return uniform(name, lo, hi, unit)


def joint(params) -> object:
    """chaospy joint distribution of independent parameters (in their order)."""
    import chaospy as cp

    params = list(params)
    if not params:
        raise UncertaintyError("at least one uncertain parameter is needed")
    names = [p.name for p in params]
    if len(set(names)) != len(names):
        raise UncertaintyError(f"uncertain parameters must have distinct names, got {names}")
    return cp.J(*(p.distribution for p in params))


def from_unit(params, u: np.ndarray) -> np.ndarray:
    """Map points ``u`` (d, n) of the unit cube to the parameters' distributions (inverse CDFs)."""
    u = np.clip(np.asarray(u, float), 1e-12, 1 - 1e-12)
    return np.vstack([p.distribution.inv(u[i]) for i, p in enumerate(params)])


def parse_parameter(name: str, entry: dict) -> UncertainParameter:
    """A parameter from its TOML table: ``{dist = "uniform", low = .., high = ..}``,
    ``{dist = "normal", mean = .., std = ..}``, ``{dist = "lognormal", mu = .., sigma = ..}``,
    ``{dist = "triangle", low = .., mode = .., high = ..}`` or ``{dist = "relative", nominal = ..,
    fraction = 0.1}``; optional ``unit``."""
    if not isinstance(entry, dict):
        raise UncertaintyError(f"uncertain parameter {name!r} must be a table, e.g. {name} = {{ dist = \"uniform\", "
                               f"low = .., high = .. }}, got {entry!r}")
    entry = dict(entry)
    kind = entry.pop("dist", None)
    unit = str(entry.pop("unit", ""))
    keys = {"uniform": ("low", "high"), "normal": ("mean", "std"), "lognormal": ("mu", "sigma"),
            "triangle": ("low", "mode", "high"), "relative": ("nominal", "fraction")}
    if kind not in keys:
        raise UncertaintyError(f"uncertain parameter {name!r}: dist must be one of {sorted(keys)}, got {kind!r}")
    missing = [k for k in keys[kind] if k not in entry]
    extra = sorted(set(entry) - set(keys[kind]))
    if missing or extra:
        raise UncertaintyError(f"uncertain parameter {name!r}: {kind} takes {list(keys[kind])} (and unit); "
                               f"missing {missing}, unknown {extra}")
    vals = [entry[k] for k in keys[kind]]
    for k, v in zip(keys[kind], vals, strict=True):
        if not isinstance(v, int | float) or isinstance(v, bool):
            raise UncertaintyError(f"uncertain parameter {name!r}: {k} must be a number"
                                   f"{f' ({unit})' if unit and k != 'fraction' else ''}, got {v!r}")
    if kind == "relative":
        return relative(name, *vals, unit=unit)
    return UncertainParameter(name, kind, tuple(vals), unit)
