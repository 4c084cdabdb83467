"""Yaw damper with series stiffness (Maxwell element) as an Exudyn generic ODE2 object.

The damper (damping c, N s/m) and its series spring (k_s, N/m) act along the vehicle x axis between
point_a on body_a and point_b on body_b. The internal coordinate u is the damper's elongation; the
force is S = k_s (Delta - u) = c u', Delta the change of the points' x distance. Exudyn's explicit
integrators need a regular mass matrix, so the connection point carries a small mass
m_i = max(c / 60000 s^-1, k_s / (2 pi 300 Hz)^2): its own modes are faster than 300 Hz (real part
about -c / m_i), and the element follows the ideal Maxwell law within (f / f_i)^2, f_i = sqrt(k_s / m_i)
/ (2 pi), at hunting frequencies f.
"""

from __future__ import annotations

import math

import numpy as np
from exudyn.itemInterface import NodeGenericODE2, ObjectGenericODE2

from ..vehicle.specs import COORDINATES, GROUND, YawDamper

F_INTERNAL = 300.0  # Hz
FAST_RATE = 60000.0  # 1/s


def internal_mass(yd: YawDamper) -> float:
    """Mass (kg) of the damper-spring connection point."""
    return max(yd.damping / FAST_RATE, yd.series_stiffness / (2 * math.pi * F_INTERNAL) ** 2)


def _point_x(q, p):
    """x of a body-fixed point p (from the centre of mass) for the Rxyz coordinates q, and dx/dq."""
    b, c = q[4], q[5]
    sb, cb, sc, cc = math.sin(b), math.cos(b), math.sin(c), math.cos(c)
    x = q[0] + cb * cc * p[0] - cb * sc * p[1] + sb * p[2]
    jac = (1.0, 0.0, 0.0, 0.0, -sb * cc * p[0] + sb * sc * p[1] + cb * p[2], -cb * sc * p[0] - cb * cc * p[1])
    return x, jac


def add_maxwell_damper(mbs, vehicle, yd: YawDamper, nodes: dict, held: set) -> tuple[int, str]:
    """Add ``yd`` to ``mbs``; returns (node number, coordinate name) of its internal coordinate."""
    # per end: node (None on the ground), point from the centre of mass (on the ground: in the vehicle
    # frame), nominal x of the centre of mass, sign of the force on the body, mask of free coordinates
    ends = []
    for body, point, sign in ((yd.body_a, yd.point_a, 1.0), (yd.body_b, yd.point_b, -1.0)):
        if body == GROUND:
            ends.append((None, tuple(point), 0.0, sign, None))
            continue
        centre = vehicle.body(body).position
        p = tuple(float(point[i] - centre[i]) for i in range(3))
        mask = tuple(0.0 if f"{body}.{c}" in held else 1.0 for c in COORDINATES)
        ends.append((nodes[body], p, float(centre[0]), sign, mask))
    nu = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[0.0],
                                     numberOfODE2Coordinates=1))
    body_ends = [e for e in ends if e[0] is not None]
    dim = 6 * len(body_ends) + 1
    M, D = np.zeros((dim, dim)), np.zeros((dim, dim))
    M[-1, -1] = internal_mass(yd)
    D[-1, -1] = yd.damping
    ks = yd.series_stiffness
    nominal = yd.point_b[0] - yd.point_a[0]

    def force(mbs, t, itemNumber, q, q_t):
        out = [0.0] * dim
        xs, jacs = [], []
        k = 0
        for node, p, x_centre, _, _ in ends:
            if node is None:
                xs.append(p[0])
                jacs.append(None)
                continue
            x, jac = _point_x(q[6 * k:6 * k + 6], p)
            xs.append(x_centre + x)
            jacs.append((k, jac))
            k += 1
        s = ks * ((xs[1] - xs[0]) - nominal - q[-1])  # tension of the series spring
        for (_, _, _, sign, mask), jk in zip(ends, jacs, strict=True):
            if jk is None:
                continue
            kk, jac = jk
            for j in range(6):
                out[6 * kk + j] = sign * s * jac[j] * mask[j]
        out[-1] = s
        return out

    mbs.AddObject(ObjectGenericODE2(nodeNumbers=[e[0] for e in body_ends] + [nu], massMatrix=M,
                                    stiffnessMatrix=np.zeros((dim, dim)), dampingMatrix=D, forceUserFunction=force))
    return nu, f"{yd.name}.u"
