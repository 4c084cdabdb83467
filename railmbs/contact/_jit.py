"""numba's ``njit`` where numba is installed (a dependency), else a no-op decorator: the compiled
kernels then run as plain Python, slowly but with the same code."""

from __future__ import annotations

try:
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - numba is a dependency
    HAVE_NUMBA = False

    def njit(*args, **kwargs):
        if len(args) == 1 and callable(args[0]) and not kwargs:
            return args[0]

        def wrap(f):
            return f

        return wrap

__all__ = ["HAVE_NUMBA", "njit"]
