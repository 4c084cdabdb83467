"""A UQ run from a TOML spec (``railmbs uq SPEC.toml``)::

    [uq]
    name = "truck v_n"
    method = "chaos"              # chaos, monte_carlo, lhs or saltelli
    quantity = "v_nonlinear"      # v_nonlinear or v_linear (m/s)
    orders = [1, 2, 3]            # chaos: raised until mean and std change by < tol (of the std)
    tol = 1e-3
    chaos = "projection"          # or "collocation" (oversampling = 2.0)
    samples = 200                 # monte_carlo / lhs; saltelli: base samples (a power of 2)
    seed = 0

    [model]
    target = "cooperrider:truck"  # library name or FILE.py:NAME
    track = "straight"
    search = "orbit"              # continuation, ramping, sweep, orbit, or linear (eigenvalues only)
    params = { smoothing = 1e-4 } # fixed builder parameters
    options = { v_start = 65.0 }  # study options (SI)

    [uncertain]                   # builder parameters (see railmbs.uq.parameters.parse_parameter)
    primary_lateral_stiffness = { dist = "relative", nominal = 1.823e6, fraction = 0.1, unit = "N/m" }

Every model evaluation is a study point stored under ``OUT/points`` the moment it finishes: a killed
run restarted with the same spec computes only the missing evaluations. Results: ``OUT/<name>.json``
(statistics, Sobol indices, evaluations used, status, message), ``OUT/<name>_evaluations.csv`` (one
row per evaluation: parameters, value, status) and the plots ``OUT/<name>_distribution.png``,
``OUT/<name>_sobol.png`` (chaos and saltelli) and ``OUT/<name>_parameters.png``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import __version__
from .chaos import METHODS as CHAOS_METHODS
from .chaos import chaos_with_convergence, polynomial_chaos
from .models import QUANTITIES, CriticalSpeedModel
from .montecarlo import monte_carlo
from .parameters import UncertaintyError, parse_parameter
from .sobol import saltelli_sobol

UQ_METHODS = ("chaos", "monte_carlo", "lhs", "saltelli")


@dataclass(frozen=True)
class UQSpec:
    """A UQ run: see the module docstring (units as there)."""

    name: str
    method: str
    quantity: str
    target: str
    parameters: tuple
    track: str = "straight"
    search: str = "continuation"
    params: tuple = ()
    options: tuple = ()
    orders: tuple = (1, 2, 3)
    tol: float = 1e-3
    chaos: str = "projection"
    oversampling: float = 2.0
    samples: int = 200
    seed: int = 0

    def __post_init__(self) -> None:
        if self.method not in UQ_METHODS:
            raise UncertaintyError(f"[uq] method must be one of {UQ_METHODS}, got {self.method!r}")
        if self.quantity not in QUANTITIES:
            raise UncertaintyError(f"[uq] quantity must be one of {sorted(QUANTITIES)}, got {self.quantity!r}")
        if self.chaos not in CHAOS_METHODS:
            raise UncertaintyError(f"[uq] chaos must be one of {CHAOS_METHODS}, got {self.chaos!r}")
        if not self.parameters:
            raise UncertaintyError("[uncertain] must name at least one builder parameter")
        if not self.orders or any(int(o) < 1 for o in self.orders):
            raise UncertaintyError(f"[uq] orders must be positive integers, got {list(self.orders)}")
        if self.samples < 2:
            raise UncertaintyError(f"[uq] samples must be at least 2, got {self.samples}")
        if self.method == "saltelli" and self.samples & (self.samples - 1):
            raise UncertaintyError(f"[uq] saltelli needs samples = a power of 2, got {self.samples}")
        if not self.tol > 0:
            raise UncertaintyError(f"[uq] tol must be positive (a fraction of the standard deviation), got {self.tol}")

    def model(self, out: Path, executor="local", workers: int = 1, scheduler: str | None = None,
              progress=None) -> CriticalSpeedModel:
        return CriticalSpeedModel(self.target, self.track, self.search, dict(self.options), dict(self.params),
                                  self.quantity, out, executor, workers, scheduler, progress)


def _typed(head: dict) -> None:
    """Raise UncertaintyError naming the [uq] entry whose TOML type is wrong."""
    whole = {"samples": "a whole number", "seed": "a whole number"}
    for k, what in whole.items():
        if k in head and not (isinstance(head[k], int) and not isinstance(head[k], bool)):
            raise UncertaintyError(f"[uq] {k} must be {what}, got {head[k]!r}")
    for k in ("tol", "oversampling"):
        if k in head and not (isinstance(head[k], int | float) and not isinstance(head[k], bool)):
            raise UncertaintyError(f"[uq] {k} must be a number, got {head[k]!r}")
    if "orders" in head and not (isinstance(head["orders"], list) and all(
            isinstance(o, int) and not isinstance(o, bool) for o in head["orders"])):
        raise UncertaintyError(f"[uq] orders must be a list of whole numbers, e.g. orders = [1, 2, 3], "
                               f"got {head['orders']!r}")
    for k in ("name", "method", "quantity", "chaos"):
        if k in head and not isinstance(head[k], str):
            raise UncertaintyError(f"[uq] {k} must be a string, got {head[k]!r}")


def _check_model(spec: UQSpec) -> None:
    """The target, its fixed and uncertain parameters and the track, checked before any evaluation."""
    from ..study.spec import StudyError, VehicleCase, check_vehicle
    from ..track import parse_track
    from ..track.route import RouteError

    try:  # the uncertain parameters as a grid of one number each: they must be numeric builder keywords
        check_vehicle(VehicleCase(spec.target, params=spec.params), tuple((p.name, (1.0,)) for p in spec.parameters))
    except StudyError as exc:
        raise UncertaintyError(f"[model] {exc}") from None
    try:
        parse_track(spec.track)
    except (RouteError, ValueError) as exc:
        raise UncertaintyError(f"[model] track {spec.track!r}: {exc}") from None


def uq_from_dict(data: dict) -> UQSpec:
    for table in ("uq", "model", "uncertain"):
        if not isinstance(data.get(table, {}), dict):
            raise UncertaintyError(f"{table} must be a table ([{table}]), got {data[table]!r}")
    head = dict(data.get("uq", {}))
    model = dict(data.get("model", {}))
    unc = dict(data.get("uncertain", {}))
    _typed(head)
    for k in ("params", "options"):
        if not isinstance(model.get(k, {}), dict):
            raise UncertaintyError(f"[model] {k} must be a table, e.g. {k} = {{ mu = 0.3 }}, got {model[k]!r}")
    for k in ("target", "track", "search"):
        if k in model and not isinstance(model[k], str):
            raise UncertaintyError(f"[model] {k} must be a string, got {model[k]!r}")
    known = {"name", "method", "quantity", "orders", "tol", "chaos", "oversampling", "samples", "seed"}
    extra = sorted(set(head) - known)
    if extra:
        raise UncertaintyError(f"[uq]: unknown entries {extra} ({sorted(known)})")
    extra = sorted(set(model) - {"target", "track", "search", "params", "options"})
    if extra:
        raise UncertaintyError(f"[model]: unknown entries {extra} (target, track, search, params, options)")
    if "target" not in model:
        raise UncertaintyError("[model] needs a target (FAMILY:NAME or FILE.py:NAME)")
    params = tuple(parse_parameter(k, v) for k, v in unc.items())
    opts = {k: (tuple(v) if isinstance(v, list) else v) for k, v in dict(model.get("options", {})).items()}
    from ..stability.nonlinear import METHODS
    from ..study.spec import LINEAR, StudyError, _check_options

    search = model.get("search", "continuation")
    if search not in (*METHODS, LINEAR):
        raise UncertaintyError(f"[model] search must be one of {(*METHODS, LINEAR)}, got {search!r}")
    try:
        _check_options(opts, "[model] options")
    except StudyError as exc:
        raise UncertaintyError(str(exc)) from None
    spec = UQSpec(str(head.get("name", "uq")), str(head.get("method", "chaos")),
                  str(head.get("quantity", "v_nonlinear")), str(model["target"]), params,
                  str(model.get("track", "straight")), search, tuple(sorted(dict(model.get("params", {})).items())),
                  tuple(sorted(opts.items())), tuple(int(o) for o in head.get("orders", (1, 2, 3))),
                  float(head.get("tol", 1e-3)), str(head.get("chaos", "projection")),
                  float(head.get("oversampling", 2.0)), int(head.get("samples", 200)), int(head.get("seed", 0)))
    _check_model(spec)
    return spec


def load_uq(path: str | Path) -> UQSpec:
    """Read a UQ spec from a TOML file."""
    from ..study.spec import read_toml

    return uq_from_dict(read_toml(path, "UQ spec", UncertaintyError))


@dataclass
class UQResult:
    """What :func:`run_uq` computed: the method's result object, the summary written as JSON, the
    evaluation table and the files written."""

    result: object
    summary: dict
    evaluations: pd.DataFrame
    files: list = field(default_factory=list)


def _summary(spec: UQSpec, res, rows: list) -> dict:
    unit = "m/s"
    out = {"name": spec.name, "method": spec.method, "quantity": spec.quantity, "unit": unit, "target": spec.target,
           "track": spec.track, "search": spec.search, "params": dict(spec.params), "options": dict(spec.options),
           "uncertain": [p.describe() for p in spec.parameters], "status": res.status, "message": res.message,
           "n_evaluations": int(res.n_evaluations), "railmbs": __version__,
           "failed_evaluations": int(sum(1 for r in rows if not np.isfinite(r["value"])))}
    if spec.method == "saltelli":
        out.update({"sobol_first": res.first, "sobol_total": res.total, "sobol_first_conf": res.first_conf,
                    "sobol_total_conf": res.total_conf, "confidence": res.confidence})
        return out
    out.update({"mean": res.mean, "std": res.std})
    if spec.method == "chaos":
        out.update({"order": res.order, "chaos": res.method, "sobol_first": res.sobol_first,
                    "sobol_total": res.sobol_total,
                    "history": [{"order": o, "evaluations": n, "mean": m, "std": s} for o, n, m, s in res.history]})
        if res.expansion is not None:
            q = np.quantile(res.sample(200_000, spec.seed), [0.05, 0.5, 0.95])
            out["surrogate_quantiles"] = {"0.05": float(q[0]), "0.5": float(q[1]), "0.95": float(q[2])}
    else:
        out.update({"mean_interval": list(res.mean_interval), "std_interval": list(res.std_interval),
                    "quantiles": {str(k): list(v) for k, v in res.quantiles.items()}, "confidence": res.confidence,
                    "rule": res.rule})
    return out


def _clean(obj):
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.floating):
        return _clean(float(obj))
    return obj


def run_uq(spec: UQSpec, out: str | Path, executor="local", workers: int = 1, scheduler: str | None = None,
           progress=None, plots: bool = True) -> UQResult:
    """Run ``spec`` with its evaluations stored under ``out``; write the JSON summary, the
    evaluation CSV and (``plots``) the figures. Restarting computes only missing evaluations."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    model = spec.model(out, executor, workers, scheduler, progress)
    params = list(spec.parameters)
    if spec.method == "chaos":
        if len(spec.orders) == 1:
            res = polynomial_chaos(model, params, spec.orders[0], spec.chaos, spec.oversampling, spec.seed)
        else:
            res = chaos_with_convergence(model, params, spec.orders, spec.tol, spec.chaos, spec.oversampling,
                                         spec.seed)
    elif spec.method in ("monte_carlo", "lhs"):
        rule = "random" if spec.method == "monte_carlo" else "latin_hypercube"
        res = monte_carlo(model, params, spec.samples, rule=rule, seed=spec.seed)
    else:
        res = saltelli_sobol(model, params, spec.samples, seed=spec.seed)
    # every evaluation of the run (all orders of a convergence run)
    names = [p.name for p in params]
    rows = []
    for r in model.rows:
        bp = json.loads(r["params"])
        rows.append({**{n: bp[n] for n in names}, "value": model.value(r), "status": r["status"],
                     "v_linear_m_s": r.get("v_linear_m_s", math.nan), "message": r.get("message", ""),
                     "wall_s": r.get("wall_s", math.nan), "key": r["key"]})
    table = pd.DataFrame(rows)
    summary = _summary(spec, res, rows)
    from ..study.runner import _slug

    stem = _slug(spec.name, "uq")
    files = [out / f"{stem}.json", out / f"{stem}_evaluations.csv"]
    files[0].write_text(json.dumps(_clean(summary), indent=1))
    table.to_csv(files[1], index=False)
    if plots:
        from .plots import plot_distribution, plot_parameters, plot_sobol

        files.append(plot_distribution(res, spec, table, out / f"{stem}_distribution.png"))
        if spec.method in ("chaos", "saltelli") and len(params) > 1:
            files.append(plot_sobol(res, spec, out / f"{stem}_sobol.png"))
        files.append(plot_parameters(table, spec, out / f"{stem}_parameters.png"))
    return UQResult(res, summary, table, files)
