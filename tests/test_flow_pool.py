"""Worker processes of the orbit method's flow pool (railmbs.engine.pool.FlowPool) end with the process
that started them, also when it is killed by a signal and never shuts its pool down."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]

SCRIPT = """
import sys, time
from railmbs.engine import assemble
from railmbs.engine.pool import FlowPool
from railmbs.stability import disturbed_everywhere
from railmbs.vehicle.loader import load_script

if __name__ == "__main__":
    cr = load_script(sys.argv[1])
    model = assemble(cr.wheelset(), 60.0)
    pool = FlowPool(model, 2)
    x = disturbed_everywhere(model, 1e-3)
    (state, status, _), _ = pool.run_many([(x, 0.01, 60.0, 40, "rk4")] * 2)
    print(status, *pool._pool._processes, flush=True)
    time.sleep(600)
"""


def _alive(pid: int) -> bool:
    """Running (a zombie nobody reaps counts as ended)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (FileNotFoundError, ProcessLookupError):
        return False


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads process states from /proc")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_flow_pool_workers_end_when_their_parent_is_killed(tmp_path, sig):
    """A search killed from outside (SIGTERM from a batch system, SIGKILL) left its two spawned workers
    running (each with its own Exudyn model, blocked on a task queue that they themselves hold open):
    they now watch the parent and end within seconds of it."""
    script = tmp_path / "pool.py"
    script.write_text(SCRIPT)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, str(script), str(ROOT / "vehicles" / "cooperrider.py")],
                            stdout=subprocess.PIPE, text=True, env=env)
    workers: list[int] = []
    try:
        status, *pids = proc.stdout.readline().split()
        assert status == "completed" and len(pids) == 2, (status, pids)
        workers = [int(p) for p in pids]
        assert all(_alive(p) for p in workers)
        proc.send_signal(sig)
        proc.wait(30)
        deadline = time.monotonic() + 30.0
        while any(_alive(p) for p in workers) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not any(_alive(p) for p in workers), f"workers {workers} outlived their parent"
    finally:
        proc.kill()
        proc.wait()
        for p in workers:
            if _alive(p):
                os.kill(p, signal.SIGKILL)
