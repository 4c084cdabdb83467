"""Finished study points on disk: one JSON file per point, named by the point's key, written
atomically (temporary file, then rename) the moment the point finishes, so an interrupted study
loses only the points that were running."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path


def _plain(value):
    """JSON-safe value: non-finite floats as strings that read back as floats."""
    if isinstance(value, float) and not math.isfinite(value):
        return {"float": repr(value)}
    return value


def _unplain(value):
    if isinstance(value, dict) and set(value) == {"float"}:
        return float(value["float"])
    return value


class PointStore:
    """The directory ``root/points`` of a study's finished points (``key.json`` each)."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.dir = self.root / "points"
        self.dir.mkdir(parents=True, exist_ok=True)

    def path(self, key: str) -> Path:
        return self.dir / f"{key}.json"

    def __contains__(self, key: str) -> bool:
        return self.path(key).is_file()

    def keys(self) -> set[str]:
        return {p.stem for p in self.dir.glob("*.json") if not p.name.startswith(".")}

    def put(self, row: dict) -> Path:
        """Store one finished point's row (needs ``row["key"]``)."""
        target = self.path(row["key"])
        fd, tmp = tempfile.mkstemp(dir=self.dir, prefix=".tmp-", suffix=".json")
        with os.fdopen(fd, "w") as fh:
            json.dump({k: _plain(v) for k, v in row.items()}, fh, indent=1, sort_keys=True)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
        return target

    def get(self, key: str) -> dict:
        with open(self.path(key)) as fh:
            return {k: _unplain(v) for k, v in json.load(fh).items()}
