"""Finished study points on disk: one JSON file per point, named by the point's key, written
atomically (temporary file, then rename) the moment the point finishes, so an interrupted study
loses only the points that were running.

A stored file is checked on every read (:meth:`PointStore.load`): it must parse, hold a JSON object
with the identifying columns of a point and a known status, and name its own key. A file that does
not (truncated by a full disk, edited by hand, written by something else) is *damaged*: it is moved
aside into ``points/damaged/`` (nothing is deleted), named in :attr:`PointStore.set_aside`, and the
point counts as missing, so the study recomputes it instead of stopping or reusing it as a row."""

from __future__ import annotations

import fcntl
import json
import math
import os
import platform
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from ..status import Status

#: columns every stored point must have (those of :meth:`StudyPoint.describe` and the outcome)
REQUIRED = ("key", "vehicle", "target", "params", "track", "method", "options", "status", "message", "railmbs")
#: statuses a stored point may have (the searches' and the eigenvalue scan's, railmbs.status.Status, and
#: a solve that did not converge)
STATUSES = (*Status, "not_converged")


class StoreBusy(RuntimeError):
    """Another process is computing into the same output directory."""


class DamagedPoint(ValueError):
    """A stored point file that cannot be used; the message names the file and what is wrong."""


def _plain(value):
    """JSON-safe value: non-finite floats as strings that read back as floats."""
    if isinstance(value, float) and not math.isfinite(value):
        return {"float": repr(value)}
    return value


def _unplain(value):
    if isinstance(value, dict) and set(value) == {"float"}:
        return float(value["float"])
    return value


def check_row(row, key: str) -> None:
    """Raise :class:`DamagedPoint` (the reason, without the file) unless ``row`` is a point row of ``key``."""
    if not isinstance(row, dict):
        raise DamagedPoint(f"holds a JSON {type(row).__name__}, not a point's object")
    missing = [k for k in REQUIRED if k not in row]
    if missing:
        raise DamagedPoint(f"has no {', '.join(missing)}")
    if row["key"] != key:
        raise DamagedPoint(f"names the key {row['key']!r}, not its own {key!r}")
    if row["status"] not in STATUSES:
        raise DamagedPoint(f"has the unknown status {row['status']!r}")
    for k in ("vehicle", "target", "track", "method", "message"):
        if not isinstance(row[k], str):
            raise DamagedPoint(f"has a {type(row[k]).__name__} as {k}, not a string")
    for k in ("v_linear_m_s", "v_nonlinear_m_s"):
        if k in row and not isinstance(row[k], int | float):
            raise DamagedPoint(f"has {row[k]!r} as {k}, not a number")


class PointStore:
    """The directory ``root/points`` of a study's finished points (``key.json`` each)."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        if self.root.exists() and not self.root.is_dir():
            raise NotADirectoryError(f"the output directory {self.root} is a file")
        self.dir = self.root / "points"
        self.dir.mkdir(parents=True, exist_ok=True)
        #: (moved-to path, reason) of every damaged file this store has set aside
        self.set_aside: list[tuple[Path, str]] = []

    @contextmanager
    def lock(self):
        """Hold the directory's lock (``points/.lock``, an OS file lock: released when the process
        ends, also when it is killed) while computing into it; raises :class:`StoreBusy` at once
        when another process holds it, so two studies never compute into one directory together."""
        fh = open(self.dir / ".lock", "a+")
        try:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                fh.seek(0)
                who = fh.read().strip() or "another process"
                raise StoreBusy(f"{self.root} is in use by {who}: wait for it to finish or give another --out "
                                "directory") from None
            fh.seek(0)
            fh.truncate()
            fh.write(f"process {os.getpid()} on {platform.node()} since {time.strftime('%Y-%m-%d %H:%M:%S')}")
            fh.flush()
            yield self
        finally:
            fh.close()

    def path(self, key: str) -> Path:
        return self.dir / f"{key}.json"

    def __contains__(self, key: str) -> bool:
        return self.path(key).is_file()

    def keys(self) -> set[str]:
        return {p.stem for p in self.dir.glob("*.json") if not p.name.startswith(".")}

    def put(self, row: dict) -> Path:
        """Store one finished point's row (needs ``row["key"]``); readable by everyone (mode 0644
        less the umask), like any other file the study writes."""
        target = self.path(row["key"])
        fd, tmp = tempfile.mkstemp(dir=self.dir, prefix=".tmp-", suffix=".json")
        try:
            with os.fdopen(fd, "w") as fh:
                json.dump({k: _plain(v) for k, v in row.items()}, fh, indent=1, sort_keys=True)
                fh.flush()
                os.fsync(fh.fileno())
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return target

    def get(self, key: str) -> dict:
        """The stored row of ``key``; raises :class:`DamagedPoint` naming the file when it is damaged
        (see the module docstring) and FileNotFoundError when there is none."""
        path = self.path(key)
        try:
            with open(path) as fh:
                row = json.load(fh)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise DamagedPoint(f"stored point {path} is not readable JSON ({exc})") from None
        if isinstance(row, dict):
            row = {k: _unplain(v) for k, v in row.items()}
        try:
            check_row(row, key)
        except DamagedPoint as exc:
            raise DamagedPoint(f"stored point {path} {exc}") from None
        return row

    def load(self, key: str) -> dict | None:
        """The stored row of ``key``, or None when there is none or the file was damaged; a damaged
        file is moved into ``points/damaged/`` and recorded in :attr:`set_aside`."""
        if key not in self:
            return None
        try:
            return self.get(key)
        except DamagedPoint as exc:
            self._set_aside(key, str(exc))
            return None

    def _set_aside(self, key: str, reason: str) -> None:
        bad = self.dir / "damaged"
        bad.mkdir(exist_ok=True)
        n = 0
        while (bad / f"{key}.{n}.json").exists():
            n += 1
        target = bad / f"{key}.{n}.json"
        os.replace(self.path(key), target)
        self.set_aside.append((target, reason))
