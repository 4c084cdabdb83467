"""Runs inside one critical-speed search on worker processes (issue 15, item 5): the executors of
railmbs.parallel (joblib, a real dask LocalCluster) through ModelPool, and the searches that use them."""

import math

import numpy as np
import pytest
from railmbs.vehicles import cooperrider

from railmbs.engine import assemble
from railmbs.engine.pool import ModelPool
from railmbs.parallel import open_executor
from railmbs.stability import CriticalSpeedOptions, disturbed_everywhere, nonlinear_critical_speed
from railmbs.stability.runs import CriticalSpeedResult, Runner, _worker_run

OPT = CriticalSpeedOptions(t_run=3.0, speed_step=10.0, resolution=0.5, max_extensions=3)


@pytest.fixture(scope="module")
def wheelset():
    return assemble(cooperrider.wheelset(), 30.0)  # S1002/UIC60 table, kinematic contact, SHE creep


def _serial_runs(model, tasks):
    r = Runner(model, "wheelset.y", OPT, CriticalSpeedResult(math.nan, math.nan, "", OPT.resolution))
    return [r.run(v, x, "t")[:3] for v, x in tasks], r


@pytest.mark.parametrize("executor", ["local", "dask"])
def test_worker_runs_equal_the_runs_in_this_process(wheelset, executor):
    """A run on a worker's copy of the model (assembled there from the vehicle spec) is the run of
    this process bit for bit: classification, amplitude and final state; on joblib processes and on a
    real two-process dask LocalCluster."""
    tasks = [(60.0, disturbed_everywhere(wheelset, 4.5e-3)), (35.0, disturbed_everywhere(wheelset, -3e-3))]
    serial, r = _serial_runs(wheelset, tasks)
    with ModelPool(wheelset, executor, 2) as pool:
        assert pool.slots == 2
        done = pool.map(_worker_run, [(OPT, "wheelset.y", v, x, 0.0, "t") for v, x in tasks])
    assert [d[0] for d in done] == [s[0] for s in serial]
    assert {s[0] for s in serial} == {"hunting", "decayed"}  # one of each: the comparison covers both
    for (_, amp, x, label, _, fell_back), (_, amp0, x0), label0 in zip(done, serial, r.res.states, strict=True):
        assert not fell_back
        assert amp == amp0 and label == label0
        np.testing.assert_array_equal(x, x0)
    assert sum(d[4] for d in done) == pytest.approx(r.res.run["simulated_s"], rel=1e-12)


def test_executor_choice_is_checked():
    with pytest.raises(ValueError, match="workers must be an integer of at least 1"):
        open_executor("local", 0)
    with pytest.raises(ValueError, match="executor must be one of"):
        open_executor("threads", 2)
    ex = open_executor("local", 1)
    assert ex.kind == "serial" and ex.map(abs, [-1, -2]) == [1, 2]


@pytest.mark.slow
def test_parallel_sweep_and_continuation_give_the_serial_v_n(wheelset):
    """With two workers the sweep runs its start states at once and the bisection tries two speeds per
    round (trisection): v_n within the resolution of the one-process search, the same classification
    wherever both ran the same speed from the same start (the sweep restarts every run from the start
    states), fewer bisection rounds. The continuation likewise. Round-off does not move these speeds
    (benchmarks/bench_roundoff.py, cases wheelset_methods and wheelset_workers: 42.5 m/s with one
    process, 42.5926 with two, for start disturbances changed by a relative 1e-12 and 1e-10), so the
    resolution is the tolerance."""
    opt = OPT
    for method in ("sweep", "continuation"):
        one = nonlinear_critical_speed(wheelset, method, v_start=60.0, options=opt)
        two = nonlinear_critical_speed(wheelset, method, v_start=60.0, options=opt, workers=2)
        print(f"{method}: v_n {one.v_nonlinear:.3f} m/s (1 process, {len(one.speeds)} runs) vs "
              f"{two.v_nonlinear:.3f} m/s (2 workers, {len(two.speeds)} runs); {two.message}")
        assert one.status == two.status == "converged"
        assert abs(one.v_nonlinear - two.v_nonlinear) <= opt.resolution
        assert "2 speeds per bisection round on 2 workers" in two.message
        assert two.run["workers"] == {"executor": "local", "slots": 2}
        if method == "sweep":
            first = {v: s for v, s in zip(one.speeds, one.states, strict=True)}
            common = [(v, s) for v, s in zip(two.speeds, two.states, strict=True) if v in first]
            assert len(common) >= 2
            assert all(first[v] == s for v, s in common)
        else:
            rounds_one = sum(s.endswith("(bisection)") for s in one.states)
            runs_two = sum(s.endswith("(bisection)") for s in two.states)
            assert runs_two % 2 == 0 and runs_two // 2 < rounds_one
