"""Shared fixtures: reference data readers and one fine S1002/UIC60 1:40 contact table per session."""

from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data"


def read_ref_csv(path: Path) -> dict:
    """Columns of a reference CSV (``#`` comment lines, one header line) as numpy arrays."""
    lines = [ln for ln in Path(path).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    names = lines[0].strip().split(",")
    rows = [ln.strip().split(",") for ln in lines[1:]]
    out = {}
    for j, n in enumerate(names):
        col = [r[j] for r in rows]
        try:
            out[n] = np.array([float(v) for v in col])
        except ValueError:
            out[n] = np.array(col)
    return out


@pytest.fixture(scope="session")
def s1002_geometry():
    from railmbs.contact import wheel_rail_geometry

    return wheel_rail_geometry("s1002", "uic60", rail_inclination=0.025, gauge=1.435,
                               flange_back_spacing=1.360, r0=0.46)


@pytest.fixture(scope="session")
def s1002_table(s1002_geometry):
    from railmbs.contact import build_contact_table

    return build_contact_table(s1002_geometry, y_max=0.012, dy=1e-5)


@pytest.fixture(scope="session")
def cooperrider():
    """The vehicle script vehicles/cooperrider.py as a module (its contact table cached inside)."""
    from railmbs.vehicle.loader import load_script

    return load_script(Path(__file__).parents[1] / "vehicles" / "cooperrider.py")


def solved_orbit(model, V, amplitude, step, t_seed=4.0, **shooting):
    """(shooting problem, periodic orbit) of ``model`` at ``V`` (m/s) from a ``t_seed`` (s) run from every
    body displaced by ``amplitude`` (m), fixed step ``step`` (s); further ShootingOptions as keywords."""
    from railmbs.stability import OrbitProblem, ShootingOptions, disturbed_everywhere
    from railmbs.stability.seeding import seed_from_run, solve_at_speed

    prob = OrbitProblem(model, options=ShootingOptions(step=step, **shooting))
    seed = seed_from_run(prob, V, disturbed_everywhere(model, amplitude), t_seed, 1e-5)
    assert not isinstance(seed, str), seed
    z, T, _ = seed
    prob.period_scale = T
    return prob, solve_at_speed(prob, z, T, V)
