"""The four-axle Cooperrider car (car body on two trucks, 35 coordinates) in nonlinear runs.

On the published model's RSGEO table with the DTU code's shear modulus: the car loses stability where
the truck alone does (the soft secondary suspension barely couples the 4.7 Hz truck mode to the car
body); above that speed a small disturbance grows into a bounded hunting motion of the trucks; below it
a 4.5 mm disturbance dies away."""

import numpy as np
import pytest

from railmbs.engine import assemble, simulate
from railmbs.stability import linear_critical_speed

IMPLICIT = {"solver": "implicit", "max_step": 2.5e-4, "output_step": 0.005}
WHEELSETS = [f"{t} {w} wheelset.y" for t in ("leading", "trailing") for w in ("leading", "trailing")]


@pytest.fixture(scope="module")
def car(cooperrider):
    return assemble(cooperrider.car(table="rsgeo", G=cooperrider.DYTSI_G), 60.0)


def _amplitude(tr, name, t0, t1):
    y = tr[name][(tr.t >= t0) & (tr.t <= t1)]
    return 0.5 * float(np.ptp(y))


@pytest.mark.slow
def test_car_loses_stability_where_the_truck_does(car, cooperrider):
    truck = assemble(cooperrider.truck(table="rsgeo", G=cooperrider.DYTSI_G), 60.0)
    lin_car = linear_critical_speed(car, 20.0, 160.0, n=33)
    lin_truck = linear_critical_speed(truck, 20.0, 160.0, n=33)
    print(f"car: {lin_car.message}; truck: {lin_truck.message}")
    assert lin_car.status == lin_truck.status == "converged"
    assert abs(lin_car.v_linear - lin_truck.v_linear) < 0.5
    assert abs(lin_car.hopf[0].frequency - lin_truck.hopf[0].frequency) < 0.1


@pytest.mark.slow
def test_car_hunts_above_its_linear_speed_and_settles_below(car):
    """120 m/s (9 % above the Hopf point), 1 mm on the first wheelset: within 8 s a truck hunts at
    millimetres, steady over the last two seconds and short of the table's first contact jump towards
    the flange (7.4 mm). 100 m/s: 4.5 mm on the first wheelset decays to a tenth within 4 s."""
    above = simulate(car, 8.0, car.disturbed_state(**{"leading leading wheelset__y": 1e-3}), speed=120.0, **IMPLICIT)
    below = simulate(car, 4.0, car.disturbed_state(**{"leading leading wheelset__y": 4.5e-3}), speed=100.0,
                     **IMPLICIT)
    assert above.status == below.status == "completed"
    last = {n: _amplitude(above, n, 7.0, 8.0) for n in WHEELSETS}
    prev = {n: _amplitude(above, n, 6.0, 7.0) for n in WHEELSETS}
    hunting = max(last, key=last.get)
    print({n: f"{a * 1e3:.2f} mm" for n, a in last.items()}, f"body {_amplitude(above, 'car body.y', 7, 8) * 1e3:.2f}")
    assert last[hunting] > 3e-3
    assert abs(last[hunting] / prev[hunting] - 1) < 0.05
    assert max(np.max(np.abs(above[n])) for n in WHEELSETS) < 7.4e-3
    decayed = max(_amplitude(below, n, 3.0, 4.0) for n in WHEELSETS)
    print(f"100 m/s: 4.5 mm -> {decayed * 1e3:.3f} mm after 3-4 s")
    assert decayed < 0.45e-3
