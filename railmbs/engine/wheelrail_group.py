"""All wheel-rail contacts of a vehicle as one Exudyn object, with its Jacobian.

Exudyn's per-call cost of a Python user function (argument conversion, the call, the result copy)
is several times that of the compiled contact kernel itself, and its implicit solver, when it
differentiates an object numerically, calls that object's user function twice per coordinate. One
``ObjectGenericODE2`` over every wheelset node (with its spin and track coordinates) therefore

* evaluates the contacts of all wheelsets in one Python call and one compiled loop
  (:func:`~railmbs.engine.wheelrail_kernel.group_forces`) on straight track, and
* gives Exudyn the Jacobian of those forces (``jacobianUserFunction``), by central differences in
  compiled code (:func:`~railmbs.engine.wheelrail_kernel.group_jacobian`), one call per Jacobian.

On curves the kernel samples each wheelset's track table itself (the :class:`TrackSampler` arrays);
on an irregular route, whose irregularity sampler is Python, the samples are taken in Python once
per call and passed in. Wheelsets with differently laid-out contact tables (not one vehicle's
usual case) are evaluated one by one through
:meth:`~railmbs.engine.wheelrail.WheelRailElement.generic_user_function`, with a block Jacobian by
forward differences.
"""

from __future__ import annotations

import numpy as np

from . import wheelrail_kernel as wk
from .trackframe import track_tables
from .wheelrail import WheelRailElement

REL_EPS_COMPILED = 1e-6  # central differences: truncation ~ (1e-8)^2, rounding ~ 1e-16 / 1e-8
REL_EPS_PYTHON = 1e-7  # forward differences, as Exudyn's numerical differentiation (relativeEpsilon)
MIN_COORDINATE = 1e-2  # as Exudyn's numericalDifferentiation.minimumCoordinateSize


class WheelRailGroup:
    """The generalised contact forces of all ``elements`` (one per wheelset) over the coordinates of
    one Exudyn object: element j's block starts at ``starts[j]`` and has ``6 + spin_dofs + track_dofs``
    coordinates (wheelset Rxyz node, spin, track masses)."""

    def __init__(self, elements: list[WheelRailElement], starts: list[int]) -> None:
        if len(elements) != len(starts) or not elements:
            raise ValueError("a wheel-rail group needs one start index per element and at least one element")
        self.elements = list(elements)
        self.starts = np.asarray(starts, dtype=np.int64)
        self.dims = [6 + el.spin_dofs + el.track_dofs for el in elements]
        self.dim = int(self.starts[-1]) + self.dims[-1]
        self.calls = 0  # force calls by Exudyn (each counts once on every element too)
        self.jacobian_calls = 0
        self._out = np.zeros(self.dim)
        kernels = [el._kernel_params for el in elements]
        coefs = [el._kernel_coef for el in elements]
        # irregular routes: the irregularity sampler is Python, so the track samples come from Python
        self._python_track = any(el.track is not None and el.track.irregularity is not None for el in elements)
        self._no_ext = np.zeros((0, 2, wk.N_TRACK))
        self._compiled = len({c.shape for c in coefs}) == 1
        if self._compiled:
            self._P = np.ascontiguousarray(np.stack(kernels))
            same = all(c is coefs[0] or np.array_equal(c, coefs[0]) for c in coefs)
            # one copy of the table when all wheelsets share it (the usual case): a broadcast view
            self._coef = (np.broadcast_to(coefs[0], (len(coefs),) + coefs[0].shape) if same else np.stack(coefs))
            self._Iy = np.array([el._Iy for el in elements], dtype=float)
            self._ns = np.array([el.spin_dofs for el in elements], dtype=np.int64)
            self._nt = np.array([el.track_dofs for el in elements], dtype=np.int64)
            self._masks = np.array([el.free_mask for el in elements], dtype=float)
            self._tracks = track_tables([el.track for el in elements])
        self._speed = elements[0].speed

    @property
    def compiled(self) -> bool:
        """True when all wheelsets run in one compiled loop (they share the table layout)."""
        return self._compiled

    def _ext(self, t: float) -> np.ndarray:
        """Track samples taken in Python (irregular routes) or an empty array."""
        if not self._python_track:
            return self._no_ext
        out = np.zeros((len(self.elements), 2, wk.N_TRACK))
        for j, el in enumerate(self.elements):
            out[j, 0], out[j, 1] = el.track_sample(t)
        return out

    def force(self, mbs, t: float, itemNumber: int, q, q_t):
        """Exudyn ``forceUserFunction``: generalised contact forces on the object's coordinates."""
        self.calls += 1
        if self._compiled:
            for el in self.elements:  # (on the Python path each element counts its own calls)
                el.calls += 1
            sp = self._speed
            oot = wk.group_forces(self._P, self._coef, sp(t), sp.distance(t), self._Iy, self._masks, self._ns,
                                  self._nt, self.starts, self._tracks, self._ext(t), np.asarray(q, dtype=float),
                                  np.asarray(q_t, dtype=float), self._out)
            if oot:
                for j, el in enumerate(self.elements):
                    if oot >> j & 1:
                        el.out_of_table = True
            return self._out
        return self._python_forces(t, np.asarray(q, dtype=float), np.asarray(q_t, dtype=float))

    def _python_forces(self, t: float, q: np.ndarray, q_t: np.ndarray) -> np.ndarray:
        out = self._out
        for el, s, d in zip(self.elements, self.starts, self.dims, strict=True):
            out[s:s + d] = el.generic_user_function(None, t, 0, q[s:s + d], q_t[s:s + d])
        return out

    def jacobian(self, mbs, t: float, itemNumber: int, q, q_t, fODE2: float, fODE2_t: float) -> np.ndarray:
        """Exudyn ``jacobianUserFunction``: fODE2 dL/dq + fODE2_t dL/dq_t of the left-hand side
        L = -forces (dense, block diagonal per wheelset)."""
        self.jacobian_calls += 1
        q = np.asarray(q, dtype=float)
        q_t = np.asarray(q_t, dtype=float)
        if self._compiled:
            flags = [el.out_of_table for el in self.elements]  # a perturbed state is not the motion
            sp = self._speed
            jac = wk.group_jacobian(self._P, self._coef, sp(t), sp.distance(t), self._Iy, self._masks, self._ns,
                                    self._nt, self.starts, self._tracks, self._ext(t), q, q_t, float(fODE2),
                                    float(fODE2_t), REL_EPS_COMPILED)
            for el, f in zip(self.elements, flags, strict=True):
                el.out_of_table = f
            return jac
        return self._python_jacobian(t, q, q_t, float(fODE2), float(fODE2_t))

    def _python_jacobian(self, t: float, q: np.ndarray, q_t: np.ndarray, f_q: float, f_v: float) -> np.ndarray:
        jac = np.zeros((self.dim, self.dim))
        flags = [el.out_of_table for el in self.elements]
        for el, s, d in zip(self.elements, self.starts, self.dims, strict=True):
            qb, vb = q[s:s + d].copy(), q_t[s:s + d].copy()
            f0 = el.generic_user_function(None, t, 0, qb, vb)
            for fac, x in ((f_q, qb), (f_v, vb)):
                if fac == 0.0:
                    continue
                for c in range(d):
                    x0 = x[c]
                    h = REL_EPS_PYTHON * max(abs(x0), MIN_COORDINATE)
                    x[c] = x0 + h
                    f1 = el.generic_user_function(None, t, 0, qb, vb)
                    x[c] = x0
                    jac[s:s + d, s + c] -= fac * (f1 - f0) / h
        for el, f in zip(self.elements, flags, strict=True):
            el.out_of_table = f
        return jac
