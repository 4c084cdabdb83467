"""The README's builder-script example is a working vehicle: its Python blocks are cut out of README.md,
the builder is loaded as a user would load it and its linear critical speed computed."""

import re
from pathlib import Path

import pytest

README = Path(__file__).parents[1] / "README.md"


def test_readme_builder_script_builds_a_vehicle_with_the_stated_parameters(tmp_path):
    from railmbs.engine import assemble
    from railmbs.stability import linear_critical_speed
    from railmbs.vehicle.loader import load_vehicle

    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    script = next(b for b in blocks if "VEHICLES" in b)
    (tmp_path / "myvehicle.py").write_text(script)
    soft = assemble(load_vehicle(f"{tmp_path / 'myvehicle.py'}:wheelset"), 60.0)
    stiff = assemble(load_vehicle(f"{tmp_path / 'myvehicle.py'}:wheelset", ky=2e6), 60.0)
    v_soft = linear_critical_speed(soft, 40.0, 100.0, n=13).v_linear
    v_stiff = linear_critical_speed(stiff, 40.0, 100.0, n=13).v_linear
    print(f"linear critical speed {v_soft:.3f} m/s (ky 1.5e6 N/m), {v_stiff:.3f} m/s (ky 2e6 N/m)")
    # measured: 67.778 m/s at ky = 2e6 N/m (the README's Python example prints it; 67.046 m/s before the
    # gyroscopic couple of the table's roll rate entered quasi-static contact)
    assert v_stiff == pytest.approx(67.78, abs=0.05)
    assert v_soft != pytest.approx(v_stiff, abs=0.05)  # the parameter reaches the model


def test_readme_python_search_uses_names_that_exist():
    """The README's Python search snippet compiles, its imports resolve, and the result it prints has the
    attributes it reads (a search itself is the CLI tests' job)."""
    from railmbs.stability import CriticalSpeeds

    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    block = next(b for b in blocks if "critical_speeds(" in b)
    compile(block, "README.md", "exec")
    exec("\n".join(line for line in block.splitlines() if line.startswith(("from ", "import "))), {})
    for name in re.findall(r"result\.(\w+)", block):
        assert hasattr(CriticalSpeeds, name), name
