"""What a stored result depends on in the code: a hash of the package's own files.

A study point's key (:attr:`railmbs.study.StudyPoint.key`) holds :func:`code_revision`, so results
computed by other code (an edited module, another release, a changed contact table file) are never
reused as if they were current: changing any source or data file of the installed package changes
every key, and the study computes its points again. A builder script outside the package
(``FILE.py:NAME``) enters the key through :func:`file_revision` of that file."""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path

#: the file kinds of the package that results depend on (sources and shipped tables)
SUFFIXES = (".py", ".csv", ".dat")


def tree_revision(root: str | Path) -> str:
    """12 hex digits: sha256 of the relative path and contents of every file under ``root`` whose
    suffix is in :data:`SUFFIXES` (caches excluded), in sorted order."""
    root = Path(root)
    h = hashlib.sha256()
    for p in sorted(p for p in root.rglob("*") if p.suffix in SUFFIXES and p.is_file()
                    and "__pycache__" not in p.parts):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:12]


@lru_cache(maxsize=1)
def code_revision() -> str:
    """12 hex digits of the installed ``railmbs`` package and its vehicle library
    (:func:`tree_revision` of each; computed once per process)."""
    import railmbs
    import railmbs.vehicles

    both = tree_revision(Path(railmbs.__file__).parent) + tree_revision(Path(railmbs.vehicles.__file__).parent)
    return hashlib.sha256(both.encode()).hexdigest()[:12]


def file_revision(path: str | Path) -> str:
    """12 hex digits of the contents of one file (a builder script); '' when it does not exist."""
    p = Path(path)
    return hashlib.sha256(p.read_bytes()).hexdigest()[:12] if p.is_file() else ""
