"""Progress display of the command line: a tqdm bar on a terminal, one line per update in a log file
(standard error not a terminal), and the callbacks the searches, studies and UQ runs report to."""

from __future__ import annotations

import sys
import time


class _LogBar:
    """Progress for a log file (standard error not a terminal): one line per update, where a tqdm bar
    would write its redraws into one endless line."""

    def __init__(self, desc: str, unit: str, total: int | None = None):
        self.desc, self.unit, self.total, self.n, self.postfix = desc, unit.strip(), total, 0, ""
        self._t0 = time.monotonic()

    def set_postfix_str(self, text: str) -> None:
        self.postfix = text

    def update(self, k: int = 1) -> None:
        self.n += k
        self.refresh()

    def refresh(self) -> None:
        count = f"{self.n}/{self.total}" if self.total else f"{self.n}"
        tail = f": {self.postfix}" if self.postfix else ""
        print(f"{self.desc}: {count} {self.unit} [{time.monotonic() - self._t0:.0f} s]{tail}", file=sys.stderr,
              flush=True)

    def close(self) -> None:
        pass


def progress_bar(desc: str, unit: str, **kw):
    """A tqdm bar on a terminal, a :class:`_LogBar` otherwise."""
    if not sys.stderr.isatty():
        return _LogBar(desc, unit, kw.get("total"))
    from tqdm import tqdm

    return tqdm(desc=desc, unit=unit, **kw)


def run_progress(desc: str):
    """(bar, progress(v, state, amplitude)) for a search: one update per run (per orbit for the orbit
    method), the run's speed (m/s), state and amplitude (mm) beside it."""
    # the orbit method calls back once per orbit (each of many runs), the others once per run
    bar = progress_bar(desc, "orbit" if desc == "orbit" else "run", leave=True)

    def update(v, state, amp):
        bar.set_postfix_str(f"V {v:.2f} m/s: {state}, {amp * 1e3:.2f} mm" if amp == amp
                            else f"V {v:.2f} m/s: {state}")
        bar.update(1)

    return bar, update


def counter_progress(bar):
    """A progress(done, running, failed, total) callback drawing on the tqdm ``bar``."""

    def update(done, running, failed, total):
        bar.total = total
        bar.n = done
        bar.set_postfix_str(f"running {running}, failed {failed}")
        bar.refresh()

    return update
