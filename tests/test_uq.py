"""railmbs.uq validated on Wickens' closed form (../shared/references/closed_forms.md): the critical
speed of an elastically restrained wheelset with uncertain k_y and k_psi (uniform +-20 %). The
reference statistics and Sobol indices are a 60 x 60 Gauss-Legendre quadrature of the formula."""

from __future__ import annotations

import numpy as np
import pytest

from railmbs import reference as ref
from railmbs import uq

CASES = {
    "A": (ref.ConicalWheelsetData(1500.0, 800.0, 1.0e7, 1.0e7, 0.75, 0.45, 0.15), 1.0e6, 1.0e6),
    "B": (ref.ConicalWheelsetData(1022.0, 678.0, 1.2105e7, 1.0893e7, 0.7163, 0.4572, 0.05), 3.646e6, 5.906e6),
}


def _problem(case: str):
    w, ky, kpsi = CASES[case]
    params = [uq.relative("ky", ky, 0.2, "N/m"), uq.relative("kpsi", kpsi, 0.2, "N m/rad")]
    return (lambda ky, kpsi: ref.wickens_critical_speed(w, ky, kpsi)), params


def _quadrature(f, params, n: int = 60) -> dict:
    """Mean, std, first- and total-order Sobol indices of f over two independent uniforms."""
    x, wt = np.polynomial.legendre.leggauss(n)
    grids = [(lo + hi) / 2 + (hi - lo) / 2 * x for lo, hi in (p.bounds for p in params)]
    W = wt / 2
    F = np.array([[f(a, b) for b in grids[1]] for a in grids[0]])
    mean = W @ F @ W
    var = W @ (F - mean) ** 2 @ W
    s_ky = W @ (F @ W - mean) ** 2 / var  # Var(E[f | ky]) / Var f
    s_kpsi = W @ (W @ F - mean) ** 2 / var
    return {"mean": mean, "std": np.sqrt(var), "first": {"ky": s_ky, "kpsi": s_kpsi},
            "total": {"ky": 1 - s_kpsi, "kpsi": 1 - s_ky}, "min": F.min()}


@pytest.mark.parametrize("case", ["A", "B"])
def test_wickens_chaos_statistics_and_sobol_indices_match_quadrature(case):
    f, params = _problem(case)
    q = _quadrature(f, params)
    c = uq.chaos_with_convergence(f, params, orders=range(1, 8), tol=1e-7)
    assert c.status == "converged", c.message
    assert c.order <= 6 and c.n_evaluations < 150
    assert c.mean == pytest.approx(q["mean"], rel=1e-6)
    assert c.std == pytest.approx(q["std"], rel=1e-6)
    for k in ("ky", "kpsi"):
        assert c.sobol_first[k] == pytest.approx(q["first"][k], abs=1e-6)
        assert c.sobol_total[k] == pytest.approx(q["total"][k], abs=1e-6)
    # order 1 is visibly worse: the check can fail
    assert abs(c.history[0][3] - q["std"]) > 1e-4 * q["std"]


@pytest.mark.parametrize("rule", ["random", "latin_hypercube"])
def test_wickens_monte_carlo_intervals_hold_the_exact_statistics(rule):
    f, params = _problem("B")
    q = _quadrature(f, params)
    mc = uq.monte_carlo(f, params, 4000, rule=rule, seed=3, confidence=0.99)
    assert mc.status == "converged" and mc.n_evaluations == 4000
    assert mc.mean_interval[0] < q["mean"] < mc.mean_interval[1]
    assert mc.std_interval[0] < q["std"] < mc.std_interval[1]
    # the interval is a real interval (about 2.58 sigma / sqrt(n) half-width), not a catch-all
    assert mc.mean_interval[1] - mc.mean_interval[0] == pytest.approx(2 * 2.5758 * mc.std / np.sqrt(4000), rel=1e-3)
    # the median of the formula (from its chaos surrogate) lies in the order-statistic interval
    median = np.median(uq.chaos_with_convergence(f, params, tol=1e-7).sample(200_000))
    est, lo, hi = mc.quantiles[0.5]
    assert lo < median < hi


def test_salib_saltelli_indices_agree_with_the_chaos_expansion():
    f, params = _problem("A")
    q = _quadrature(f, params)
    s = uq.saltelli_sobol(f, params, n=2048, seed=1, confidence=0.99)
    assert s.status == "converged" and s.n_evaluations == 2048 * 4
    for k in ("ky", "kpsi"):
        assert abs(s.first[k] - q["first"][k]) < s.first_conf[k]
        assert abs(s.total[k] - q["total"][k]) < s.total_conf[k]
        assert s.first_conf[k] < 0.1  # the estimator resolves the indices


def test_surrogate_minimum_is_the_minimum_over_the_ranges():
    f, params = _problem("B")
    c = uq.chaos_with_convergence(f, params, tol=1e-7)
    v, where = uq.surrogate_minimum(c, params)
    corner = f(params[0].bounds[0], params[1].bounds[0])  # V_c rises with both stiffnesses
    assert v == pytest.approx(corner, rel=1e-6)
    assert where["ky"] == pytest.approx(params[0].bounds[0], rel=1e-3)
    assert where["kpsi"] == pytest.approx(params[1].bounds[0], rel=1e-3)


def test_collocation_agrees_with_projection():
    f, params = _problem("A")
    p = uq.polynomial_chaos(f, params, 4, "projection")
    c = uq.polynomial_chaos(f, params, 4, "collocation", oversampling=3.0, seed=2)
    assert c.n_evaluations == 45 and p.n_evaluations == 25
    assert c.mean == pytest.approx(p.mean, rel=1e-6)
    assert c.std == pytest.approx(p.std, rel=1e-3)


def test_failed_evaluations_are_reported_not_hidden():
    f, params = _problem("A")

    def sometimes(ky, kpsi):
        return np.nan if ky > 1.15e6 else f(ky, kpsi)

    mc = uq.monte_carlo(sometimes, params, 200, seed=0)
    bad = int(np.sum(~np.isfinite(mc.values)))
    assert mc.status == "partial" and bad > 0 and f"{bad} failed" in mc.message
    assert uq.polynomial_chaos(sometimes, params, 2).status == "failed"
    col = uq.polynomial_chaos(sometimes, params, 2, "collocation", oversampling=4.0)
    assert col.status == "partial"
    assert uq.saltelli_sobol(sometimes, params, 64).status == "failed"


@pytest.mark.parametrize("make, match", [
    (lambda: uq.uniform("ky", 2.0, 1.0, "N/m"), "low < high, got 2.0 N/m"),
    (lambda: uq.normal("kpsi", 1.0, 0.0, "N m/rad"), "positive standard deviation, got 0.0 N m/rad"),
    (lambda: uq.relative("ky", 1e6, 1.5, "N/m"), r"relative range must be in \(0, 1\)"),
    (lambda: uq.UncertainParameter("ky", "weibull", (1.0, 2.0)), "distribution must be one of"),
    (lambda: uq.parse_parameter("ky", {"dist": "normal", "mean": 1.0}), r"missing \['std'\]"),
    (lambda: uq.parse_parameter("ky", {"dist": "uniform", "low": 1.0, "high": 2.0, "mode": 1.5}),
     r"unknown \['mode'\]"),
    (lambda: uq.joint([uq.uniform("ky", 1, 2), uq.uniform("ky", 1, 2)]), "distinct names"),
])
def test_bad_uncertainty_input_names_the_parameter(make, match):
    with pytest.raises(uq.UncertaintyError, match=match):
        make()


def test_parse_parameter_distributions():
    p = uq.parse_parameter("kpsi", {"dist": "relative", "nominal": 5e6, "fraction": 0.1, "unit": "N m/rad"})
    assert p.bounds == pytest.approx((4.5e6, 5.5e6)) and p.unit == "N m/rad"
    n = uq.parse_parameter("m", {"dist": "normal", "mean": 1000.0, "std": 10.0})
    assert n.bounds[0] == pytest.approx(1000 - 3.0902 * 10, rel=1e-4)
    ln = uq.parse_parameter("c", {"dist": "lognormal", "mu": 0.0, "sigma": 0.1})
    assert float(ln.distribution.inv(0.5)) == pytest.approx(1.0)


def test_critical_speed_model_runs_through_the_study_store_and_resumes(tmp_path):
    """The engine's linear speed of Wickens case A (with its flange stop) under uncertain k_y and
    k_psi: an order-2 chaos of 9 Exudyn evaluations, stored as study points, equals the closed
    form's; a second run reuses every stored point."""
    f, params = _problem("A")
    calls = []
    model = uq.CriticalSpeedModel("cooperrider:wickens_a_flanged", quantity="v_linear", store=tmp_path,
                                  executor="serial", options={"v_min": 10.0, "v_max": 80.0},
                                  progress=lambda done, running, failed, total: calls.append((done, total)))
    c = uq.polynomial_chaos(model, params, 2)
    ref_c = uq.polynomial_chaos(f, params, 2)
    assert c.status == "converged" and c.n_evaluations == 9
    assert len(list((tmp_path / "points").glob("*.json"))) == 9
    assert c.mean == pytest.approx(ref_c.mean, rel=1e-5)
    assert c.std == pytest.approx(ref_c.std, rel=1e-3)
    assert calls[0] == (0, 9) and calls[-1] == (9, 9)
    mtimes = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "points").glob("*.json")}
    calls.clear()
    again = uq.polynomial_chaos(model, params, 2)
    assert calls == [(9, 9)]  # all reused, nothing computed
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "points").glob("*.json")} == mtimes
    assert again.mean == c.mean


SPEC = """
[uq]
name = "wickens A"
method = "chaos"
quantity = "v_linear"
orders = [1, 2, 3]
tol = 1e-4

[model]
target = "cooperrider:wickens_a_flanged"
search = "linear"
options = { v_min = 10.0, v_max = 80.0 }

[uncertain]
ky = { dist = "relative", nominal = 1.0e6, fraction = 0.2, unit = "N/m" }
kpsi = { dist = "uniform", low = 0.8e6, high = 1.2e6, unit = "N m/rad" }
"""


def test_railmbs_uq_command_writes_results_and_resumes(tmp_path):
    """`railmbs uq` on the engine's linear speed of Wickens case A: the chaos statistics equal the
    closed form's (the scan bisects to 1e-3 m/s), every file is written, and a rerun computes nothing."""
    import json

    from railmbs.cli import main

    spec = tmp_path / "w.toml"
    spec.write_text(SPEC)
    with pytest.raises(SystemExit) as ex:
        main(["uq", str(spec), "--executor", "serial"])
    assert ex.value.code == 0
    out = tmp_path / "w"
    summary = json.loads((out / "wickens_A.json").read_text())
    f, params = _problem("A")
    ref_c = uq.polynomial_chaos(f, params, summary["order"])
    assert summary["status"] == "converged" and summary["order"] == 3 and summary["n_evaluations"] == 4 + 9 + 16
    assert summary["mean"] == pytest.approx(ref_c.mean, rel=1e-5)
    assert summary["std"] == pytest.approx(ref_c.std, rel=1e-3)
    for k in ("ky", "kpsi"):
        assert summary["sobol_total"][k] == pytest.approx(ref_c.sobol_total[k], abs=1e-3)
    for name in ("wickens_A_evaluations.csv", "wickens_A_distribution.png", "wickens_A_sobol.png",
                 "wickens_A_parameters.png"):
        assert (out / name).stat().st_size > 0
    import pandas as pd

    ev = pd.read_csv(out / "wickens_A_evaluations.csv")
    assert len(ev) == 29 and ev["value"].notna().all()
    mtimes = {p.name: p.stat().st_mtime_ns for p in (out / "points").glob("*.json")}
    res = uq.run_uq(uq.load_uq(spec), out, executor="serial", plots=False)
    assert res.summary["mean"] == summary["mean"]
    assert {p.name: p.stat().st_mtime_ns for p in (out / "points").glob("*.json")} == mtimes


@pytest.mark.parametrize("edit, match", [
    (lambda s: s.replace('search = "linear"', 'search = "quick"'), "search must be one of"),
    (lambda s: s.replace('method = "chaos"', 'method = "bootstrap"'), "method must be one of"),
    (lambda s: s.replace('target = "cooperrider:wickens_a_flanged"', ''), r"\[model\] needs a target"),
    (lambda s: s.replace("v_max = 80.0", "v_max = 80.0, t_rn = 3.0"), r"unknown study option\(s\) \['t_rn'\]"),
    (lambda s: s.replace('fraction = 0.2, unit = "N/m"', 'fraction = 2.0, unit = "N/m"'),
     r"relative range must be in \(0, 1\)"),
    (lambda s: s.replace('[uncertain]\nky = { dist = "relative", nominal = 1.0e6, fraction = 0.2, unit = "N/m" }\n'
                         'kpsi = { dist = "uniform", low = 0.8e6, high = 1.2e6, unit = "N m/rad" }', '[uncertain]'),
     "must name at least one"),
    # issue 31: these gave "2 of 2 evaluations failed" with exit 0, or a traceback, or a mid-run error
    (lambda s: s.replace("tol = 1e-4", 'samples = "ten"'), r"\[uq\] samples must be a whole number, got 'ten'"),
    (lambda s: s.replace("low = 0.8e6", 'low = "a"'), r"'kpsi': low must be a number \(N m/rad\), got 'a'"),
    (lambda s: s.replace('ky = { dist = "relative", nominal = 1.0e6, fraction = 0.2, unit = "N/m" }', "ky = 0.3"),
     r"uncertain parameter 'ky' must be a table"),
    (lambda s: s.replace("ky = {", "kyy = {"), r"takes no parameter\(s\) \['kyy'\]"),
    (lambda s: s.replace('"cooperrider:wickens_a_flanged"', '"cooperrider:nope"'), "has no vehicle 'nope'"),
    (lambda s: s.replace('"cooperrider:wickens_a_flanged"', '"uq_wheelset:x"'), "neither a builder script"),
    (lambda s: s.replace('search = "linear"', 'search = "linear"\ntrack = "straight+erri:level=medium"'),
     r"\[model\] track .*ERRI level must be 'low' or 'high'"),
    (lambda s: s.replace("orders = [1, 2, 3]", "orders = [1.5]"), r"orders must be a list of whole numbers"),
])
def test_bad_uq_specs_are_named(tmp_path, edit, match):
    spec = tmp_path / "bad.toml"
    spec.write_text(edit(SPEC))
    with pytest.raises(uq.UncertaintyError, match=match):
        uq.load_uq(spec)


@pytest.mark.slow
def test_acceptance_speed_equals_the_minimum_of_the_chaos_surrogate():
    """True's acceptance speed (the minimum of v_n over the parameter box, from a 2 x 2 grid of
    searches) against the minimum of an order-2 chaos surrogate of the same v_n (continuation,
    8 s runs) over the same box: 41.18 and 41.17 m/s here, at the same corner."""
    from railmbs.vehicles import cooperrider

    from railmbs.stability.acceptance import acceptance_speed
    from railmbs.stability.runs import CriticalSpeedOptions

    box = {"ky": (0.8e6, 1.2e6), "kpsi": (0.8e6, 1.2e6)}
    params = [uq.uniform("ky", *box["ky"], "N/m"), uq.uniform("kpsi", *box["kpsi"], "N m/rad")]
    model = uq.CriticalSpeedModel("cooperrider:wickens_a_flanged", executor="serial",
                                  options={"v_min": 10.0, "v_max": 80.0, "t_run": 8.0})
    chaos = uq.polynomial_chaos(model, params, 2)
    assert chaos.status == "converged"
    v_min, where = uq.surrogate_minimum(chaos, params)
    acc = acceptance_speed(cooperrider.wickens_a_flanged, {k: list(v) for k, v in box.items()}, v_min=10.0,
                           v_max=80.0, options=CriticalSpeedOptions(t_run=8.0, v_min=10.0))
    assert acc.status == "converged"
    assert abs(v_min - acc.v_acceptance) < 0.1  # the searches' resolution
    assert where == pytest.approx(acc.worst, rel=1e-3)
    assert chaos.mean - v_min > 3.0  # the box matters: the minimum is well below the mean


def test_a_killed_uq_run_resumes_with_only_the_missing_evaluations(tmp_path):
    import json
    import os
    import signal
    import subprocess
    import sys
    import time

    from railmbs.study import PointStore

    spec = tmp_path / "w.toml"
    spec.write_text(SPEC)
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "railmbs", "uq", str(spec), "--out", str(out), "--executor", "serial", "--no-plots"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    store = PointStore(out)
    deadline = time.time() + 300
    while len(store.keys()) < 8 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = {k: store.path(k).stat().st_mtime_ns for k in store.keys()}
    assert 8 <= len(first) < 29, f"kill came too late or too early: {len(first)} evaluations stored"
    assert not (out / "wickens_A.json").exists()
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert all(store.path(k).stat().st_mtime_ns == t for k, t in first.items())  # not recomputed
    assert len(store.keys()) == 29
    resumed = json.loads((out / "wickens_A.json").read_text())
    whole = uq.run_uq(uq.load_uq(spec), tmp_path / "whole", executor="serial", plots=False).summary
    for k in ("mean", "std", "order", "n_evaluations", "sobol_first", "sobol_total", "status"):
        assert resumed[k] == whole[k]
